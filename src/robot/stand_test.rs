//! The standing test of `robots --simulate`: hold the nominal pose under the robot's own
//! actuation on flat ground and judge the result, so a model that falls over, sinks through
//! the floor or stands far from its target height fails instead of passing silently.

use super::Robot;
use crate::control::PdController;
use crate::mj::{Data, MjError};

/// Largest roll or pitch during the test, degrees, before the robot counts as fallen.
pub const MAX_TILT_DEG: f64 = 30.0;
/// Largest relative distance of the final base height from `base_height_target`.
pub const HEIGHT_TOLERANCE: f64 = 0.10;
/// A base lower than this fraction of its target at any time has sunk (or fell through).
pub const SINK_FRACTION: f64 = 0.5;

/// What the standing test measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandResult {
    pub seconds: f64,
    /// Base height at the end, m (above the flat ground at z = 0).
    pub final_height: f64,
    pub min_height: f64,
    /// Largest |roll| or |pitch| seen, degrees.
    pub max_tilt_deg: f64,
    pub target: f64,
}

impl StandResult {
    /// Final height relative to the target, signed (0.05 = 5 % too high).
    pub fn height_error(&self) -> f64 {
        (self.final_height - self.target) / self.target
    }

    /// `Err(reason)` when the robot fell (tilt above [`MAX_TILT_DEG`]), sank (base below
    /// [`SINK_FRACTION`] of its target, or not finite) or ended more than
    /// [`HEIGHT_TOLERANCE`] from its target height.
    pub fn verdict(&self) -> Result<(), String> {
        if !(self.final_height.is_finite() && self.min_height.is_finite()) {
            return Err("the simulation diverged (the base height is not finite)".into());
        }
        if self.max_tilt_deg > MAX_TILT_DEG {
            return Err(format!(
                "it fell over: tilted {:.1} degrees (limit {MAX_TILT_DEG})",
                self.max_tilt_deg
            ));
        }
        if self.min_height < SINK_FRACTION * self.target {
            return Err(format!(
                "it sank: the base went down to {:.3} m, under {:.0} % of its target {:.3} m",
                self.min_height,
                SINK_FRACTION * 100.0,
                self.target
            ));
        }
        if self.height_error().abs() > HEIGHT_TOLERANCE {
            return Err(format!(
                "it ended at {:.3} m, {:+.1} % from its target height {:.3} m (limit {:.0} %)",
                self.final_height,
                100.0 * self.height_error(),
                self.target,
                100.0 * HEIGHT_TOLERANCE
            ));
        }
        Ok(())
    }
}

impl Robot {
    /// Holds the nominal pose for `seconds` from a standing start at the origin, with the
    /// robot's nominal gains (or its servos), at the model's timestep.
    pub fn hold_stand(&self, seconds: f64) -> Result<StandResult, MjError> {
        let model = &self.model;
        let pd = PdController::nominal(self);
        let mut data = Data::new(model);
        self.place_standing(&mut data, [0.0, 0.0], 0.0);
        let steps = (seconds / model.timestep()).round() as usize;
        let mut tilt: f64 = 0.0;
        let mut min_height = f64::INFINITY;
        for _ in 0..steps {
            pd.apply(self, &self.config.nominal_pose, &mut data);
            data.step(model)?;
            let (roll, pitch) = crate::math::roll_pitch(self.base_quat(&data));
            tilt = tilt.max(roll.abs().max(pitch.abs()).to_degrees());
            let z = self.base_position(&data)[2];
            min_height = if z.is_finite() { min_height.min(z) } else { z };
            if !z.is_finite() {
                break;
            }
        }
        Ok(StandResult {
            seconds,
            final_height: self.base_position(&data)[2],
            min_height,
            max_tilt_deg: tilt,
            target: self.config.base_height_target,
        })
    }
}
