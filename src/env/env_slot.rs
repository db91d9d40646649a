//! One env: its MuJoCo data, random stream, command, gait clock and episode bookkeeping.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::commands::Command;
use super::gait::{GaitClock, desired_contact};
use super::observation::{BlockSpan, ObsInput, ObsLayout, ObsWriter};
use super::randomization::{GainDraw, ModelVariant, draw, symmetric};
use super::rewards::{REWARD_TERMS, RewardInput, tracking_lin_vel};
use super::{EnvConfig, RobotState};
use crate::control::PdController;
use crate::mj::{Data, Warning};
use crate::robot::Robot;
use crate::terrain::progress_along_command;
use crate::terrain::{GroundHeight, HeightScan};

/// Read-only context shared by every env during a step.
pub struct StepContext<'a> {
    pub robot: &'a Robot,
    pub cfg: &'a EnvConfig,
    pub pool: &'a [ModelVariant],
    /// Reward scales times dt, per term in [`REWARD_TERMS`] order (0 = skip).
    pub term_scales: &'a [f64],
    /// Foot xy at the nominal pose relative to the base, base frame, m.
    pub nominal_foot_xy: &'a [[f64; 2]],
    pub policy_dt: f64,
    pub max_episode_steps: u32,
    pub max_contact_force: f64,
    pub ground: &'a dyn GroundHeight,
    pub scan: &'a HeightScan,
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EpisodeEnd {
    /// Reached the episode length: bootstrap from the terminal state.
    Timeout,
    /// Fell, touched the ground with a termination body, or tilted too far.
    Terminated,
    /// The physics became non-finite or unstable; the env was reset and the step discarded.
    PhysicsBlowUp,
}

/// One finished episode's record.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeSummary {
    pub env: usize,
    pub length: u32,
    pub reward: f64,
    /// Per-term sums in [`REWARD_TERMS`] order.
    pub terms: Vec<f64>,
    pub end: EpisodeEnd,
}

/// One env's state between steps.
pub struct EnvSlot {
    pub index: usize,
    pub data: Data,
    pub variant: usize,
    pub rng: ChaCha8Rng,
    pub pd: PdController,
    pub gains: GainDraw,
    pub state: RobotState,
    pub command: Command,
    pub clock: GaitClock,
    pub actions: Vec<f64>,
    pub last_actions: Vec<f64>,
    targets: Vec<f64>,
    pub episode_step: u32,
    pub episode_reward: f64,
    pub episode_terms: Vec<f64>,
    /// Base xy velocity kick applied at this step, m/s.
    pub push: [f64; 2],
    desired_contact: Vec<f64>,
    swing_bump: Vec<f64>,
    raibert: Vec<[f64; 2]>,
    ground_feet: Vec<f64>,
    /// Set when an episode ended during the last step (taken by the VecEnv).
    pub finished: Option<EpisodeSummary>,
    /// The unscaled linear-velocity tracking term of the last step (the curriculum's score).
    pub last_tracking: f64,
    /// The last step's commanded horizontal speed and the part of it the base made good along
    /// the command (its velocity projected on the command, clamped to [0, commanded]), m/s:
    /// the curriculum's progress gate.
    pub last_progress: [f64; 2],
    /// Where this episode spawned, world.
    pub origin: [f64; 3],
    /// Past the curriculum's top level (the paper): a constant yaw-rate command, no heading
    /// steering.
    pub constant_yaw: bool,
}

/// Per-env stream: a function of (seed, env index) only, so results never depend on threads.
pub fn env_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64 + 1);
    rng
}

impl EnvSlot {
    pub fn new(index: usize, cx: &StepContext, origin: [f64; 3]) -> EnvSlot {
        let robot = cx.robot;
        let feet = robot.feet.len();
        let dof = robot.dof();
        let gait = &robot.config.gait;
        let mut slot = EnvSlot {
            index,
            data: Data::new(&cx.pool[0].model),
            variant: 0,
            rng: env_rng(cx.cfg.seed, index),
            pd: PdController::nominal(robot),
            gains: GainDraw::nominal(dof),
            state: RobotState::new(robot),
            command: Command::default(),
            clock: GaitClock::new(
                gait.frequency,
                gait.duty,
                &robot.gait_groups,
                &gait.offsets,
                feet,
            ),
            actions: vec![0.0; dof],
            last_actions: vec![0.0; dof],
            targets: vec![0.0; dof],
            episode_step: 0,
            episode_reward: 0.0,
            episode_terms: vec![0.0; REWARD_TERMS.len()],
            push: [0.0; 2],
            desired_contact: vec![0.0; feet],
            swing_bump: vec![0.0; feet],
            raibert: vec![[0.0; 2]; feet],
            ground_feet: vec![0.0; feet],
            finished: None,
            last_tracking: 0.0,
            last_progress: [0.0; 2],
            origin,
            constant_yaw: false,
        };
        slot.reset(cx, origin);
        slot
    }

