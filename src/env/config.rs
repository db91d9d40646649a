use serde::{Deserialize, Serialize};

use crate::config::{InvalidValue, Validate, check};

/// The most envs a config may ask for.
pub const MAX_ENVS: usize = 100_000;
/// The most physics substeps per policy step.
pub const MAX_DECIMATION: usize = 100;
/// The most randomized model copies.
pub const MAX_MODEL_POOL: usize = 1024;
/// The default simulation timestep, s (legged_gym's and the shipped MJCFs').
pub const DEFAULT_SIM_DT: f64 = 0.005;
/// The longest timestep a config may ask for, s.
pub const MAX_SIM_DT: f64 = 0.05;

/// The environment's settings. Every key has a default (legged_gym's or the paper's); a TOML
/// table `[env]` in a training config overrides any subset, and unknown keys are errors.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Number of parallel envs, 1 to 100000.
    pub num_envs: usize,
    /// Simulation timestep, s (positive, at most 0.05). It replaces the MJCF's own, with a
    /// one-line notice when they differ, so the policy rate is sim_dt x decimation whatever
    /// model is loaded.
    pub sim_dt: f64,
    /// Physics substeps per policy step (sim dt 0.005 s x 4 = 50 Hz policy), 1 to 100.
    pub decimation: usize,
    /// Episode length, s (positive); reaching it is a timeout (bootstrapped), not a failure.
    pub episode_length_s: f64,
    /// Seed of every per-env random stream.
    pub seed: u64,
    /// Which observation blocks the actor sees, in order (see [`super::ObsBlock`]); at least
    /// one. A `height_scan` block has one value per point of the terrain's `[scan]` grid.
    pub actor_obs: Vec<super::ObsBlock>,
    /// Which observation blocks the critic sees, in order; at least one.
    pub critic_obs: Vec<super::ObsBlock>,
    pub obs: ObsConfig,
    pub commands: CommandConfig,
    pub rewards: RewardScales,
    pub gait: GaitRewardConfig,
    pub randomization: RandomizationConfig,
    pub termination: TerminationConfig,
    /// Actions are clipped to +-this before scaling; positive.
    pub clip_actions: f64,
    /// Joint-target offset per unit action, rad: q_target = q0 + action_scale x action. 0 (the
    /// default) keeps the robot TOML's `action_scale`; not negative. With a tanh output the
    /// policy's mean action is within +-1, so this bounds how far from the nominal pose its
    /// joint targets can go (docs/learning.md, "Action range").
    pub action_scale: f64,
    /// Narrow phase for the robot's geoms against heightfields: `robot` (the robot TOML's
    /// `[terrain_contacts] collider`), `mujoco` or `exact`.
    pub terrain_collider: super::ColliderChoice,
    /// MuJoCo solver options over the MJCF's (friction cone, tolerance); the defaults keep the
    /// model's.
    pub solver: super::SolverConfig,
}

impl Default for EnvConfig {
    fn default() -> Self {
        use super::ObsBlock::*;
        EnvConfig {
            num_envs: 512,
            sim_dt: DEFAULT_SIM_DT,
            decimation: 4,
            episode_length_s: 20.0,
            seed: 1,
            actor_obs: vec![Proprio, Commands, GaitClock],
            critic_obs: vec![Proprio, Commands, GaitClock, Privileged],
            obs: ObsConfig::default(),
            commands: CommandConfig::default(),
            rewards: RewardScales::default(),
            gait: GaitRewardConfig::default(),
            randomization: RandomizationConfig::default(),
            termination: TerminationConfig::default(),
            clip_actions: 100.0,
            action_scale: 0.0,
            terrain_collider: super::ColliderChoice::Robot,
            solver: super::SolverConfig::default(),
        }
    }
}

/// Observation scales and noise (legged_gym's defaults). Scales and the clip are positive;
/// noise amplitudes and the level are not negative.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ObsConfig {
    /// Scale of the base linear velocity.
    pub lin_vel_scale: f64,
    /// Scale of the base angular velocity.
    pub ang_vel_scale: f64,
    /// Scale of q - q0.
    pub dof_pos_scale: f64,
    /// Scale of qdot.
    pub dof_vel_scale: f64,
    /// Not read: the height scan's scale is the terrain preset's `[scan] scale` (its
    /// `legged_gym` mode). Kept so that configs and checkpoints that name it still load.
    pub height_scale: f64,
    /// Add uniform noise to the actor's proprioception and scan.
    pub noise: bool,
    /// Multiplies every noise amplitude below.
    pub noise_level: f64,
    /// Not read: the base linear velocity is observed only in the noise-free privileged block.
    /// Kept so that configs and checkpoints that name it still load.
    pub noise_lin_vel: f64,
    /// Noise amplitudes in observation units before scaling.
    pub noise_ang_vel: f64,
    pub noise_gravity: f64,
    pub noise_dof_pos: f64,
    pub noise_dof_vel: f64,
    pub noise_height: f64,
    /// Observations are clipped to +-this.
    pub clip: f64,
}

