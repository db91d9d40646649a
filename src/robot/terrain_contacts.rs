//! A robot's `[terrain_contacts]` table: which narrow phase its geoms use against heightfields,
//! and the per-env arena when that is the exact collider (`docs/robots.md`).

use serde::{Deserialize, Serialize};

use super::{Robot, RobotError};
use crate::config::InvalidValue;
use crate::mj::{MjError, Model, TerrainCollider};

/// `[terrain_contacts]` of a robot TOML; every key optional.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TerrainContacts {
    /// `mujoco` (MuJoCo's convex-prism collider, the default) or `exact`.
    pub collider: TerrainCollider,
    /// Per-env arena when the exact collider is on, written as MuJoCo's `<size memory>`
    /// ("1536K", "1.5M", plain bytes); absent keeps the MJCF's own.
    pub exact_arena: Option<String>,
    /// Per-env arena with either collider: a size as for `exact_arena`, or `auto` (measured by
    /// a probe rollout on the env's ground). Absent: `exact_arena` with the exact collider,
    /// else the MJCF's `<size memory>`, else `auto`.
    pub arena: Option<String>,
}

/// The `arena` key read: a size, or the probe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArenaSetting {
    Bytes(usize),
    Auto,
}

impl TerrainContacts {
    /// `exact_arena` in bytes (`None` when absent); the error names the key.
    pub fn exact_arena_bytes(&self) -> Result<Option<usize>, InvalidValue> {
        self.exact_arena
            .as_deref()
            .map(|text| {
                parse_byte_size(text).map_err(|reason| InvalidValue::new("exact_arena", reason))
            })
            .transpose()
    }

    /// `arena` read (`None` when absent); the error names the key.
    pub fn arena_setting(&self) -> Result<Option<ArenaSetting>, InvalidValue> {
        self.arena
            .as_deref()
            .map(|text| {
                if text.trim().eq_ignore_ascii_case("auto") {
                    Ok(ArenaSetting::Auto)
                } else {
                    parse_byte_size(text)
                        .map(ArenaSetting::Bytes)
                        .map_err(|reason| {
                            InvalidValue::new("arena", format!("{reason}, or \"auto\""))
                        })
                }
            })
            .transpose()
    }

    /// Puts `collider` on `model`, with the exact arena when `collider` is exact.
    pub fn apply(&self, model: &mut Model, collider: TerrainCollider) -> Result<(), MjError> {
        model.set_terrain_collider(collider)?;
        if collider == TerrainCollider::Exact {
            // Checked when the robot TOML was read; a config built in code that is wrong here
            // keeps the MJCF's arena.
            if let Ok(Some(bytes)) = self.exact_arena_bytes() {
                model.set_arena_bytes(bytes);
            }
        }
        Ok(())
    }
}

impl Robot {
    /// Puts `collider` (with the robot's exact arena) on the robot's model; randomized copies
    /// made afterwards inherit both.
    pub fn use_terrain_collider(&mut self, collider: TerrainCollider) -> Result<(), RobotError> {
        self.config
            .terrain_contacts
            .apply(&mut self.model, collider)
            .map_err(|source| RobotError::Model {
                config: self.config_path.clone(),
                source,
            })
    }
}

/// Bytes from a size written as MuJoCo's `memory` attribute: a number with an optional suffix
/// K, M, G or T (powers of 1024, either case), fractions allowed with a suffix ("1.5M");
/// rounded up to whole bytes. Must be positive.
pub fn parse_byte_size(text: &str) -> Result<usize, String> {
    let bad = || {
        format!(
            "{text:?} is not a size: give bytes or a number with K, M, G or T, e.g. \"1536K\" or \"1.5M\""
        )
    };
    let trimmed = text.trim();
    let (number, shift) = match trimmed.chars().last().map(|c| c.to_ascii_uppercase()) {
        Some('K') => (&trimmed[..trimmed.len() - 1], 10),
        Some('M') => (&trimmed[..trimmed.len() - 1], 20),
        Some('G') => (&trimmed[..trimmed.len() - 1], 30),
        Some('T') => (&trimmed[..trimmed.len() - 1], 40),
        _ => (trimmed, 0),
    };
    let bytes = if shift == 0 {
        number.parse::<u64>().map_err(|_| bad())? as f64
    } else {
        let value: f64 = number.parse().map_err(|_| bad())?;
        if !value.is_finite() {
            return Err(bad());
        }
        (value * (1u64 << shift) as f64).ceil()
    };
    if bytes < 1.0 {
        return Err(format!("{text:?} must be positive"));
    }
    if bytes > (isize::MAX as f64) {
        return Err(format!("{text:?} is too large"));
    }
    Ok(bytes as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_as_mujoco_memory() {
        assert_eq!(parse_byte_size("1536K"), Ok(1536 * 1024));
        assert_eq!(parse_byte_size("1.5M"), Ok(1_572_864));
        assert_eq!(parse_byte_size("4m"), Ok(4 << 20));
        assert_eq!(parse_byte_size("1G"), Ok(1 << 30));
        assert_eq!(parse_byte_size("65536"), Ok(65536));
        assert_eq!(parse_byte_size("0.001K"), Ok(2));
        for bad in [
            "", "M", "1.5", "-1M", "1.5X", "abc", "0", "0K", "nanM", "infK",
        ] {
            assert!(parse_byte_size(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn the_arena_applies_only_with_the_exact_collider() {
        let contacts = TerrainContacts {
            collider: TerrainCollider::Mujoco,
            exact_arena: Some("1536K".into()),
            arena: None,
        };
        let mjcf =
            crate::shipped_files::shipped_path(std::path::Path::new("mjcf/hexapod.xml")).unwrap();
        let mut model = Model::from_xml_path(&mjcf).unwrap();
        let own = model.arena_bytes();
        contacts.apply(&mut model, TerrainCollider::Mujoco).unwrap();
        assert_eq!(model.arena_bytes(), own);
        contacts.apply(&mut model, TerrainCollider::Exact).unwrap();
        assert_eq!(model.terrain_collider(), TerrainCollider::Exact);
        assert_eq!(model.arena_bytes(), 1536 * 1024);
        assert_eq!(model.clone().arena_bytes(), 1536 * 1024);
    }
}
