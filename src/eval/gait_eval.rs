//! `eval gait`: a fixed set of commands, the gait metrics and velocity tracking they produce.

use serde::{Deserialize, Serialize};

use super::clips::Clips;
use super::{EvalError, Policy};
use crate::env::VecEnv;

use super::drive::Driver;
use super::gait::{GaitMetrics, gait_metrics, tracking_rms};
use super::measure::{contact_threshold, foot_contacts, measured_velocity};

/// One command held for a while.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalCommand {
    pub name: String,
    /// vx, vy (m/s, yaw frame), yaw rate (rad/s).
    pub velocity: [f64; 3],
    /// How long it is held, s.
    pub seconds: f64,
}

/// How to evaluate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitEvalConfig {
    /// Driven in order, without resets in between.
    pub commands: Vec<EvalCommand>,
    /// The first this many seconds of every command are transients: not measured.
    pub discard_s: f64,
    /// Foot force above which a foot is in contact, N; 0 = 2% of the robot's weight.
    pub contact_threshold_n: f64,
    /// Contact or swing runs shorter than this many steps are flickers (see
    /// [`super::gait::debounce`]).
    pub debounce_steps: usize,
}

impl Default for GaitEvalConfig {
    /// The command set: forward 0.5 m/s, backward 0.3 m/s, sideways (left) 0.3 m/s,
    /// turning (left) 0.5 rad/s, 4 s each, the first second of each discarded.
    fn default() -> Self {
        let cmd = |name: &str, velocity| EvalCommand {
            name: name.into(),
            velocity,
            seconds: 4.0,
        };
        GaitEvalConfig {
            commands: vec![
                cmd("forward", [0.5, 0.0, 0.0]),
                cmd("backward", [-0.3, 0.0, 0.0]),
                cmd("sideways", [0.0, 0.3, 0.0]),
                cmd("turning", [0.0, 0.0, 0.5]),
            ],
            discard_s: 1.0,
            contact_threshold_n: 0.0,
            debounce_steps: 2,
        }
    }
}

/// Metrics of one command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentReport {
    pub name: String,
    pub command: [f64; 3],
    pub duty_factor: Vec<f64>,
    pub phase: Vec<Option<f64>>,
    pub group_phase_spread: Option<f64>,
    pub group_offset: Option<f64>,
    pub lin_vel_rms_error: f64,
    pub yaw_rate_rms_error: f64,
    /// Mean measured vx, vy (yaw frame), yaw rate over the measured window.
    pub mean_velocity: [f64; 3],
    pub stride_period_s: Option<f64>,
    pub falls: u32,
}

/// The time series behind a report, for figures: one sample per policy step, after the step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GaitTrace {
    pub dt: f64,
    pub feet: Vec<String>,
    /// Time of each sample since the start of the evaluation, s.
    pub time: Vec<f64>,
    /// `[feet][samples]`.
    pub contact: Vec<Vec<bool>>,
    pub command: Vec<[f64; 3]>,
    pub measured: Vec<[f64; 3]>,
    /// Per command: name, first sample, first measured sample, end (exclusive).
    pub segments: Vec<(String, usize, usize, usize)>,
    /// Samples at which the robot fell.
    pub falls: Vec<usize>,
}

/// `eval gait`'s result. The JSON object (`serde_json::to_string`) has the keys first;
/// `phase`, spread and offset are `null` where the robot did not step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitReport {
    /// Per foot, fraction of measured time in contact.
    pub duty_factor: Vec<f64>,
    /// Per foot, touchdown phase relative to foot 0, cycles in [0, 1).
    pub phase: Vec<Option<f64>>,
    /// Largest circular phase distance inside a gait group, cycles in [0, 0.5].
    pub group_phase_spread: Option<f64>,
    /// Circular distance between the groups' mean phases, cycles in [0, 0.5].
    pub group_offset: Option<f64>,
    /// RMS of the planar velocity error, m/s.
    pub lin_vel_rms_error: f64,
    /// RMS of the yaw-rate error, rad/s.
    pub yaw_rate_rms_error: f64,
    /// Episodes that ended in a fall.
    pub falls: u32,
    pub robot: String,
    pub gait: String,
    pub feet: Vec<String>,
    pub groups: Vec<Vec<String>>,
    /// Per foot, mean resultant length of its phase samples (1 = perfectly regular).
    pub phase_concentration: Vec<Option<f64>>,
    /// Median interval between touchdowns, s.
    pub stride_period_s: Option<f64>,
    pub contact_threshold_n: f64,
    /// Measured time, s (commands less their discarded starts).
    pub measured_s: f64,
    pub segments: Vec<SegmentReport>,
    #[serde(skip)]
    pub trace: GaitTrace,
}

impl GaitReport {
    /// One line of the headline numbers, for figure titles and logs.
    pub fn summary_line(&self) -> String {
        let opt = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{x:.2}"));
        let (lo, hi) = self
            .duty_factor
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &d| {
                (l.min(d), h.max(d))
            });
        format!(
            "group phase spread {}, group offset {}, duty {lo:.2}-{hi:.2}, stride {} s, \
             lin vel rms {:.3} m/s, yaw rate rms {:.3} rad/s, falls {}",
            opt(self.group_phase_spread),
            opt(self.group_offset),
            opt(self.stride_period_s),
            self.lin_vel_rms_error,
            self.yaw_rate_rms_error,
            self.falls
        )
    }
}