    /// Starts a new episode at `origin` (world; z is the ground there): new model draw,
    /// gains, initial state, command and clock.
    pub fn reset(&mut self, cx: &StepContext, origin: [f64; 3]) {
        self.origin = origin;
        let robot = cx.robot;
        let dr = &cx.cfg.randomization;
        self.variant = if cx.pool.len() > 1 {
            self.rng.random_range(0..cx.pool.len())
        } else {
            0
        };
        self.gains.sample(dr, &mut self.rng);
        let nominal = PdController::nominal(robot);
        for j in 0..robot.dof() {
            self.pd.kp[j] = nominal.kp[j] * self.gains.kp_scale;
            self.pd.kd[j] = nominal.kd[j] * self.gains.kd_scale;
            self.pd.strength[j] = self.gains.motor_strength[j];
        }
        let model = &cx.pool[self.variant].model;
        let data = &mut self.data;
        robot.place_at(data, [origin[0], origin[1], origin[2] + robot.spawn_height]);
        let scale = if dr.enabled {
            dr.initial_joint_pos
        } else {
            [1.0, 1.0]
        };
        {
            let qpos = data.qpos_mut();
            for (slot, q0) in robot.joints.iter().zip(&robot.config.nominal_pose) {
                let mut q = q0 * draw(&mut self.rng, scale);
                if let Some((lo, hi)) = slot.range {
                    q = q.clamp(lo, hi);
                }
                qpos[slot.qpos_adr] = q;
            }
        }
        // A fatal MuJoCo error here marks the block (mj::Data::needs_reset): its first step then
        // reports a blow-up and the env resets again.
        let _ = data.forward(model);
        // Lift the base so the lowest foot of the drawn pose starts 1 cm above the ground.
        let lowest = robot
            .feet
            .iter()
            .zip(&robot.foot_radii)
            .map(|(&g, r)| {
                let p = data.geom_xpos()[g];
                p[2] - r - cx.ground.height(p[0], p[1])
            })
            .fold(f64::INFINITY, f64::min);
        data.qpos_mut()[robot.root_qpos_adr + 2] += 0.01 - lowest;
        let v0 = if dr.enabled { dr.initial_base_vel } else { 0.0 };
        {
            let qvel = data.qvel_mut();
            for k in 0..6 {
                qvel[robot.root_dof_adr + k] = symmetric(&mut self.rng, v0);
            }
        }
        let _ = data.forward(model);
        data.clear_warnings();
        self.command = Command::sample(&cx.cfg.commands, &mut self.rng);
        self.clock.phase = self.rng.random_range(0.0..1.0);
        self.actions.fill(0.0);
        self.last_actions.fill(0.0);
        self.episode_step = 0;
        self.episode_reward = 0.0;
        self.episode_terms.fill(0.0);
        self.push = [0.0; 2];
        self.state.capture(robot, &self.data, cx.policy_dt);
        self.state.forget_history(robot, &self.data);
        if self.steers_heading(cx) {
            self.command.track_heading(self.state.yaw);
        }
        self.update_gait_targets(cx);
    }

    fn steers_heading(&self, cx: &StepContext) -> bool {
        cx.cfg.commands.heading_command && !self.constant_yaw
    }

