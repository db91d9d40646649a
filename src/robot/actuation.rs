//! How the policy's joint targets become forces: the robot TOML's `actuation` key and the
//! classification of each driven joint's actuator (docs/robots.md, "Actuators").
//!
//! gaitforge's PD law is tau = Kp (q* - q) - Kd qdot, clipped at the torque limits. A published
//! model often drives its joints with MuJoCo position servos instead (`<position>`, or a
//! `<general>` with an affine bias); writing a torque into such a servo's ctrl would make it a
//! position target. So every driven actuator is classified at load and, by default, rebuilt
//! as a unit torque motor in the compiled model.

use serde::{Deserialize, Serialize};

use crate::mj::{Actuator, ActuatorBias, ActuatorDyn, ActuatorGain, ActuatorTrn, Model};

/// The robot TOML's `actuation`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Actuation {
    /// Every driven actuator becomes a torque motor (gain 1, gear 1, no bias, ctrl range the
    /// torque limits); gaitforge's PD law computes the torque. The default.
    #[default]
    Torque,
    /// The model's own position servos are driven with joint targets; their kp and kv act,
    /// the TOML's `kp`, `kd` and the gain randomization do not. Motors are refused.
    Servo,
}

/// What an actuator is, as far as driving one joint goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ActuatorClass {
    /// force = gain * ctrl, no bias: a torque source.
    Motor { gain: f64 },
    /// force = kp * ctrl - kp * q - kv * qdot: a position servo (`<position>`, or a
    /// `<general>` written as one).
    PositionServo { kp: f64, kv: f64 },
}

/// Classifies an actuator that drives a joint, or says in words why it cannot drive one.
pub fn classify(a: &Actuator) -> Result<ActuatorClass, String> {
    if a.trn != ActuatorTrn::Joint {
        return Err(format!(
            "it acts through a {:?} transmission; gaitforge drives joints directly",
            a.trn
        ));
    }
    match (a.dynamics, a.gain, a.bias) {
        (ActuatorDyn::Muscle, ..) | (_, ActuatorGain::Muscle, _) | (.., ActuatorBias::Muscle) => {
            Err("it is a muscle".into())
        }
        (ActuatorDyn::Integrator, ..) => {
            Err("it is an integrated-velocity servo (integrator dynamics)".into())
        }
        (ActuatorDyn::Filter | ActuatorDyn::Other, ..) => Err(
            "it has activation dynamics (a filter or time constant); remove `timeconst` or use a motor"
                .into(),
        ),
        (_, ActuatorGain::Affine | ActuatorGain::Other, _) => {
            Err("its gain depends on the state (a damper, cylinder or user gain)".into())
        }
        (ActuatorDyn::None, ActuatorGain::Fixed, ActuatorBias::None) => Ok(ActuatorClass::Motor {
            gain: a.gainprm[0],
        }),
        (ActuatorDyn::None, ActuatorGain::Fixed, ActuatorBias::Affine) => {
            let kp = a.gainprm[0];
            let [b0, b1, b2] = a.biasprm;
            let servo = kp > 0.0 && b0 == 0.0 && (b1 + kp).abs() <= 1e-12 * kp.max(1.0);
            if servo {
                Ok(ActuatorClass::PositionServo { kp, kv: 0.0 - b2 })
            } else if b1 == 0.0 && b2 < 0.0 {
                Err("it is a velocity servo".into())
            } else {
                Err(format!(
                    "its affine bias ({b0}, {b1}, {b2}) with gain {kp} is not a position servo's (0, -kp, -kv)"
                ))
            }
        }
        _ => Err("its bias type is not one gaitforge knows".into()),
    }
}

/// What [`apply`] did to one actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Applied {
    /// A unit torque motor already; left as it was.
    Kept,
    /// Rebuilt as a unit torque motor (it was this).
    Converted(ActuatorClass),
    /// A position servo driven with targets (servo actuation).
    Servo { kp: f64, kv: f64 },
}

/// Puts `actuation` on actuator `id` of `model` (limit: the joint's torque limit, N m).
/// Errors say why, in words, for the caller to wrap with the file and the actuator's name.
pub fn apply(
    model: &mut Model,
    id: usize,
    actuation: Actuation,
    limit: f64,
) -> Result<Applied, String> {
    let a = model.actuator(id);
    let class = classify(&a)?;
    match (actuation, class) {
        (Actuation::Torque, ActuatorClass::Motor { gain }) if gain == 1.0 && a.gear == 1.0 => {
            Ok(Applied::Kept)
        }
        (Actuation::Torque, class) => {
            if model.set_actuator_torque_motor(id, limit) {
                Ok(Applied::Converted(class))
            } else {
                Err("it has activation state, which cannot be removed after compiling".into())
            }
        }
        (Actuation::Servo, ActuatorClass::PositionServo { kp, kv }) => {
            if a.gear != 1.0 {
                return Err(format!(
                    "its gear is {}; servo actuation needs gear 1, or use `actuation = \"torque\"`",
                    a.gear
                ));
            }
            Ok(Applied::Servo { kp, kv })
        }
        (Actuation::Servo, ActuatorClass::Motor { .. }) => Err(
            "it is a motor, which has no position servo to drive: use `actuation = \"torque\"`"
                .into(),
        ),
    }
}

/// The joint torque actuator `id` of `model` can apply, N m, when its MJCF limits it: its
/// force range times its gear, else its ctrl range times gain and gear for a motor.
pub fn model_torque_limit(model: &Model, id: usize) -> Option<f64> {
    let a = model.actuator(id);
    let gear = a.gear.abs();
    if let Some([lo, hi]) = a.forcerange {
        return Some(lo.abs().max(hi.abs()) * gear);
    }
    match classify(&a) {
        Ok(ActuatorClass::Motor { gain }) => a
            .ctrlrange
            .map(|[lo, hi]| lo.abs().max(hi.abs()) * gain.abs() * gear),
        _ => None,
    }
}