fn mean3(v: &[[f64; 3]]) -> [f64; 3] {
    let n = v.len().max(1) as f64;
    let mut m = [0.0; 3];
    for x in v {
        for k in 0..3 {
            m[k] += x[k] / n;
        }
    }
    m
}

/// Runs `cfg.commands` on env 0 (build it with [`super::evaluation_config`]) and measures
/// the gait and the tracking over each command's window after `discard_s`.
pub fn eval_gait(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    cfg: &GaitEvalConfig,
) -> Result<GaitReport, EvalError> {
    eval_gait_filmed(env, policy, cfg, None)
}

/// As [`eval_gait`]; with `clips`, films each command as a clip of the command's name.
pub fn eval_gait_filmed(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    cfg: &GaitEvalConfig,
    mut clips: Option<&mut Clips>,
) -> Result<GaitReport, EvalError> {
    let dt = env.policy_dt();
    let robot = env.robot();
    let feet: Vec<String> = robot.config.feet.clone();
    let groups = robot.gait_groups.clone();
    let group_names: Vec<Vec<String>> = groups
        .iter()
        .map(|g| g.iter().map(|&i| feet[i].clone()).collect())
        .collect();
    let gait = robot.config.gait.name.clone();
    let name = robot.config.name.clone();
    let threshold = contact_threshold(cfg.contact_threshold_n, robot.model.total_mass());
    let mut trace = GaitTrace {
        dt,
        feet: feet.clone(),
        contact: vec![Vec::new(); feet.len()],
        ..GaitTrace::default()
    };
    let mut driver = Driver::new(env, policy)?;
    let mut segments = Vec::new();
    let mut windows = Vec::new();
    let (mut all_cmd, mut all_meas) = (Vec::new(), Vec::new());
    for c in &cfg.commands {
        let steps = (c.seconds / dt).round() as usize;
        let skip = ((cfg.discard_s / dt).round() as usize).min(steps);
        let start = trace.time.len();
        let falls_before = driver.falls;
        let clip = match clips.as_deref_mut() {
            Some(clips) => Some(clips.begin(driver.env, 0, &c.name)?),
            None => None,
        };
        for _ in 0..steps {
            let outcome = driver.step(c.velocity);
            if let (Some(clips), Some(id)) = (clips.as_deref_mut(), clip) {
                clips.step(id, driver.env, dt)?;
            }
            let k = trace.time.len();
            if outcome.fell {
                trace.falls.push(k);
            }
            let s = driver.env.state(0);
            trace.time.push((k + 1) as f64 * dt);
            for (i, on) in foot_contacts(s, threshold).into_iter().enumerate() {
                trace.contact[i].push(on);
            }
            trace.command.push(c.velocity);
            trace.measured.push(measured_velocity(s));
        }
        if let (Some(clips), Some(id)) = (clips.as_deref_mut(), clip) {
            clips.end(id)?;
        }
        let (m0, end) = (start + skip, trace.time.len());
        trace.segments.push((c.name.clone(), start, m0, end));
        let window: Vec<Vec<bool>> = trace.contact.iter().map(|f| f[m0..end].to_vec()).collect();
        let m: GaitMetrics =
            gait_metrics(std::slice::from_ref(&window), &groups, cfg.debounce_steps);
        let (lin, yaw) = tracking_rms(&trace.command[m0..end], &trace.measured[m0..end]);
        segments.push(SegmentReport {
            name: c.name.clone(),
            command: c.velocity,
            duty_factor: m.duty_factor,
            phase: m.phase,
            group_phase_spread: m.group_phase_spread,
            group_offset: m.group_offset,
            lin_vel_rms_error: lin,
            yaw_rate_rms_error: yaw,
            mean_velocity: mean3(&trace.measured[m0..end]),
            stride_period_s: m.stride_samples.map(|s| s * dt),
            falls: driver.falls - falls_before,
        });
        windows.push(window);
        all_cmd.extend_from_slice(&trace.command[m0..end]);
        all_meas.extend_from_slice(&trace.measured[m0..end]);
    }
    let m = gait_metrics(&windows, &groups, cfg.debounce_steps);
    let (lin, yaw) = tracking_rms(&all_cmd, &all_meas);
    Ok(GaitReport {
        duty_factor: m.duty_factor,
        phase: m.phase,
        group_phase_spread: m.group_phase_spread,
        group_offset: m.group_offset,
        lin_vel_rms_error: lin,
        yaw_rate_rms_error: yaw,
        falls: driver.falls,
        robot: name,
        gait,
        feet,
        groups: group_names,
        phase_concentration: m.phase_concentration,
        stride_period_s: m.stride_samples.map(|s| s * dt),
        contact_threshold_n: threshold,
        measured_s: all_cmd.len() as f64 * dt,
        segments,
        trace,
    })
}
