//! Sine tracking on stairs (docs/eval.md, "eval paper"): the robot starts at the foot of one
//! flight of the stair test and follows velocity commands that vary as sines; measured
//! against commanded velocity, and how much the base's vertical velocity, the joint torques
//! and the joint velocities oscillate, as the RMS of their high-passed signals. The paper's
//! test of whether a gait stays smooth while it tracks on 20 cm stairs.

use serde::{Deserialize, Serialize};

use super::drive::Driver;
use super::gait::{GaitMetrics, gait_metrics};
use super::gait_eval::GaitTrace;
use super::measure::{contact_threshold, foot_contacts, measured_velocity};
use super::stairs::{Direction, Reach, StairTile};
use super::{EvalError, Policy};
use crate::env::VecEnv;
use crate::math::quat_from_wxyz;

/// One command: `offset + amplitude sin(2 pi frequency t)`, per component (vx, vy in m/s,
/// yaw frame; yaw rate in rad/s), t from the segment's start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SineSegment {
    pub name: String,
    pub offset: [f64; 3],
    pub amplitude: [f64; 3],
    pub frequency_hz: f64,
}

impl SineSegment {
    pub fn command(&self, t: f64) -> [f64; 3] {
        let s = (std::f64::consts::TAU * self.frequency_hz * t).sin();
        [0, 1, 2].map(|k| self.offset[k] + self.amplitude[k] * s)
    }
}

/// The test's schedule and filters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SineTrackingConfig {
    /// Each starts afresh at the foot of the flight.
    pub segments: Vec<SineSegment>,
    /// Length of each segment, s; it ends earlier when the base reaches the top landing or
    /// the robot falls.
    pub duration_s: f64,
    /// The first this many seconds of a segment are the start's transient: not measured.
    pub settle_s: f64,
    /// Cut-off of the first-order high-pass filter before the oscillation RMS, Hz. Above the
    /// commands' frequencies, below the stride's: what remains is the gait's own shaking.
    pub highpass_hz: f64,
    /// Foot force above which a foot is in contact, N; 0 = 2% of the robot's weight.
    pub contact_threshold_n: f64,
    /// Contact flickers shorter than this many steps are ignored by the gait metrics.
    pub debounce_steps: usize,
}

impl Default for SineTrackingConfig {
    fn default() -> Self {
        let segment = |name: &str, offset: [f64; 3], amplitude: [f64; 3], f: f64| SineSegment {
            name: name.into(),
            offset,
            amplitude,
            frequency_hz: f,
        };
        SineTrackingConfig {
            // Forward on average, so the robot keeps climbing, with each command component
            // swung in turn; two frequencies for vx.
            segments: vec![
                segment("vx 0.2 Hz", [0.35, 0.0, 0.0], [0.15, 0.0, 0.0], 0.2),
                segment("vx 0.5 Hz", [0.35, 0.0, 0.0], [0.15, 0.0, 0.0], 0.5),
                segment("vy 0.3 Hz", [0.3, 0.0, 0.0], [0.0, 0.2, 0.0], 0.3),
                segment("yaw 0.3 Hz", [0.3, 0.0, 0.0], [0.0, 0.0, 0.4], 0.3),
            ],
            duration_s: 10.0,
            settle_s: 1.0,
            highpass_hz: 1.0,
            contact_threshold_n: 0.0,
            debounce_steps: 2,
        }
    }
}

/// RMS of the high-passed signals, pooled over the measured samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Oscillation {
    /// Base velocity along world z, m/s.
    pub z_velocity: f64,
    /// Joint torque, N m, over every joint.
    pub joint_torque: f64,
    /// Joint velocity, rad/s, over every joint.
    pub joint_velocity: f64,
}

/// One segment's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SineSegmentReport {
    pub segment: SineSegment,
    /// Policy steps driven.
    pub steps: usize,
    /// "time" (ran its duration), "top" (reached the top landing) or "fall".
    pub end: String,
    /// RMS of commanded minus measured vx, vy (m/s) and yaw rate (rad/s).
    pub rms_error: [f64; 3],
    pub oscillation: Oscillation,
}

/// The test's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SineTrackingReport {
    pub height_m: f64,
    pub highpass_hz: f64,
    pub segments: Vec<SineSegmentReport>,
    /// Pooled over every segment's measured samples.
    pub rms_error: [f64; 3],
    pub oscillation: Oscillation,
    pub falls: usize,
    /// Measured time, s.
    pub measured_s: f64,
    /// The gait over the measured samples of every segment.
    pub duty_factor: Vec<f64>,
    pub group_phase_spread: Option<f64>,
    pub group_offset: Option<f64>,
    #[serde(skip)]
    pub trace: SineTrace,
}

/// The time series behind the report: the gait trace (contacts, commanded and measured
/// velocity, segments, falls) and the signals whose oscillation is measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SineTrace {
    pub gait: GaitTrace,
    /// Base velocity along world z, m/s, per sample.
    pub z_velocity: Vec<f64>,
    /// |tau| over the joints, N m, per sample.
    pub torque_norm: Vec<f64>,
    /// |qdot| over the joints, rad/s, per sample.
    pub joint_speed_norm: Vec<f64>,
}

