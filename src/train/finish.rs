//! A run's last iterations on another terrain preset, in the same command (docs/learning.md,
//! "Finishing on another terrain"): the run trains on `terrain` up to `finish.from_iteration`,
//! then continues exactly as `--resume --set terrain=<finish.terrain>` would (with
//! `--new-discriminator` and `--set env.rewards.style=<finish.style>` where those are set).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::config::shipped_or_given;
use crate::config::{InvalidValue, check};
use crate::terrain::{TerrainConfig, TerrainType};

/// `[finish]`: the preset the run ends on, and from which iteration.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct FinishConfig {
    /// Terrain preset of the run's last iterations; empty = the whole run on `terrain`
    /// (`--set finish.terrain=''` turns a config's finish off). It must
    /// have the same height scan and the same terrain types (positive `[proportions]` shares)
    /// as `terrain`, so the observation and the `level/*` columns of `metrics.csv` stay.
    pub terrain: String,
    /// The first iteration (counted from 0) on `finish.terrain`; the curriculum levels start
    /// again there from the preset's initial levels. At least 1 (read only with a
    /// `finish.terrain`). A run of no more iterations
    /// than this never reaches it (a short test run of a config stays on `terrain`).
    pub from_iteration: usize,
    /// Start the discriminator, its normalizer and its replay buffer afresh at
    /// `from_iteration`, as `--resume --new-discriminator` would (docs/learning.md, "A new
    /// discriminator"); needs `experience`. Default false: the run's own discriminator carries
    /// over.
    pub new_discriminator: bool,
    /// The style reward's scale (`env.rewards.style`) from `from_iteration` on; absent = the
    /// run's `env.rewards.style`. A new discriminator's reward is unsaturated, so it is usually
    /// weighed down here (docs/learning.md, "A new discriminator"). At least 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub style: Option<f64>,
}

impl FinishConfig {
    /// Whether the run has a finishing preset.
    pub fn is_set(&self) -> bool {
        !self.terrain.is_empty()
    }

    /// The finishing preset, looked up as the run's `terrain` is.
    pub fn terrain_path(&self) -> Option<PathBuf> {
        shipped_or_given(&self.terrain)
    }

    /// Whether iteration `iteration` (counted from 0) trains on the finishing preset.
    pub fn reached_at(&self, iteration: usize) -> bool {
        self.is_set() && iteration >= self.from_iteration
    }

    /// The preset iteration `iteration` (counted from 0) trains on: `main` before the switch.
    pub fn terrain_at<'a>(&'a self, main: &'a str, iteration: usize) -> &'a str {
        if self.reached_at(iteration) {
            &self.terrain
        } else {
            main
        }
    }

    /// Checks the keys and that the finishing preset fits `main` (the run's own preset, read
    /// and validated already): `Err` names the key under `finish.`.
    pub fn validate_against(&self, main: Option<&TerrainConfig>) -> Result<(), InvalidValue> {
        if !self.is_set() {
            return Ok(());
        }
        if let Some(style) = self.style {
            check::non_negative("finish.style", style)?;
        }
        if self.from_iteration == 0 {
            return Err(InvalidValue::new(
                "finish.from_iteration",
                "0 would train no iteration on `terrain`: set `terrain` to the finishing preset instead",
            ));
        }
        let path = self.terrain_path().unwrap_or_default();
        let finish = TerrainConfig::from_path(&path)
            .map_err(|e| InvalidValue::new("finish.terrain", e.to_string()))?;
        let Some(main) = main else {
            return Err(InvalidValue::new(
                "finish.terrain",
                "the run's `terrain` is empty (flat ground): a curriculum preset cannot follow it \
                 (--set finish.terrain='' trains on flat ground alone)",
            ));
        };
        if finish.scan != main.scan {
            return Err(InvalidValue::new(
                "finish.terrain",
                format!(
                    "{}: its [scan] differs from `terrain`'s, so the policy's height scan would \
                     change{OFF}",
                    path.display()
                ),
            ));
        }
        let (types, main_types) = (types_of(&finish), types_of(main));
        if types != main_types {
            return Err(InvalidValue::new(
                "finish.terrain",
                format!(
                    "{}: terrain types [{}] where `terrain` has [{}]; metrics.csv keeps one set of \
                     level/* columns{OFF}",
                    path.display(),
                    types.join(", "),
                    main_types.join(", ")
                ),
            ));
        }
        Ok(())
    }
}

/// How to train on `terrain` alone, for the errors of a finish that does not fit it.
const OFF: &str = " (--set finish.terrain='' trains on `terrain` alone)";

/// The types a preset gives a positive share, by name.
fn types_of(terrain: &TerrainConfig) -> Vec<&'static str> {
    TerrainType::ALL
        .into_iter()
        .filter(|&kind| terrain.proportions.of(kind) > 0.0)
        .map(TerrainType::name)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn finish(terrain: &str, from_iteration: usize) -> FinishConfig {
        FinishConfig {
            terrain: terrain.into(),
            from_iteration,
            ..FinishConfig::default()
        }
    }

    #[test]
    fn the_terrain_switches_at_from_iteration() {
        let f = finish("b.toml", 3);
        let at: Vec<&str> = (0..5).map(|i| f.terrain_at("a.toml", i)).collect();
        assert_eq!(at, ["a.toml", "a.toml", "a.toml", "b.toml", "b.toml"]);
        let none = FinishConfig::default();
        assert_eq!(none.terrain_at("a.toml", 1000), "a.toml");
    }

    #[test]
    fn bad_keys_are_named() {
        let main = TerrainConfig::from_path(&shipped_or_given("terrains/curriculum.toml").unwrap())
            .unwrap();
        let key = |f: FinishConfig| f.validate_against(Some(&main)).unwrap_err().key;
        assert_eq!(
            FinishConfig::default().validate_against(Some(&main)),
            Ok(())
        );
        assert_eq!(finish("", 5).validate_against(Some(&main)), Ok(()));
        assert_eq!(
            key(finish("terrains/curriculum_stairs.toml", 0)),
            "finish.from_iteration"
        );
        assert_eq!(key(finish("no/such/preset.toml", 5)), "finish.terrain");
        // The stair test's preset has one type, straight stairs.
        let e = finish("terrains/stairs_eval.toml", 5)
            .validate_against(Some(&main))
            .unwrap_err();
        assert!(e.reason.contains("terrain types"), "{e}");
        assert_eq!(
            finish("terrains/curriculum_stairs.toml", 5).validate_against(Some(&main)),
            Ok(())
        );
        assert_eq!(FinishConfig::default().validate_against(None), Ok(()));
    }
}