    /// Applies one action (action order, unscaled) for `decimation` physics substeps, then
    /// updates commands, rewards and terminations. Returns (reward, end of episode, if any).
    pub fn step(&mut self, cx: &StepContext, action: &[f32]) -> (f64, Option<EpisodeEnd>) {
        let robot = cx.robot;
        let model = &cx.pool[self.variant].model;
        std::mem::swap(&mut self.last_actions, &mut self.actions);
        let clip = cx.cfg.clip_actions;
        for (j, a) in action.iter().enumerate() {
            let a = (*a as f64).clamp(-clip, clip);
            self.actions[j] = a;
            self.targets[j] = robot.config.nominal_pose[j] + robot.config.action_scale * a;
        }
        for _ in 0..cx.cfg.decimation {
            self.pd.apply(robot, &self.targets, &mut self.data);
            if self.data.step(model).is_err() {
                // A fatal MuJoCo error (see mj::Data::step): the reset rebuilds this block.
                return (0.0, Some(EpisodeEnd::PhysicsBlowUp));
            }
        }
        if self.blew_up(cx) {
            return (0.0, Some(EpisodeEnd::PhysicsBlowUp));
        }
        self.episode_step += 1;
        self.state.capture(robot, &self.data, cx.policy_dt);
        self.clock.advance(cx.policy_dt);

        // Commands: resample on the timer, heading mode steers the yaw rate.
        let resample = (cx.cfg.commands.resampling_time_s / cx.policy_dt).round() as u32;
        if resample > 0 && self.episode_step.is_multiple_of(resample) {
            self.command = Command::sample(&cx.cfg.commands, &mut self.rng);
        }
        if self.steers_heading(cx) {
            self.command.track_heading(self.state.yaw);
        }
        self.update_gait_targets(cx);
        let reward = self.reward(cx);

        // Pushes act on the next step's dynamics.
        self.push = [0.0; 2];
        let dr = &cx.cfg.randomization;
        let push_every = (dr.push_interval_s / cx.policy_dt).round() as u32;
        if dr.enabled && push_every > 0 && self.episode_step.is_multiple_of(push_every) {
            self.push = [
                symmetric(&mut self.rng, dr.max_push_vel),
                symmetric(&mut self.rng, dr.max_push_vel),
            ];
            let v = robot.root_dof_adr;
            let qvel = self.data.qvel_mut();
            qvel[v] = self.push[0];
            qvel[v + 1] = self.push[1];
        }

        let term = &cx.cfg.termination;
        let fell = (term.on_base_contact && self.state.termination_contact)
            || self.state.roll.abs() > term.max_tilt
            || self.state.pitch.abs() > term.max_tilt;
        let end = if fell {
            Some(EpisodeEnd::Terminated)
        } else if self.episode_step >= cx.max_episode_steps {
            Some(EpisodeEnd::Timeout)
        } else {
            None
        };
        (reward, end)
    }

    /// Non-finite or runaway state, or MuJoCo's own instability warnings. (A fatal MuJoCo error
    /// never gets here: the step reports it first.)
    fn blew_up(&self, cx: &StepContext) -> bool {
        let d = &self.data;
        let limit = cx.cfg.termination.max_speed;
        d.warning_count(Warning::BadQacc) > 0
            || d.warning_count(Warning::BadQpos) > 0
            || d.warning_count(Warning::BadQvel) > 0
            || !d.qpos().iter().all(|x| x.is_finite())
            || !d.qvel().iter().all(|v| v.is_finite() && v.abs() < limit)
    }

    /// Closes the running episode into `finished`.
    pub fn finish(&mut self, end: EpisodeEnd) {
        self.finished = Some(EpisodeSummary {
            env: self.index,
            length: self.episode_step,
            reward: self.episode_reward,
            terms: self.episode_terms.clone(),
            end,
        });
    }

    /// Desired contacts, swing bumps and Raibert targets from the clock and command.
    fn update_gait_targets(&mut self, cx: &StepContext) {
        let gait = &cx.cfg.gait;
        let f = self.clock.frequency;
        let [vx, vy, wz] = self.command.velocity;
        for i in 0..self.desired_contact.len() {
            let phi = self.clock.foot_phase(i);
            self.desired_contact[i] = desired_contact(phi, self.clock.duty, gait.kappa);
            // Swing bump: 0 through stance, rising to 1 mid-swing and back to 0 at touchdown.
            let d = self.clock.duty;
            self.swing_bump[i] = if phi < d {
                0.0
            } else {
                let s = (phi - d) / (1.0 - d);
                1.0 - (2.0 * s - 1.0).abs()
            };
            // Raibert: a foot lands ahead by half the distance the commanded motion of its
            // nominal point covers in a stance; phase runs +0.5 at touchdown to -0.5 at liftoff.
            let [x0, y0] = cx.nominal_foot_xy[i];
            let stance_phase = if phi < d {
                phi / d
            } else {
                1.0 - (phi - d) / (1.0 - d)
            };
            let swing_sign = 0.5 - stance_phase;
            let foot_v = [vx - wz * y0, vy + wz * x0];
            let reach = 0.5 / f;
            self.raibert[i] = [
                x0 + swing_sign * foot_v[0] * reach,
                y0 + swing_sign * foot_v[1] * reach,
            ];
            let p = self.state.foot_pos[i];
            self.ground_feet[i] = cx.ground.height(p[0], p[1]);
        }
    }

