//! The per-env arena (MuJoCo's `<size memory>`: contacts, constraints and scratch of one
//! mjData). Every env holds one, so its size is most of an env's memory: a published model that
//! sets none gets MuJoCo's default, tens of MB per env. Without a size in the robot TOML or the
//! MJCF, the arena is measured by a short probe rollout on the env's ground and given a margin
//! (docs/robots.md, "Memory").

use super::{ArenaSetting, Robot};
use crate::control::PdController;
use crate::mj::{Data, MjError, TerrainCollider};
use crate::terrain::HeightGrid;

/// Arena of the probe's own data blocks, bytes: far above any legged robot's need.
const PROBE_ARENA: usize = 256 << 20;
/// The arena given is this many times the probe's high water...
const MARGIN: usize = 2;
/// ...and at least this, bytes.
const MIN_ARENA: usize = 256 << 10;
/// Sizes are rounded up to a multiple of this, bytes.
const GRANULE: usize = 64 << 10;
/// Probe spawn points at most (tiles of the grid).
const MAX_PROBE_POINTS: usize = 24;
/// Seconds each probe scenario runs.
const PROBE_SECONDS: f64 = 1.0;

/// Where the arena size came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArenaSource {
    /// The robot TOML's `[terrain_contacts] arena`.
    Config,
    /// The robot TOML's `[terrain_contacts] exact_arena` (exact collider on).
    ExactConfig,
    /// The MJCF's `<size memory>`.
    Mjcf,
    /// A probe rollout; its high water, bytes.
    Probe { high_water: usize },
}

/// The arena chosen for a robot's envs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArenaSize {
    pub bytes: usize,
    pub source: ArenaSource,
}

impl std::fmt::Display for ArenaSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kib = |b: usize| b as f64 / 1024.0;
        write!(f, "{:.0} KiB per env (", kib(self.bytes))?;
        match self.source {
            ArenaSource::Config => write!(f, "the robot TOML's `arena`)"),
            ArenaSource::ExactConfig => write!(f, "the robot TOML's `exact_arena`)"),
            ArenaSource::Mjcf => write!(f, "the MJCF's <size memory>)"),
            ArenaSource::Probe { high_water } => write!(
                f,
                "measured: {MARGIN} x the probe's high water of {:.0} KiB)",
                kib(high_water)
            ),
        }
    }
}

impl Robot {
    /// Chooses and sets the arena of the robot's model for envs on `grid` (`None`: flat
    /// ground), after the terrain collider is set: the TOML's `arena`, else its `exact_arena`
    /// with the exact collider, else the MJCF's `<size memory>`, else a probe.
    pub fn size_arena(&mut self, grid: Option<&HeightGrid>) -> Result<ArenaSize, MjError> {
        let contacts = &self.config.terrain_contacts;
        // Both keys were checked when the TOML was read; a config built in code with a bad
        // value falls through to the probe.
        let setting = contacts.arena_setting().ok().flatten();
        let exact = contacts.exact_arena_bytes().ok().flatten();
        let chosen = match setting {
            Some(ArenaSetting::Bytes(bytes)) => ArenaSize {
                bytes,
                source: ArenaSource::Config,
            },
            Some(ArenaSetting::Auto) => self.probe(grid)?,
            None => match (exact, self.model.terrain_collider()) {
                (Some(bytes), TerrainCollider::Exact) => ArenaSize {
                    bytes,
                    source: ArenaSource::ExactConfig,
                },
                _ => match self.model.declared_arena_bytes() {
                    Some(bytes) => ArenaSize {
                        bytes,
                        source: ArenaSource::Mjcf,
                    },
                    None => self.probe(grid)?,
                },
            },
        };
        self.model.set_arena_bytes(chosen.bytes);
        Ok(ArenaSize {
            bytes: self.model.arena_bytes(),
            ..chosen
        })
    }

    fn probe(&self, grid: Option<&HeightGrid>) -> Result<ArenaSize, MjError> {
        let high_water = self.arena_high_water(grid)?;
        let bytes = (high_water * MARGIN).max(MIN_ARENA).div_ceil(GRANULE) * GRANULE;
        Ok(ArenaSize {
            bytes,
            source: ArenaSource::Probe { high_water },
        })
    }

    /// The largest arena use of two scenarios at each probe point: standing while the joints
    /// swing through a quarter of a radian, and a fall from 0.3 m at 60 degrees of roll (the
    /// body on the ground makes the most contacts). Deterministic: no random numbers.
    pub fn arena_high_water(&self, grid: Option<&HeightGrid>) -> Result<usize, MjError> {
        let mut model = self.model.clone();
        model.set_arena_bytes(PROBE_ARENA);
        let pd = PdController::nominal(self);
        let points: Vec<[f64; 3]> = match grid {
            None => vec![[0.0; 3]],
            Some(g) => {
                let step = (g.tiles().len() / MAX_PROBE_POINTS).max(1);
                g.tiles().iter().step_by(step).map(|t| t.origin).collect()
            }
        };
        let steps = (PROBE_SECONDS / model.timestep()).ceil() as usize;
        let mut targets = self.config.nominal_pose.clone();
        let mut high_water = 0;
        for p in &points {
            for fall in [false, true] {
                let mut data = Data::new(&model);
                let mut base = [p[0], p[1], p[2] + self.spawn_height];
                if fall {
                    base[2] += 0.3;
                }
                self.place_at_in(&model, &mut data, base);
                if fall {
                    let half = 30f64.to_radians();
                    let r = self.root_qpos_adr;
                    data.qpos_mut()[r + 3..r + 7].copy_from_slice(&[
                        half.cos(),
                        half.sin(),
                        0.0,
                        0.0,
                    ]);
                }
                for k in 0..steps {
                    let t = k as f64 * model.timestep();
                    for (j, target) in targets.iter_mut().enumerate() {
                        let phase = j as f64 * 0.7;
                        *target = self.config.nominal_pose[j]
                            + 0.25 * (2.0 * std::f64::consts::PI * 2.0 * t + phase).sin();
                    }
                    pd.apply(self, &targets, &mut data);
                    if data.step(&model).is_err() {
                        break;
                    }
                }
                high_water = high_water.max(data.arena_high_water());
            }
        }
        Ok(high_water)
    }
}