/// First-order high-pass filter (discrete RC: y_k = a (y_{k-1} + x_k - x_{k-1}),
/// a = RC / (RC + dt), RC = 1 / (2 pi cutoff)), started at rest on the first sample.
pub fn highpass(x: &[f64], dt: f64, cutoff_hz: f64) -> Vec<f64> {
    let rc = 1.0 / (std::f64::consts::TAU * cutoff_hz);
    let a = rc / (rc + dt);
    let mut y = Vec::with_capacity(x.len());
    let mut prev = 0.0;
    for k in 0..x.len() {
        let v = if k == 0 {
            0.0
        } else {
            a * (prev + x[k] - x[k - 1])
        };
        y.push(v);
        prev = v;
    }
    y
}

/// Sums of squares and counts, so figures pool over segments as RMS.
#[derive(Debug, Clone, Copy, Default)]
struct SquareSums {
    error: [f64; 3],
    z: f64,
    torque: f64,
    velocity: f64,
    samples: usize,
    joint_samples: usize,
}

impl SquareSums {
    fn add(&mut self, o: &SquareSums) {
        for k in 0..3 {
            self.error[k] += o.error[k];
        }
        self.z += o.z;
        self.torque += o.torque;
        self.velocity += o.velocity;
        self.samples += o.samples;
        self.joint_samples += o.joint_samples;
    }

    fn rms(&self) -> ([f64; 3], Oscillation) {
        let root = |s: f64, n: usize| if n == 0 { 0.0 } else { (s / n as f64).sqrt() };
        (
            self.error.map(|e| root(e, self.samples)),
            Oscillation {
                z_velocity: root(self.z, self.samples),
                joint_torque: root(self.torque, self.joint_samples),
                joint_velocity: root(self.velocity, self.joint_samples),
            },
        )
    }
}

/// What one segment recorded, one sample per policy step after the step.
struct SegmentSamples {
    command: Vec<[f64; 3]>,
    measured: Vec<[f64; 3]>,
    z_velocity: Vec<f64>,
    /// `[joints][samples]`.
    torque: Vec<Vec<f64>>,
    joint_velocity: Vec<Vec<f64>>,
    /// `[feet][samples]`.
    contact: Vec<Vec<bool>>,
    end: &'static str,
}

/// Runs the test on env 0 of `env` (built on terrains/stairs_eval.toml with
/// [`super::evaluation_config`]), up the flight of `tile`.
pub fn eval_sine_tracking(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    tile: &StairTile,
    cfg: &SineTrackingConfig,
) -> Result<SineTrackingReport, EvalError> {
    let dt = env.policy_dt();
    let robot = env.robot();
    let threshold = contact_threshold(cfg.contact_threshold_n, robot.model.total_mass());
    let groups = robot.gait_groups.clone();
    let feet = robot.config.feet.clone();
    let joints = env.num_actions();
    let flight = tile.flight(Direction::Up, Reach::default(), 0.0);
    let origin_z = env.ground_height(flight.start_x, tile.centre_y);
    let steps = (cfg.duration_s / dt).round() as usize;
    let settle = ((cfg.settle_s / dt).round() as usize).min(steps);

    let mut driver = Driver::new(env, policy)?;
    let mut trace = SineTrace {
        gait: GaitTrace {
            dt,
            contact: vec![Vec::new(); feet.len()],
            feet,
            ..GaitTrace::default()
        },
        ..SineTrace::default()
    };
    let mut reports = Vec::new();
    let mut pooled = SquareSums::default();
    let mut windows: Vec<Vec<Vec<bool>>> = Vec::new();
    let mut falls = 0;
    for segment in &cfg.segments {
        driver
            .env
            .reset_at(0, [flight.start_x, tile.centre_y, origin_z], 0.0);
        driver.policy.reset();
        let s = drive_segment(&mut driver, segment, steps, flight.goal_x, threshold);
        falls += (s.end == "fall") as usize;
        let n = s.command.len();
        let first = settle.min(n);
        let mut sums = SquareSums::default();
        for k in first..n {
            for c in 0..3 {
                sums.error[c] += (s.command[k][c] - s.measured[k][c]).powi(2);
            }
        }
        let z = highpass(&s.z_velocity, dt, cfg.highpass_hz);
        sums.z = z[first..].iter().map(|v| v * v).sum();
        sums.samples = n - first;
        for j in 0..joints {
            let t = highpass(&s.torque[j], dt, cfg.highpass_hz);
            let v = highpass(&s.joint_velocity[j], dt, cfg.highpass_hz);
            sums.torque += t[first..].iter().map(|x| x * x).sum::<f64>();
            sums.velocity += v[first..].iter().map(|x| x * x).sum::<f64>();
        }
        sums.joint_samples = joints * (n - first);
        pooled.add(&sums);
        let (rms_error, oscillation) = sums.rms();
        reports.push(SineSegmentReport {
            segment: segment.clone(),
            steps: n,
            end: s.end.to_string(),
            rms_error,
            oscillation,
        });
        windows.push(s.contact.iter().map(|c| c[first..].to_vec()).collect());
        append(&mut trace, &segment.name, &s, first, dt);
    }
    let (rms_error, oscillation) = pooled.rms();
    let GaitMetrics {
        duty_factor,
        group_phase_spread,
        group_offset,
        ..
    } = gait_metrics(&windows, &groups, cfg.debounce_steps);
    Ok(SineTrackingReport {
        height_m: tile.riser_m,
        highpass_hz: cfg.highpass_hz,
        segments: reports,
        rms_error,
        oscillation,
        falls,
        measured_s: pooled.samples as f64 * dt,
        duty_factor,
        group_phase_spread,
        group_offset,
        trace,
    })
}