    fn reward(&mut self, cx: &StepContext) -> f64 {
        let robot = cx.robot;
        let gait = &cx.cfg.gait;
        let input = RewardInput {
            state: &self.state,
            command: self.command.velocity,
            actions: &self.actions,
            last_actions: &self.last_actions,
            torque_limits: &robot.config.torque_limits,
            base_height_target: robot.config.base_height_target,
            ground_under_base: cx
                .ground
                .height(self.state.base_pos[0], self.state.base_pos[1]),
            ground_under_feet: &self.ground_feet,
            foot_radii: &robot.foot_radii,
            desired_contact: &self.desired_contact,
            swing_bump: &self.swing_bump,
            raibert_targets: &self.raibert,
            tracking_sigma: cx.cfg.rewards.tracking_sigma,
            sigma_force: gait.sigma_force,
            sigma_velocity: gait.sigma_velocity,
            swing_height: gait.swing_height,
            joint_velocity_limit: gait.joint_velocity_limit,
            soft_torque_limit: gait.soft_torque_limit,
            max_contact_force: cx.max_contact_force,
            stumble_ratio: gait.stumble_ratio,
        };
        self.last_tracking = tracking_lin_vel(&input);
        self.last_progress = progress_along_command(self.command.velocity, self.state.lin_vel);
        let mut total = 0.0;
        for (k, term) in REWARD_TERMS.iter().enumerate() {
            let scale = cx.term_scales[k];
            if scale != 0.0 {
                let r = scale * (term.value)(&input);
                self.episode_terms[k] += r;
                total += r;
            }
        }
        if cx.cfg.rewards.only_positive {
            total = total.max(0.0);
        }
        self.episode_reward += total;
        total
    }

    /// Writes the observation laid out as `layout` into `out` (`[layout.size]`), noise-free
    /// unless `noise` and the env config asks for sensor noise.
    pub fn write_blocks(
        &mut self,
        cx: &StepContext,
        layout: &ObsLayout,
        out: &mut [f32],
        noise: bool,
    ) {
        debug_assert_eq!(out.len(), layout.size);
        for span in &layout.blocks {
            self.write_block(cx, span, &mut out[span.range()], noise);
        }
    }

    /// Writes one block of this env into `out` (its span's length).
    pub fn write_block(
        &mut self,
        cx: &StepContext,
        span: &BlockSpan,
        out: &mut [f32],
        noise: bool,
    ) {
        let o = &cx.cfg.obs;
        let input = ObsInput {
            robot: cx.robot,
            cfg: o,
            state: &self.state,
            actions: &self.actions,
            command: self.command.velocity,
            clock: &self.clock,
            variant: &cx.pool[self.variant],
            gains: &self.gains,
            push: self.push,
            max_contact_force: cx.max_contact_force,
            ground: cx.ground,
            scan: cx.scan,
            noise_level: if noise && o.noise { o.noise_level } else { 0.0 },
        };
        let mut w = ObsWriter::new(out, o.clip, &mut self.rng);
        span.block.write(&input, &mut w);
        debug_assert_eq!(w.written(), span.slots.len(), "block {}", span.block.name());
    }

    /// [`EnvSlot::reset`] at `origin`, then the base turned to yaw `yaw` (rad) about world z
    /// and lifted again so the lowest foot of the turned pose starts 1 cm above the ground
    /// under it (on uneven ground the turned feet stand elsewhere).
    pub fn reset_facing(&mut self, cx: &StepContext, origin: [f64; 3], yaw: f64) {
        self.reset(cx, origin);
        let robot = cx.robot;
        let model = &cx.pool[self.variant].model;
        let (r, v) = (robot.root_qpos_adr, robot.root_dof_adr);
        let (s, c) = (0.5 * yaw).sin_cos();
        {
            let qpos = self.data.qpos_mut();
            // q_yaw * q: the turn is about world z, applied after the reset's orientation.
            let [w, x, y, z] = [qpos[r + 3], qpos[r + 4], qpos[r + 5], qpos[r + 6]];
            qpos[r + 3] = c * w - s * z;
            qpos[r + 4] = c * x - s * y;
            qpos[r + 5] = c * y + s * x;
            qpos[r + 6] = c * z + s * w;
        }
        {
            // The free joint's linear velocity is in the world frame: turn it along.
            let qvel = self.data.qvel_mut();
            let (sy, cy) = yaw.sin_cos();
            let (vx, vy) = (qvel[v], qvel[v + 1]);
            qvel[v] = cy * vx - sy * vy;
            qvel[v + 1] = sy * vx + cy * vy;
        }
        let _ = self.data.forward(model);
        let lowest = robot
            .feet
            .iter()
            .zip(&robot.foot_radii)
            .map(|(&g, radius)| {
                let p = self.data.geom_xpos()[g];
                p[2] - radius - cx.ground.height(p[0], p[1])
            })
            .fold(f64::INFINITY, f64::min);
        self.data.qpos_mut()[r + 2] += 0.01 - lowest;
        let _ = self.data.forward(model);
        self.data.clear_warnings();
        self.state.capture(robot, &self.data, cx.policy_dt);
        self.state.forget_history(robot, &self.data);
        if self.steers_heading(cx) {
            self.command.track_heading(self.state.yaw);
        }
        self.update_gait_targets(cx);
    }
}
