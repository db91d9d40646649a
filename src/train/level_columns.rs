//! The curriculum's columns of `metrics.csv`: `level/mean` and `level/<type>`, the mean
//! terrain level over all envs and over the envs of each terrain type (the y-axis of the
//! paper's terrain-difficulty figure). A run on flat ground has none.

use serde::ser::{Serialize, SerializeMap, Serializer};

use crate::env::VecEnv;

/// Mean levels, named as the columns are.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LevelColumns {
    pub names: Vec<String>,
    pub values: Vec<f64>,
}

impl LevelColumns {
    /// The env's current levels (empty on flat ground).
    pub fn of(env: &VecEnv) -> LevelColumns {
        let Some(mean) = env.mean_level() else {
            return LevelColumns::default();
        };
        let per_type = env.mean_level_per_type();
        let mut names = vec!["level/mean".to_string()];
        names.extend(per_type.iter().map(|t| format!("level/{}", t.kind.name())));
        let mut values = vec![mean];
        values.extend(per_type.iter().map(|t| t.mean_level));
        LevelColumns { names, values }
    }

    /// The overall mean level, when there is a curriculum.
    pub fn mean(&self) -> Option<f64> {
        self.values.first().copied()
    }
}

impl Serialize for LevelColumns {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.names.len()))?;
        for (name, value) in self.names.iter().zip(&self.values) {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}
