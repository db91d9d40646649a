//! The JSON metadata stored with the tensors (safetensors `__metadata__`, key `gaitforge`).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::nn::{Normalizer, ParamStore};

/// What a checkpoint records besides the tensors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointMeta {
    /// The gaitforge version that wrote the file.
    pub gaitforge_version: String,
    /// What the tensors are (e.g. `actor_critic`, `student`, `discriminator`).
    pub kind: String,
    /// Observation layout, as the environment describes it (opaque here).
    pub observation_layout: serde_json::Value,
    /// Normalizer statistics by name (e.g. `amp_state`, `observation`).
    pub normalizers: BTreeMap<String, Normalizer>,
    /// Training and network configuration (opaque here).
    pub config: serde_json::Value,
    /// Every tensor's shape, by name (row-major, PyTorch's).
    pub shapes: BTreeMap<String, Vec<usize>>,
    /// Anything else the caller records (iteration, curriculum level, ...).
    #[serde(default)]
    pub extra: serde_json::Value,
}

impl CheckpointMeta {
    /// Metadata for `stores` (prefix, store) with this crate's version; shapes filled in.
    pub fn new(kind: &str, stores: &[(&str, &ParamStore)]) -> Self {
        let shapes = stores
            .iter()
            .flat_map(|(prefix, s)| {
                s.specs()
                    .iter()
                    .map(move |t| (format!("{prefix}{}", t.name), t.shape.clone()))
            })
            .collect();
        Self {
            gaitforge_version: env!("CARGO_PKG_VERSION").to_string(),
            kind: kind.to_string(),
            observation_layout: serde_json::Value::Null,
            normalizers: BTreeMap::new(),
            config: serde_json::Value::Null,
            shapes,
            extra: serde_json::Value::Null,
        }
    }
}