impl Default for ObsConfig {
    fn default() -> Self {
        ObsConfig {
            lin_vel_scale: 2.0,
            ang_vel_scale: 0.25,
            dof_pos_scale: 1.0,
            dof_vel_scale: 0.05,
            height_scale: 5.0,
            noise: true,
            noise_level: 1.0,
            noise_lin_vel: 0.1,
            noise_ang_vel: 0.2,
            noise_gravity: 0.05,
            noise_dof_pos: 0.01,
            noise_dof_vel: 1.5,
            noise_height: 0.1,
            clip: 100.0,
        }
    }
}

/// Velocity commands (legged_gym's heading mode). Each range is `[min, max]` with min <= max.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CommandConfig {
    /// Forward velocity range, m/s.
    pub lin_vel_x: [f64; 2],
    /// Sideways velocity range, m/s.
    pub lin_vel_y: [f64; 2],
    /// Yaw-rate range, rad/s (ignored in heading mode, which derives it).
    pub ang_vel_yaw: [f64; 2],
    /// Heading range, rad (heading mode).
    pub heading: [f64; 2],
    /// Derive the yaw rate from a heading target: clip(0.5 * heading error, +-1).
    pub heading_command: bool,
    /// Commands are resampled every this many seconds; positive.
    pub resampling_time_s: f64,
    /// xy commands with a norm below this are zeroed (standing still is a command too); not
    /// negative.
    pub zero_below: f64,
}

impl Default for CommandConfig {
    fn default() -> Self {
        CommandConfig {
            lin_vel_x: [-1.0, 1.0],
            lin_vel_y: [-1.0, 1.0],
            ang_vel_yaw: [-1.0, 1.0],
            heading: [-std::f64::consts::PI, std::f64::consts::PI],
            heading_command: true,
            resampling_time_s: 10.0,
            zero_below: 0.2,
        }
    }
}

/// Reward scales; each term is multiplied by its scale and by the policy dt. Zero disables a
/// term (it is then not computed). Penalties have negative scales. Defaults: the paper's table;
/// where the table prints a norm, the term is legged_gym's squared form, whose scales the
/// table uses. Every scale is a finite number.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RewardScales {
    /// exp(-|v_cmd,xy - v_xy|^2 / sigma).
    pub tracking_lin_vel: f64,
    /// exp(-(w_cmd,z - w_z)^2 / sigma).
    pub tracking_ang_vel: f64,
    /// v_z^2.
    pub lin_vel_z: f64,
    /// |w_xy|^2.
    pub ang_vel_xy: f64,
    /// (h - h_target)^2.
    pub base_height: f64,
    /// |tau|^2.
    pub torques: f64,
    /// |qddot|^2.
    pub dof_acc: f64,
    /// |a_t - a_{t-1}|^2.
    pub action_rate: f64,
    /// Number of penalized bodies touching the ground.
    pub collision: f64,
    /// sum max(|tau| - tau_limit * soft_torque_limit, 0).
    pub torque_limits: f64,
    /// sum max(|qdot| - qdot_limit, 0).
    pub dof_vel_limits: f64,
    /// sum over feet max(|f| - f_limit, 0).
    pub feet_contact_forces: f64,
    /// Number of feet whose horizontal contact force exceeds `gait.stumble_ratio` times the
    /// vertical one (a foot pushing into a riser); 0 (off) by default.
    pub feet_stumble: f64,
    /// Stage 1: sum (1 - C_i) exp(-|F_i|^2 / sigma_cf).
    pub swing_force_tracking: f64,
    /// Stage 1: sum C_i (1 - exp(-|F_i|^2 / sigma_cf)): load on the feet meant to stand (ours,
    /// off by default; what 4.0 did to the hexapod: policies/hexapod_stage1/README.md).
    pub stance_force_tracking: f64,
    /// Stage 1: sum C_i exp(-|v_xy,i|^2 / sigma_cv).
    pub stance_velocity_tracking: f64,
    /// Stage 1: sum |p_des,xy - p_xy|^2 (Raibert heuristic).
    pub raibert_footswing: f64,
    /// Stage 1: sum (h_target - z_foot)^2 (1 - C_i).
    pub swing_height: f64,
    /// Stage 2: scale of the discriminator's style reward, added by the learner.
    pub style: f64,
    /// Width of the tracking kernels; positive.
    pub tracking_sigma: f64,
    /// Clip the summed reward at zero (legged_gym's `only_positive_rewards`).
    pub only_positive: bool,
}

