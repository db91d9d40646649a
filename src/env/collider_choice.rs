//! `env.terrain_collider`: the training config's say over the robot's terrain collider.

use serde::{Deserialize, Serialize};

use crate::mj::TerrainCollider;

/// Which narrow phase the envs' geoms use against heightfields: the robot TOML's
/// `[terrain_contacts] collider` (`robot`, the default) or one named here.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ColliderChoice {
    /// The robot TOML's choice.
    #[default]
    Robot,
    /// MuJoCo's own convex-prism collider.
    Mujoco,
    /// gaitforge's exact primitive-vs-surface collider.
    Exact,
}

impl ColliderChoice {
    /// The collider to use for a robot whose TOML chose `robot`.
    pub fn resolve(self, robot: TerrainCollider) -> TerrainCollider {
        match self {
            ColliderChoice::Robot => robot,
            ColliderChoice::Mujoco => TerrainCollider::Mujoco,
            ColliderChoice::Exact => TerrainCollider::Exact,
        }
    }
}

impl From<TerrainCollider> for ColliderChoice {
    fn from(c: TerrainCollider) -> Self {
        match c {
            TerrainCollider::Mujoco => ColliderChoice::Mujoco,
            TerrainCollider::Exact => ColliderChoice::Exact,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_defers_and_the_others_override() {
        for robot in TerrainCollider::ALL {
            assert_eq!(ColliderChoice::Robot.resolve(robot), robot);
            for named in TerrainCollider::ALL {
                assert_eq!(ColliderChoice::from(named).resolve(robot), named);
            }
        }
        let toml: std::collections::BTreeMap<String, ColliderChoice> =
            toml::from_str("a = \"robot\"\nb = \"exact\"").unwrap();
        assert_eq!(toml["a"], ColliderChoice::Robot);
        assert_eq!(toml["b"], ColliderChoice::Exact);
    }
}
