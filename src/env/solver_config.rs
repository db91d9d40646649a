//! `[env.solver]`: MuJoCo solver options the env may set over the MJCF's `<option>`, so a
//! policy can be checked under contact models it was not trained with (`eval sim2sim`).

use serde::{Deserialize, Serialize};

use crate::config::{InvalidValue, Validate, check};
use crate::mj::Model;

/// Friction cone model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ConeChoice {
    /// The MJCF's `<option cone>` (MuJoCo's default: pyramidal).
    #[default]
    Model,
    Pyramidal,
    Elliptic,
}

/// Solver options; the defaults keep the model's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// `model`, `pyramidal` or `elliptic`.
    pub cone: ConeChoice,
    /// Solver tolerance (MuJoCo's default 1e-8); 0 keeps the model's; not negative.
    pub tolerance: f64,
}

impl SolverConfig {
    /// Sets what this config asks for on `model`.
    pub fn apply(&self, model: &mut Model) {
        match self.cone {
            ConeChoice::Model => {}
            ConeChoice::Pyramidal => model.set_elliptic_cones(false),
            ConeChoice::Elliptic => model.set_elliptic_cones(true),
        }
        if self.tolerance > 0.0 {
            model.set_solver_tolerance(self.tolerance);
        }
    }
}

impl Validate for SolverConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        check::non_negative("tolerance", self.tolerance)
    }
}