impl Default for RewardScales {
    fn default() -> Self {
        RewardScales {
            tracking_lin_vel: 1.0,
            tracking_ang_vel: 0.8,
            lin_vel_z: -2.0,
            ang_vel_xy: -0.05,
            base_height: -0.2,
            torques: -1e-5,
            dof_acc: -2.5e-7,
            action_rate: -0.01,
            collision: -0.1,
            torque_limits: -0.01,
            dof_vel_limits: -0.1,
            feet_contact_forces: -0.02,
            feet_stumble: 0.0,
            swing_force_tracking: 4.0,
            stance_force_tracking: 0.0,
            stance_velocity_tracking: 4.0,
            raibert_footswing: -10.0,
            swing_height: -2.0,
            style: 1.0,
            tracking_sigma: 0.15,
            only_positive: false,
        }
    }
}

/// Parameters of the stage-1 gait terms (Walk These Ways).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GaitRewardConfig {
    /// Smoothing of the desired-contact square wave (std of the normal CDF, cycles). Walk These
    /// Ways' 0.07 is the default; the stage-1 configs use 0.02, because feet stand only where the
    /// desired contact is near 1 and a wide smoothing shortens the learned stance.
    /// policies/hexapod_stage1/README.md has the numbers. Positive.
    pub kappa: f64,
    /// Force kernel width, N^2; positive.
    pub sigma_force: f64,
    /// Foot-velocity kernel width, (m/s)^2; positive.
    pub sigma_velocity: f64,
    /// Peak swing height above the foot radius, m; not negative.
    pub swing_height: f64,
    /// Joint velocity limit for the dof_vel_limits term, rad/s; positive.
    pub joint_velocity_limit: f64,
    /// Fraction of the torque limit above which torque_limits penalizes, in (0, 1].
    pub soft_torque_limit: f64,
    /// Foot force above which feet_contact_forces penalizes, N; 0 = the robot's weight; not
    /// negative.
    pub max_contact_force: f64,
    /// Horizontal over vertical foot force above which `feet_stumble` counts a foot; positive.
    /// legged_gym's 5 suits vertical risers; on a heightfield a riser is a slope of rise over
    /// one cell (docs/rewards.md, "feet_stumble").
    pub stumble_ratio: f64,
}

impl Default for GaitRewardConfig {
    fn default() -> Self {
        GaitRewardConfig {
            kappa: 0.07,
            sigma_force: 100.0,
            sigma_velocity: 10.0,
            swing_height: 0.08,
            joint_velocity_limit: 20.0,
            soft_torque_limit: 0.95,
            max_contact_force: 0.0,
            stumble_ratio: 5.0,
        }
    }
}

/// Domain randomization (the paper's table), resampled per env at reset. Ranges are
/// `[min, max]` with min <= max; multipliers, friction, offsets and velocities are not negative.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RandomizationConfig {
    /// Master switch.
    pub enabled: bool,
    /// Link mass multiplier range; its minimum is positive.
    pub link_mass: [f64; 2],
    /// Payload added to the base, kg (negative: mass taken off).
    pub payload_mass: [f64; 2],
    /// Payload position offset from the base centre of mass, m, per axis.
    pub payload_offset: f64,
    /// Ground friction coefficient range.
    pub friction: [f64; 2],
    /// Motor strength multiplier range.
    pub motor_strength: [f64; 2],
    /// Kp multiplier range.
    pub kp: [f64; 2],
    /// Kd multiplier range.
    pub kd: [f64; 2],
    /// Initial joint position multiplier range (of the nominal pose).
    pub initial_joint_pos: [f64; 2],
    /// Initial base velocity range, m/s and rad/s, per axis (+-).
    pub initial_base_vel: f64,
    /// Base xy velocity kicks: interval, s (0 disables).
    pub push_interval_s: f64,
    /// Largest kick per axis, m/s.
    pub max_push_vel: f64,
    /// Randomized model copies (masses, payload, friction live in the model): envs draw one at
    /// every reset. More copies, more variety, more memory. 1 to 1024.
    pub model_pool: usize,
}

