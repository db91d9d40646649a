//! An exact narrow phase for primitives against a heightfield, installed in MuJoCo's
//! collision table and chosen per model.
//!
//! MuJoCo's own heightfield collider treats every triangle of the grid under a geom as a
//! convex prism and runs its general convex solver on each, so a foot resting on flat ground
//! gets one contact per prism it overlaps, each from an iterative solve. This one works on the
//! triangulated surface itself (the same triangles, split along the same diagonal): it finds
//! the faces, ridge edges and peak vertices whose Voronoi regions hold the geom's nearest
//! points, in closed form, and reports one contact for each. `docs/terrain.md`, "Exact terrain
//! contacts", gives the rules and `tests/terrain_collider.rs` checks them against MuJoCo.
//!
//! Spheres, capsules and boxes are handled; every other pair (cylinders, ellipsoids, meshes)
//! keeps MuJoCo's function, as do models that choose MuJoCo's collider.

mod capsule;
mod contacts;
mod cuboid;
mod install;
mod registry;
mod sphere;
mod surface;

pub(super) use install::install;

use serde::{Deserialize, Serialize};

/// Which narrow phase handles a model's primitive-heightfield pairs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TerrainCollider {
    /// MuJoCo's own convex-prism collider.
    #[default]
    Mujoco,
    /// gaitforge's exact primitive-vs-surface collider.
    Exact,
}

impl TerrainCollider {
    pub const ALL: [TerrainCollider; 2] = [TerrainCollider::Mujoco, TerrainCollider::Exact];

    pub fn name(self) -> &'static str {
        match self {
            TerrainCollider::Mujoco => "mujoco",
            TerrainCollider::Exact => "exact",
        }
    }
}

impl std::fmt::Display for TerrainCollider {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for TerrainCollider {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TerrainCollider::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| format!("unknown terrain collider `{s}` (expected mujoco or exact)"))
    }
}

/// Registers or unregisters a model pointer; false when the registry is full.
pub(super) fn set_for(m: *mut super::sys::mjModel, collider: TerrainCollider) -> bool {
    match collider {
        TerrainCollider::Exact => registry::add(m),
        TerrainCollider::Mujoco => {
            registry::remove(m);
            true
        }
    }
}