/// Drives one segment from the current state: at most `steps` policy steps, until the base
/// passes `goal_x` or the robot falls.
fn drive_segment(
    driver: &mut Driver<'_>,
    segment: &SineSegment,
    steps: usize,
    goal_x: f64,
    threshold: f64,
) -> SegmentSamples {
    let dt = driver.env.policy_dt();
    let joints = driver.env.num_actions();
    let feet = driver.env.robot().feet.len();
    let mut s = SegmentSamples {
        command: Vec::new(),
        measured: Vec::new(),
        z_velocity: Vec::new(),
        torque: vec![Vec::new(); joints],
        joint_velocity: vec![Vec::new(); joints],
        contact: vec![Vec::new(); feet],
        end: "time",
    };
    for k in 0..steps {
        let command = segment.command(k as f64 * dt);
        if driver.step(command).done {
            s.end = "fall";
            break;
        }
        let state = driver.env.state(0);
        s.command.push(command);
        s.measured.push(measured_velocity(state));
        let q = quat_from_wxyz(state.base_quat);
        let v = q * nalgebra::Vector3::from(state.lin_vel);
        s.z_velocity.push(v.z);
        for j in 0..joints {
            s.torque[j].push(state.torques[j]);
            s.joint_velocity[j].push(state.qdot[j]);
        }
        for (series, on) in s.contact.iter_mut().zip(foot_contacts(state, threshold)) {
            series.push(on);
        }
        if state.base_pos[0] >= goal_x {
            s.end = "top";
            break;
        }
    }
    s
}

/// Appends a segment's samples to the trace, its measured window starting at `first`.
fn append(trace: &mut SineTrace, name: &str, s: &SegmentSamples, first: usize, dt: f64) {
    let start = trace.gait.time.len();
    let n = s.command.len();
    for k in 0..n {
        trace.gait.time.push((start + k) as f64 * dt);
        let norm = |x: &[Vec<f64>]| x.iter().map(|j| j[k] * j[k]).sum::<f64>().sqrt();
        trace.torque_norm.push(norm(&s.torque));
        trace.joint_speed_norm.push(norm(&s.joint_velocity));
    }
    trace.gait.command.extend(&s.command);
    trace.gait.measured.extend(&s.measured);
    trace.z_velocity.extend(&s.z_velocity);
    for (all, c) in trace.gait.contact.iter_mut().zip(&s.contact) {
        all.extend(c);
    }
    trace
        .gait
        .segments
        .push((name.to_string(), start, start + first, start + n));
    if s.end == "fall" && n > 0 {
        trace.gait.falls.push(start + n - 1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The discrete filter's steady-state gain on a sine of frequency f is, to first order in
    /// dt, the continuous RC filter's (f / fc) / sqrt(1 + (f / fc)^2); a constant is removed.
    #[test]
    fn highpass_gain_matches_the_rc_filter() {
        let dt = 0.001;
        let fc = 1.0;
        for f in [0.2, 1.0, 5.0] {
            let n = (20.0 / dt) as usize;
            let x: Vec<f64> = (0..n)
                .map(|k| 3.0 + (std::f64::consts::TAU * f * k as f64 * dt).sin())
                .collect();
            let y = highpass(&x, dt, fc);
            // The last 10 s: transients (time constant 0.16 s) have died out.
            let tail = &y[n / 2..];
            let rms = (tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64).sqrt();
            let r = f / fc;
            let expected = r / (1.0 + r * r).sqrt() / 2f64.sqrt();
            assert!(
                (rms - expected).abs() < 0.01 * expected,
                "f {f}: rms {rms}, expected {expected}"
            );
        }
    }

    #[test]
    fn a_segment_command_is_its_sine() {
        let s = SineSegment {
            name: "vy".into(),
            offset: [0.3, 0.0, 0.1],
            amplitude: [0.0, 0.2, 0.0],
            frequency_hz: 0.25,
        };
        assert_eq!(s.command(0.0), [0.3, 0.0, 0.1]);
        let quarter = s.command(1.0);
        assert!((quarter[1] - 0.2).abs() < 1e-12 && quarter[0] == 0.3);
    }
}