impl Default for RandomizationConfig {
    fn default() -> Self {
        RandomizationConfig {
            enabled: true,
            link_mass: [0.8, 1.2],
            payload_mass: [0.0, 5.0],
            payload_offset: 0.1,
            friction: [0.05, 2.75],
            motor_strength: [0.8, 1.2],
            kp: [0.8, 1.2],
            kd: [0.8, 1.2],
            initial_joint_pos: [0.5, 1.5],
            initial_base_vel: 0.5,
            push_interval_s: 15.0,
            max_push_vel: 1.0,
            model_pool: 16,
        }
    }
}

/// When an episode ends early.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TerminationConfig {
    /// Roll or pitch beyond this ends the episode, rad; positive.
    pub max_tilt: f64,
    /// End the episode when a termination body touches the ground.
    pub on_base_contact: bool,
    /// Joint or base speeds beyond this count as a physics blow-up (reset, counted); positive.
    pub max_speed: f64,
}

impl Default for TerminationConfig {
    fn default() -> Self {
        TerminationConfig {
            max_tilt: 1.0,
            on_base_contact: true,
            max_speed: 1.0e3,
        }
    }
}

impl EnvConfig {
    /// The joint-target offset per unit action these envs use for a robot whose TOML says
    /// `robot_scale`: `action_scale` when set, else the robot's.
    pub fn action_scale_for(&self, robot_scale: f64) -> f64 {
        if self.action_scale > 0.0 {
            self.action_scale
        } else {
            robot_scale
        }
    }
}

impl Validate for EnvConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        check::count("num_envs", self.num_envs, 1..=MAX_ENVS)?;
        check::positive("sim_dt", self.sim_dt)?;
        if self.sim_dt > MAX_SIM_DT {
            return Err(InvalidValue::new(
                "sim_dt",
                format!("{} s is above {MAX_SIM_DT} s", self.sim_dt),
            ));
        }
        check::count("decimation", self.decimation, 1..=MAX_DECIMATION)?;
        check::positive("episode_length_s", self.episode_length_s)?;
        for (key, blocks) in [
            ("actor_obs", &self.actor_obs),
            ("critic_obs", &self.critic_obs),
        ] {
            if blocks.is_empty() {
                return Err(InvalidValue::new(key, "lists no observation block"));
            }
        }
        check::positive("clip_actions", self.clip_actions)?;
        check::non_negative("action_scale", self.action_scale)?;
        self.obs.validate_within("obs")?;
        self.commands.validate_within("commands")?;
        self.rewards.validate_within("rewards")?;
        self.gait.validate_within("gait")?;
        self.randomization.validate_within("randomization")?;
        self.solver.validate_within("solver")?;
        self.termination.validate_within("termination")
    }
}

impl Validate for ObsConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        for (key, scale) in [
            ("lin_vel_scale", self.lin_vel_scale),
            ("ang_vel_scale", self.ang_vel_scale),
            ("dof_pos_scale", self.dof_pos_scale),
            ("dof_vel_scale", self.dof_vel_scale),
            ("height_scale", self.height_scale),
            ("clip", self.clip),
        ] {
            check::positive(key, scale)?;
        }
        for (key, amplitude) in [
            ("noise_level", self.noise_level),
            ("noise_lin_vel", self.noise_lin_vel),
            ("noise_ang_vel", self.noise_ang_vel),
            ("noise_gravity", self.noise_gravity),
            ("noise_dof_pos", self.noise_dof_pos),
            ("noise_dof_vel", self.noise_dof_vel),
            ("noise_height", self.noise_height),
        ] {
            check::non_negative(key, amplitude)?;
        }
        Ok(())
    }
}

impl Validate for CommandConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        for (key, range) in [
            ("lin_vel_x", self.lin_vel_x),
            ("lin_vel_y", self.lin_vel_y),
            ("ang_vel_yaw", self.ang_vel_yaw),
            ("heading", self.heading),
        ] {
            check::ordered_pair(key, range)?;
        }
        check::positive("resampling_time_s", self.resampling_time_s)?;
        check::non_negative("zero_below", self.zero_below)
    }
}

impl Validate for RewardScales {
    fn validate(&self) -> Result<(), InvalidValue> {
        for (key, scale) in [
            ("tracking_lin_vel", self.tracking_lin_vel),
            ("tracking_ang_vel", self.tracking_ang_vel),
            ("lin_vel_z", self.lin_vel_z),
            ("ang_vel_xy", self.ang_vel_xy),
            ("base_height", self.base_height),
            ("torques", self.torques),
            ("dof_acc", self.dof_acc),
            ("action_rate", self.action_rate),
            ("collision", self.collision),
            ("torque_limits", self.torque_limits),
            ("dof_vel_limits", self.dof_vel_limits),
            ("feet_contact_forces", self.feet_contact_forces),
            ("feet_stumble", self.feet_stumble),
            ("swing_force_tracking", self.swing_force_tracking),
            ("stance_force_tracking", self.stance_force_tracking),
            ("stance_velocity_tracking", self.stance_velocity_tracking),
            ("raibert_footswing", self.raibert_footswing),
            ("swing_height", self.swing_height),
            ("style", self.style),
        ] {
            check::finite(key, scale)?;
        }
        check::positive("tracking_sigma", self.tracking_sigma)
    }
}

