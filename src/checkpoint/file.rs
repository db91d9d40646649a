//! Writing and reading checkpoint files: safetensors, f32 little-endian, PyTorch names and
//! layouts (`torch.nn.Linear` weight `[out, in]` row-major; LSTM `weight_ih_l{k}` with gates
//! i, f, g, o), so `safetensors.torch.load_file` gives a state dict PyTorch modules accept.
//!
//! Several parameter stores can share a file, each under a name prefix (e.g. the actor-critic
//! at `""` and the discriminator at `"discriminator."`). Writes are atomic: the file is written
//! to a temporary name in the same folder, synced, and renamed over the target.
//! Reads validate the header against the file length first, so a truncated file reports the
//! tensor it cuts.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, SafeTensors, View};

use super::error::CheckpointError;
use super::metadata::CheckpointMeta;
use crate::nn::ParamStore;

/// Metadata key under which the gaitforge JSON is stored.
pub const META_KEY: &str = "gaitforge";

struct F32View<'a> {
    shape: &'a [usize],
    values: &'a [f32],
}

impl View for F32View<'_> {
    fn dtype(&self) -> Dtype {
        Dtype::F32
    }
    fn shape(&self) -> &[usize] {
        self.shape
    }
    fn data(&self) -> Cow<'_, [u8]> {
        Cow::Owned(self.values.iter().flat_map(|v| v.to_le_bytes()).collect())
    }
    fn data_len(&self) -> usize {
        self.values.len() * 4
    }
}

fn io<'a>(path: &'a Path, op: &'static str) -> impl FnOnce(std::io::Error) -> CheckpointError + 'a {
    move |source| CheckpointError::Io {
        path: path.to_path_buf(),
        op,
        source,
    }
}

/// Writes `stores` (prefix, store) and `meta` to `path` atomically.
pub fn save(
    path: &Path,
    stores: &[(&str, &ParamStore)],
    meta: &CheckpointMeta,
) -> Result<(), CheckpointError> {
    let mut views = Vec::new();
    for (prefix, store) in stores {
        for t in store.specs() {
            views.push((
                format!("{prefix}{}", t.name),
                F32View {
                    shape: &t.shape,
                    values: store.get(t.id),
                },
            ));
        }
    }
    let json = serde_json::to_string(meta).map_err(|source| CheckpointError::BadMetadata {
        path: path.to_path_buf(),
        key: META_KEY.into(),
        source,
    })?;
    let info = HashMap::from([
        (META_KEY.to_string(), json),
        ("format".to_string(), "pt".to_string()),
    ]);
    let bytes =
        safetensors::serialize(views, Some(info)).map_err(|source| CheckpointError::Format {
            path: path.to_path_buf(),
            source,
        })?;
    crate::atomic_write::write_atomic(path, &bytes).map_err(io(path, "writing"))
}

/// One tensor's header entry: dtype name and shape.
struct TensorEntry {
    dtype: String,
    shape: Vec<usize>,
}

/// Checks the header against the file length; returns the tensor table by name.
fn validate(path: &Path, bytes: &[u8]) -> Result<BTreeMap<String, TensorEntry>, CheckpointError> {
    let len = bytes.len() as u64;
    if len < 8 {
        return Err(CheckpointError::TruncatedHeader {
            path: path.into(),
            needed: 8,
            len,
        });
    }
    let n = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes"));
    if n.saturating_add(8) > len {
        return Err(CheckpointError::TruncatedHeader {
            path: path.into(),
            needed: n.saturating_add(8),
            len,
        });
    }
    let bad = |detail: String| CheckpointError::BadHeader {
        path: path.into(),
        detail,
    };
    let header: serde_json::Value =
        serde_json::from_slice(&bytes[8..8 + n as usize]).map_err(|e| bad(e.to_string()))?;
    let obj = header
        .as_object()
        .ok_or_else(|| bad("not a JSON object".into()))?;
    let available = len - 8 - n;
    let mut table = BTreeMap::new();
    for (name, info) in obj.iter().filter(|(k, _)| k.as_str() != "__metadata__") {
        let dtype = info["dtype"]
            .as_str()
            .ok_or_else(|| bad(format!("tensor `{name}` has no dtype")))?
            .to_string();
        let shape: Vec<usize> = serde_json::from_value(info["shape"].clone())
            .map_err(|e| bad(format!("tensor `{name}` shape: {e}")))?;
        let off: [u64; 2] = serde_json::from_value(info["data_offsets"].clone())
            .map_err(|e| bad(format!("tensor `{name}` data_offsets: {e}")))?;
        if off[1] > available {
            return Err(CheckpointError::TruncatedTensor {
                path: path.into(),
                name: name.clone(),
                end: off[1],
                available,
            });
        }
        table.insert(name.clone(), TensorEntry { dtype, shape });
    }
    Ok(table)
}