impl Validate for GaitRewardConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        check::positive("kappa", self.kappa)?;
        check::positive("sigma_force", self.sigma_force)?;
        check::positive("sigma_velocity", self.sigma_velocity)?;
        check::non_negative("swing_height", self.swing_height)?;
        check::positive("joint_velocity_limit", self.joint_velocity_limit)?;
        check::positive("soft_torque_limit", self.soft_torque_limit)?;
        check::in_range("soft_torque_limit", self.soft_torque_limit, 0.0..=1.0)?;
        check::non_negative("max_contact_force", self.max_contact_force)?;
        check::positive("stumble_ratio", self.stumble_ratio)
    }
}

impl Validate for RandomizationConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        for (key, range) in [
            ("link_mass", self.link_mass),
            ("friction", self.friction),
            ("motor_strength", self.motor_strength),
            ("kp", self.kp),
            ("kd", self.kd),
        ] {
            check::pair_in(key, range, 0.0..=f64::INFINITY)?;
        }
        check::positive("link_mass", self.link_mass[0])?;
        check::ordered_pair("payload_mass", self.payload_mass)?;
        check::ordered_pair("initial_joint_pos", self.initial_joint_pos)?;
        for (key, value) in [
            ("payload_offset", self.payload_offset),
            ("initial_base_vel", self.initial_base_vel),
            ("push_interval_s", self.push_interval_s),
            ("max_push_vel", self.max_push_vel),
        ] {
            check::non_negative(key, value)?;
        }
        check::count("model_pool", self.model_pool, 1..=MAX_MODEL_POOL)
    }
}

impl Validate for TerminationConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        check::positive("max_tilt", self.max_tilt)?;
        check::positive("max_speed", self.max_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::invalid_after;

    #[test]
    fn every_table_is_checked_under_its_prefix() {
        assert_eq!(EnvConfig::default().validate(), Ok(()));
        type Edit = fn(&mut EnvConfig);
        let cases: [(Edit, &str); 16] = [
            (|c| c.num_envs = 0, "num_envs"),
            (|c| c.num_envs = MAX_ENVS + 1, "num_envs"),
            (|c| c.decimation = 0, "decimation"),
            (|c| c.episode_length_s = f64::NAN, "episode_length_s"),
            (|c| c.critic_obs.clear(), "critic_obs"),
            (|c| c.clip_actions = 0.0, "clip_actions"),
            (|c| c.obs.dof_vel_scale = -0.05, "obs.dof_vel_scale"),
            (|c| c.obs.noise_height = f64::NAN, "obs.noise_height"),
            (|c| c.commands.lin_vel_x = [1.0, -1.0], "commands.lin_vel_x"),
            (
                |c| c.commands.resampling_time_s = 0.0,
                "commands.resampling_time_s",
            ),
            (|c| c.rewards.torques = f64::NEG_INFINITY, "rewards.torques"),
            (|c| c.rewards.tracking_sigma = 0.0, "rewards.tracking_sigma"),
            (|c| c.gait.soft_torque_limit = 1.5, "gait.soft_torque_limit"),
            (
                |c| c.randomization.link_mass = [0.0, 1.2],
                "randomization.link_mass",
            ),
            (
                |c| c.randomization.model_pool = 0,
                "randomization.model_pool",
            ),
            (
                |c| c.termination.max_tilt = f64::NAN,
                "termination.max_tilt",
            ),
        ];
        for (edit, key) in cases {
            assert_eq!(invalid_after::<EnvConfig>(edit).key, key);
        }
    }

    #[test]
    fn legitimate_edge_values_pass() {
        let mut c = EnvConfig::default();
        // Penalties are negative, a zero scale disables a term, a negative payload takes mass
        // off (legged_gym's added mass is [-1, 1] kg), a zero push interval disables pushes.
        c.rewards.lin_vel_z = -2.0;
        c.rewards.style = 0.0;
        c.randomization.payload_mass = [-1.0, 1.0];
        c.randomization.push_interval_s = 0.0;
        c.obs.noise_level = 0.0;
        c.gait.soft_torque_limit = 1.0;
        assert_eq!(c.validate(), Ok(()));
    }
}