/// Reads `path` into `stores` (prefix, store): every tensor of every store must be present with
/// its shape, and the file may hold nothing else. Returns the metadata.
pub fn load(
    path: &Path,
    stores: &mut [(&str, &mut ParamStore)],
) -> Result<CheckpointMeta, CheckpointError> {
    let bytes = std::fs::read(path).map_err(io(path, "reading"))?;
    let table = validate(path, &bytes)?;
    let st = SafeTensors::deserialize(&bytes).map_err(|source| CheckpointError::Format {
        path: path.into(),
        source,
    })?;
    let mut wanted = std::collections::BTreeSet::new();
    for (prefix, store) in stores.iter_mut() {
        let specs: Vec<_> = store.specs().to_vec();
        for t in specs {
            let name = format!("{prefix}{}", t.name);
            let Some(TensorEntry { dtype, shape }) = table.get(&name) else {
                return Err(CheckpointError::MissingTensor {
                    path: path.into(),
                    name,
                });
            };
            if dtype != "F32" {
                return Err(CheckpointError::Dtype {
                    path: path.into(),
                    name,
                    found: dtype.clone(),
                });
            }
            if *shape != t.shape {
                return Err(CheckpointError::Shape {
                    path: path.into(),
                    name,
                    expected: t.shape.clone(),
                    found: shape.clone(),
                });
            }
            let view = st.tensor(&name).map_err(|source| CheckpointError::Format {
                path: path.into(),
                source,
            })?;
            for (v, c) in store
                .get_mut(t.id)
                .iter_mut()
                .zip(view.data().chunks_exact(4))
            {
                *v = f32::from_le_bytes(c.try_into().expect("4 bytes"));
            }
            wanted.insert(name);
        }
    }
    if let Some(name) = table.keys().find(|k| !wanted.contains(*k)) {
        return Err(CheckpointError::UnexpectedTensor {
            path: path.into(),
            name: name.clone(),
        });
    }
    read_meta(path, &bytes)
}

/// Reads only the metadata of a checkpoint.
pub fn load_metadata(path: &Path) -> Result<CheckpointMeta, CheckpointError> {
    let bytes = std::fs::read(path).map_err(io(path, "reading"))?;
    validate(path, &bytes)?;
    read_meta(path, &bytes)
}

fn read_meta(path: &Path, bytes: &[u8]) -> Result<CheckpointMeta, CheckpointError> {
    let (_, meta) =
        SafeTensors::read_metadata(bytes).map_err(|source| CheckpointError::Format {
            path: path.into(),
            source,
        })?;
    let json = meta
        .metadata()
        .as_ref()
        .and_then(|m| m.get(META_KEY))
        .ok_or_else(|| CheckpointError::MissingMetadata {
            path: path.into(),
            key: META_KEY.into(),
        })?;
    serde_json::from_str(json).map_err(|source| CheckpointError::BadMetadata {
        path: PathBuf::from(path),
        key: META_KEY.into(),
        source,
    })
}
