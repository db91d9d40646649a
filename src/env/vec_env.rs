//! The vectorized environment: N envs of one robot on one terrain, stepped in rayon-parallel
//! batches. Buffers are allocated once; a step allocates nothing but the records of episodes
//! that ended.

use std::path::Path;
use std::sync::Arc;

use rand::RngExt;
use rayon::prelude::*;

use super::env_slot::{EnvSlot, EpisodeEnd, EpisodeSummary, StepContext};
use super::randomization::{ModelVariant, build_model_pool};
use super::rewards::{LOGGED_ONLY_WHEN_ON, REWARD_TERMS};
use super::{EnvConfig, ObsBlock, ObsLayout, ObsShape};
use crate::mj::Data;
use crate::robot::{ArenaSize, Robot};
use crate::terrain::{
    Curriculum, CurriculumState, FlatGround, GroundHeight, HeightGrid, HeightScan, ResetStats,
    ScanConfig, TerrainConfig, terrain_model_from_spec,
};

/// The ground the envs walk on.
enum Ground {
    /// The robot MJCF's own floor plane.
    Flat,
    /// A generated heightfield.
    Grid(Box<HeightGrid>),
}

/// What every env reads during a step; split from the per-env state so both can be borrowed
/// at once.
struct Shared {
    robot: Robot,
    cfg: EnvConfig,
    pool: Arc<Vec<ModelVariant>>,
    ground: Ground,
    scan: HeightScan,
    term_scales: Vec<f64>,
    nominal_foot_xy: Vec<[f64; 2]>,
    max_contact_force: f64,
}

impl Shared {
    fn policy_dt(&self) -> f64 {
        self.robot.model.timestep() * self.cfg.decimation as f64
    }

    fn max_episode_steps(&self) -> u32 {
        (self.cfg.episode_length_s / self.policy_dt()).round() as u32
    }

    fn context(&self) -> StepContext<'_> {
        let ground: &dyn GroundHeight = match &self.ground {
            Ground::Flat => &FlatGround,
            Ground::Grid(grid) => grid.as_ref(),
        };
        StepContext {
            robot: &self.robot,
            cfg: &self.cfg,
            pool: &self.pool,
            term_scales: &self.term_scales,
            nominal_foot_xy: &self.nominal_foot_xy,
            policy_dt: self.policy_dt(),
            max_episode_steps: self.max_episode_steps(),
            max_contact_force: self.max_contact_force,
            ground,
            scan: &self.scan,
        }
    }
}

/// Output buffers of one step, row-major `[num_envs, dim]`.
#[derive(Debug, Clone)]
pub struct EnvBuffers {
    /// `[N, actor_layout.size]`.
    pub actor_obs: Vec<f32>,
    /// `[N, critic_layout.size]`.
    pub critic_obs: Vec<f32>,
    /// `[N, amp_dim]`: AMP state after the step (after a reset for envs that reset).
    pub amp_obs: Vec<f32>,
    /// `[N, amp_dim]`: AMP state before the reset of envs that ended this step (s_t+1 for the
    /// discriminator); equals `amp_obs` elsewhere.
    pub terminal_amp_obs: Vec<f32>,
    /// `[N, critic_layout.size]`: critic observation before the reset of envs that ended this
    /// step (for bootstrapping timeouts); equals `critic_obs` elsewhere.
    pub terminal_critic_obs: Vec<f32>,
    /// `[N]`: task + regularization (+ gait) reward of the step, already times dt.
    pub rewards: Vec<f32>,
    /// `[N]`: the episode ended (for any reason) and the env was reset.
    pub dones: Vec<bool>,
    /// `[N]`: the episode ended by timeout (bootstrap; `dones` is set too).
    pub timeouts: Vec<bool>,
}

/// Running counters over the env's life.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EnvCounters {
    pub steps: u64,
    pub episodes: u64,
    pub timeouts: u64,
    pub terminations: u64,
    /// Envs reset because their physics became non-finite or unstable.
    pub physics_blowups: u64,
}

/// N envs of one robot on one terrain.
pub struct VecEnv {
    shared: Shared,
    curriculum: Option<Curriculum>,
    slots: Vec<EnvSlot>,
    pub actor_layout: ObsLayout,
    pub critic_layout: ObsLayout,
    pub amp_layout: ObsLayout,
    pub buffers: EnvBuffers,
    pub counters: EnvCounters,
    /// Episodes that ended during the last step.
    pub finished: Vec<EpisodeSummary>,
    pool_threads: rayon::ThreadPool,
    /// Per env: the episode's spawn origin and running scores, for the curriculum.
    origins: Vec<[f64; 3]>,
    episode_sums: Vec<EpisodeSums>,
    /// Per env: steps the current episode can run, max minus the step it started at (less than
    /// the max after [`VecEnv::randomize_episode_progress`]); the curriculum judges tracking
    /// and distance over this, so a shortened first episode does not read as a poor one.
    episode_budget: Vec<f64>,
    arena: ArenaSize,
    /// The envs this VecEnv steps, as indices into the run's `cfg.num_envs` (all of them
    /// except in a data-parallel run, docs/cluster.md). Local env i is env `shard.start + i`.
    shard: std::ops::Range<usize>,
}

/// Errors from building the environment.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    #[error(transparent)]
    Robot(#[from] crate::robot::RobotError),
    #[error(transparent)]
    Terrain(#[from] crate::terrain::TerrainError),
    #[error("{}: {source}", path.display())]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A value of the env config out of range (see [`EnvConfig`]'s `validate`).
    #[error("env config: {0}")]
    Invalid(#[from] crate::config::InvalidValue),
    #[error("cannot start {threads} worker threads: {reason}")]
    Threads { threads: usize, reason: String },
}

fn worker_pool(threads: usize) -> Result<rayon::ThreadPool, EnvError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| EnvError::Threads {
            threads,
            reason: e.to_string(),
        })
}

impl VecEnv {
    /// Builds `cfg.num_envs` envs of the robot at `robot_config`, on `terrain` (a preset path;
    /// `None` keeps the robot's flat floor), stepping with `threads` workers (0 = all cores).
    pub fn new(
        robot_config: &Path,
        terrain: Option<&Path>,
        cfg: EnvConfig,
        threads: usize,
    ) -> Result<VecEnv, EnvError> {
        let all = 0..cfg.num_envs;
        VecEnv::new_shard(robot_config, terrain, cfg, threads, all)
    }

    /// The envs `shard` of the `cfg.num_envs` a run has: each steps, draws and climbs the
    /// curriculum exactly as it would among all of them (its streams, terrain column and
    /// starting level are functions of its index in the whole run).
    pub fn new_shard(
        robot_config: &Path,
        terrain: Option<&Path>,
        cfg: EnvConfig,
        threads: usize,
        shard: std::ops::Range<usize>,
    ) -> Result<VecEnv, EnvError> {
        validate(&cfg)?;
        assert!(
            shard.end <= cfg.num_envs,
            "envs {shard:?} of a run of {}",
            cfg.num_envs
        );
        let robot = Robot::load(robot_config)?;
        let (robot, ground, curriculum, scan_cfg) = match terrain {
            None => (robot, Ground::Flat, None, ScanConfig::default()),
            Some(preset) => {
                let tcfg = TerrainConfig::from_path(preset)?;
                let grid = HeightGrid::generate(&tcfg, tcfg.seed)?;
                let spec = crate::robot::scene_spec(&robot.mjcf_path).map_err(|source| {
                    crate::robot::RobotError::Model {
                        config: robot.config_path.clone(),
                        source,
                    }
                })?;
                let (model, _handle) = terrain_model_from_spec(spec, &grid)?;
                let robot =
                    Robot::from_parts(robot.config, robot.config_path, robot.mjcf_path, model)?;
                let curriculum = Curriculum::new(&tcfg.curriculum, &grid, cfg.num_envs, cfg.seed);
                (
                    robot,
                    Ground::Grid(Box::new(grid)),
                    Some(curriculum),
                    tcfg.scan,
                )
            }
        };
        let mut robot = robot;
        if let Some(notice) = robot.set_timestep(cfg.sim_dt) {
            eprintln!("{notice}");
        }
        robot.config.action_scale = cfg.action_scale_for(robot.config.action_scale);
        cfg.solver.apply(&mut robot.model);
        let dr = &cfg.randomization;
        if robot.drives_servos()
            && dr.enabled
            && [dr.kp, dr.kd, dr.motor_strength] != [[1.0, 1.0]; 3]
        {
            eprintln!(
                "{}: actuation = \"servo\": the model's servos act, so env.randomization.kp, kd and motor_strength do not apply",
                robot.config_path.display()
            );
        }
        let collider = cfg
            .terrain_collider
            .resolve(robot.config.terrain_contacts.collider);
        // On the final model (after a terrain rebuilt it), before the pool copies it.
        robot.use_terrain_collider(collider)?;
        let grid = match &ground {
            Ground::Grid(g) => Some(g.as_ref()),
            Ground::Flat => None,
        };
        let arena = robot
            .size_arena(grid)
            .map_err(|source| crate::robot::RobotError::Model {
                config: robot.config_path.clone(),
                source,
            })?;
        let scan = HeightScan::new(&scan_cfg);
        let pool = Arc::new(build_model_pool(&robot, &cfg.randomization, cfg.seed));
        let policy_dt = robot.model.timestep() * cfg.decimation as f64;
        let term_scales = REWARD_TERMS
            .iter()
            .map(|t| (t.scale)(&cfg.rewards) * policy_dt)
            .collect();
        let weight = robot.model.total_mass() * 9.81;
        let max_contact_force = if cfg.gait.max_contact_force > 0.0 {
            cfg.gait.max_contact_force
        } else {
            weight
        };
        let nominal_foot_xy = nominal_foot_xy(&robot);
        let shape = ObsShape {
            robot: &robot.config,
            scan: &scan,
        };
        let actor_layout = ObsLayout::new(&shape, &cfg.actor_obs);
        let critic_layout = ObsLayout::new(&shape, &cfg.critic_obs);
        let amp_layout = ObsLayout::new(&shape, &[ObsBlock::AmpState]);
        let n = shard.len();
        let buffers = EnvBuffers {
            actor_obs: vec![0.0; n * actor_layout.size],
            critic_obs: vec![0.0; n * critic_layout.size],
            amp_obs: vec![0.0; n * amp_layout.size],
            terminal_amp_obs: vec![0.0; n * amp_layout.size],
            terminal_critic_obs: vec![0.0; n * critic_layout.size],
            rewards: vec![0.0; n],
            dones: vec![false; n],
            timeouts: vec![false; n],
        };
        let pool_threads = worker_pool(threads)?;
        let mut env = VecEnv {
            shared: Shared {
                robot,
                cfg,
                pool,
                ground,
                scan,
                term_scales,
                nominal_foot_xy,
                max_contact_force,
            },
            curriculum,
            slots: Vec::new(),
            actor_layout,
            critic_layout,
            amp_layout,
            buffers,
            counters: EnvCounters::default(),
            finished: Vec::new(),
            pool_threads,
            origins: vec![[0.0; 3]; n],
            episode_sums: vec![EpisodeSums::default(); n],
            episode_budget: vec![0.0; n],
            arena,
            shard,
        };
        env.build_slots();
        let whole = env.max_episode_steps() as f64;
        env.episode_budget.fill(whole);
        Ok(env)
    }

    fn build_slots(&mut self) {
        let first = self.shard.start;
        for i in 0..self.num_envs() {
            self.origins[i] = self.spawn_origin(first + i);
        }
        let origins = &self.origins;
        let cx = self.shared.context();
        let shard = self.shard.clone();
        let slots: Vec<EnvSlot> = self.pool_threads.install(|| {
            shard
                .into_par_iter()
                .map(|g| EnvSlot::new(g, &cx, origins[g - first]))
                .collect()
        });
        self.slots = slots;
        self.observe_all();
    }

    /// Where env `env`'s next episode spawns (world; z is the ground there).
    fn spawn_origin(&self, env: usize) -> [f64; 3] {
        self.curriculum.as_ref().map_or([0.0; 3], |c| c.origin(env))
    }

    /// Steps with `threads` workers from now on (0 = all cores). Results do not depend on the
    /// thread count, so this may change between any two steps.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), EnvError> {
        self.pool_threads = worker_pool(threads)?;
        Ok(())
    }

    /// Worker threads the env steps with.
    pub fn threads(&self) -> usize {
        self.pool_threads.current_num_threads()
    }

    /// Envs this VecEnv steps (all of the run's, except in a data-parallel run).
    pub fn num_envs(&self) -> usize {
        self.shard.len()
    }
    /// Envs of the whole run (`cfg.num_envs`), across every rank.
    pub fn total_envs(&self) -> usize {
        self.shared.cfg.num_envs
    }
    /// The run's envs this VecEnv steps.
    pub fn shard(&self) -> std::ops::Range<usize> {
        self.shard.clone()
    }
    pub fn num_actions(&self) -> usize {
        self.shared.robot.dof()
    }
    pub fn robot(&self) -> &Robot {
        &self.shared.robot
    }
    /// The narrow phase the envs use against heightfields (the config's choice resolved
    /// against the robot's).
    pub fn terrain_collider(&self) -> crate::mj::TerrainCollider {
        self.shared.robot.model.terrain_collider()
    }

    pub fn config(&self) -> &EnvConfig {
        &self.shared.cfg
    }
    /// Policy step, s (sim dt x decimation).
    pub fn policy_dt(&self) -> f64 {
        self.shared.policy_dt()
    }
    pub fn max_episode_steps(&self) -> u32 {
        self.shared.max_episode_steps()
    }
    /// The scale the learner multiplies the discriminator's style reward by (scale x dt).
    pub fn style_reward_scale(&self) -> f64 {
        self.shared.cfg.rewards.style * self.policy_dt()
    }
    /// Names of the reward terms, in the order of [`EpisodeSummary::terms`].
    pub fn reward_term_names(&self) -> Vec<&'static str> {
        REWARD_TERMS.iter().map(|t| t.name).collect()
    }
    /// Indices into [`Self::reward_term_names`] of the terms metrics.csv logs: all but those of
    /// [`LOGGED_ONLY_WHEN_ON`] whose scale is 0.
    pub fn logged_reward_terms(&self) -> Vec<usize> {
        REWARD_TERMS
            .iter()
            .enumerate()
            .filter(|(k, t)| {
                self.shared.term_scales[*k] != 0.0 || !LOGGED_ONLY_WHEN_ON.contains(&t.name)
            })
            .map(|(k, _)| k)
            .collect()
    }
    /// Mean curriculum level per terrain type (empty on flat ground).
    pub fn mean_level_per_type(&self) -> Vec<crate::terrain::TypeLevel> {
        self.curriculum
            .as_ref()
            .map_or_else(Vec::new, Curriculum::mean_level_per_type)
    }
    /// Mean curriculum level over all envs (`None` on flat ground).
    pub fn mean_level(&self) -> Option<f64> {
        self.curriculum.as_ref().map(Curriculum::mean_level)
    }
    /// Every env's curriculum level and constant-yaw flag (`None` on flat ground).
    pub fn curriculum_state(&self) -> Option<CurriculumState> {
        self.curriculum.as_ref().map(Curriculum::state)
    }
    /// Moves every env to the curriculum place `state` records and starts new episodes there
    /// (a resumed run continues at the levels it reached). Refuses a state that does not fit
    /// this env's count or terrain.
    pub fn restore_curriculum(&mut self, state: &CurriculumState) -> Result<(), String> {
        let Some(curriculum) = &mut self.curriculum else {
            return Err("this run has no terrain curriculum".into());
        };
        curriculum.restore(state)?;
        let first = self.shard.start;
        for (i, slot) in self.slots.iter_mut().enumerate() {
            self.origins[i] = curriculum.origin(first + i);
            slot.constant_yaw = curriculum.constant_yaw(first + i);
        }
        self.reset_all();
        Ok(())
    }
    /// The levels and flags of this VecEnv's own envs (its shard of the run's).
    pub fn own_curriculum_state(&self) -> Option<CurriculumState> {
        let state = self.curriculum_state()?;
        let r = self.shard.clone();
        Some(CurriculumState {
            levels: state.levels[r.clone()].to_vec(),
            constant_yaw: state.constant_yaw[r].to_vec(),
        })
    }
    /// Takes the whole run's levels and flags as `state` records them without moving this
    /// VecEnv's envs (which `state` must match): the other ranks' envs, for the level columns
    /// and checkpoints of a data-parallel run.
    pub fn adopt_curriculum(&mut self, state: &CurriculumState) -> Result<(), String> {
        let Some(curriculum) = &mut self.curriculum else {
            return Err("this run has no terrain curriculum".into());
        };
        curriculum.restore(state)
    }
    /// The per-env arena and where its size came from.
    pub fn arena(&self) -> ArenaSize {
        self.arena
    }
    /// Bytes of simulation state per env: its mjData and slot, plus its share of the model
    /// pool (each pool model holds its own copy of the terrain heightfield).
    pub fn bytes_per_env(&self) -> usize {
        let data = self.slots.first().map_or(0, |s| s.data.bytes());
        let pool: usize = self.shared.pool.iter().map(|v| v.model.bytes()).sum();
        data + std::mem::size_of::<EnvSlot>() + pool / self.slots.len().max(1)
    }
    /// The randomized model pool the envs step with (shared, read-only).
    pub fn model_pool(&self) -> Arc<Vec<ModelVariant>> {
        Arc::clone(&self.shared.pool)
    }
    /// Index into [`VecEnv::model_pool`] of the model env `i` steps with.
    pub fn variant_index(&self, i: usize) -> usize {
        self.slots[i].variant
    }
    /// The MuJoCo data of env `i` (read-only).
    pub fn data(&self, i: usize) -> &Data {
        &self.slots[i].data
    }
    /// The state captured after the last step of env `i`.
    pub fn state(&self, i: usize) -> &super::RobotState {
        &self.slots[i].state
    }
    /// Overwrites env `i`'s velocities with NaN, as a blown-up simulation would: tests use
    /// it to check that the env resets and counts such envs instead of crashing.
    pub fn corrupt_state_for_test(&mut self, i: usize) {
        self.slots[i].data.qvel_mut().fill(f64::NAN);
    }

    /// Env `i`'s current command (vx, vy, yaw rate).
    pub fn command(&self, i: usize) -> [f64; 3] {
        self.slots[i].command.velocity
    }
    /// Overrides env `i`'s command (evaluation, recording) and rewrites the command block of its
    /// actor and critic observations, so the next action already sees it. Heading mode still
    /// steers the yaw rate at the next step if enabled.
    pub fn set_command(&mut self, i: usize, velocity: [f64; 3]) {
        self.slots[i].command.velocity = velocity;
        let cx = self.shared.context();
        let slot = &mut self.slots[i];
        for (layout, rows) in [
            (&self.actor_layout, &mut self.buffers.actor_obs),
            (&self.critic_layout, &mut self.buffers.critic_obs),
        ] {
            if let Some(span) = layout.span(ObsBlock::Commands) {
                let row = &mut rows[i * layout.size..(i + 1) * layout.size];
                slot.write_block(&cx, span, &mut row[span.range()], false);
            }
        }
    }
    /// Env `i`'s randomized model variant.
    pub fn variant(&self, i: usize) -> &ModelVariant {
        &self.shared.pool[self.slots[i].variant]
    }
    /// Env `i`'s gait-clock phase.
    pub fn gait_phase(&self, i: usize) -> f64 {
        self.slots[i].clock.phase
    }

    /// Resets every env (a new episode everywhere) and recomputes the observations.
    pub fn reset_all(&mut self) {
        let first = self.shard.start;
        let origins = &self.origins;
        let cx = self.shared.context();
        let slots = &mut self.slots;
        self.pool_threads.install(|| {
            slots
                .par_iter_mut()
                .for_each(|slot| slot.reset(&cx, origins[slot.index - first]))
        });
        self.episode_sums.fill(EpisodeSums::default());
        self.episode_budget
            .fill(self.shared.max_episode_steps() as f64);
        self.observe_all();
    }

    /// Moves every env to a random step of its running episode, drawn from its own stream, so
    /// the envs' timeouts (and resets) spread evenly instead of all falling in one step.
    pub fn randomize_episode_progress(&mut self) {
        let max = self.max_episode_steps();
        for (slot, budget) in self.slots.iter_mut().zip(&mut self.episode_budget) {
            slot.episode_step = slot.rng.random_range(0..max.max(1));
            *budget = (max - slot.episode_step) as f64;
        }
    }

    /// One policy step for every env. `actions` is `[N, num_actions]`, row-major. Results are
    /// in [`VecEnv::buffers`]; episodes that ended are in [`VecEnv::finished`].
    pub fn step(&mut self, actions: &[f32]) {
        let n = self.num_envs();
        let na = self.num_actions();
        assert_eq!(
            actions.len(),
            n * na,
            "actions must be [num_envs, num_actions]"
        );
        let amp = self.amp_layout.size;
        let critic = self.critic_layout.size;
        self.finished.clear();
        {
            let cx = self.shared.context();
            let slots = &mut self.slots;
            let b = &mut self.buffers;
            let sums = &mut self.episode_sums;
            let (amp_layout, critic_layout) = (&self.amp_layout, &self.critic_layout);
            self.pool_threads.install(|| {
                slots
                    .par_iter_mut()
                    .zip(actions.par_chunks(na))
                    .zip(b.rewards.par_iter_mut())
                    .zip(b.dones.par_iter_mut())
                    .zip(b.timeouts.par_iter_mut())
                    .zip(b.terminal_amp_obs.par_chunks_mut(amp))
                    .zip(b.terminal_critic_obs.par_chunks_mut(critic))
                    .zip(sums.par_iter_mut())
                    .for_each(
                        |(
                            ((((((slot, action), reward), done), timeout), t_amp), t_critic),
                            sum,
                        )| {
                            let (r, end) = slot.step(&cx, action);
                            *reward = r as f32;
                            *done = end.is_some();
                            *timeout = end == Some(EpisodeEnd::Timeout);
                            if let Some(end) = end {
                                // s_t+1 of the ending transition, captured before the reset. A
                                // blown-up state is garbage: the sequential pass below keeps the
                                // last valid rows instead.
                                if end != EpisodeEnd::PhysicsBlowUp {
                                    sum.add(slot);
                                    slot.write_blocks(&cx, amp_layout, t_amp, false);
                                    slot.write_blocks(&cx, critic_layout, t_critic, false);
                                }
                                slot.finish(end);
                            } else {
                                sum.add(slot);
                            }
                        },
                    )
            });
        }

        // Curriculum moves (sequential: it owns one stream per env), then the resets.
        self.counters.steps += n as u64;
        let mut reset_any = false;
        for i in 0..n {
            let Some(summary) = self.slots[i].finished.take() else {
                continue;
            };
            reset_any = true;
            self.counters.episodes += 1;
            match summary.end {
                EpisodeEnd::Timeout => self.counters.timeouts += 1,
                EpisodeEnd::Terminated => self.counters.terminations += 1,
                EpisodeEnd::PhysicsBlowUp => {
                    self.counters.physics_blowups += 1;
                    let b = &mut self.buffers;
                    let (row, crow) = (i * amp..(i + 1) * amp, i * critic..(i + 1) * critic);
                    b.terminal_amp_obs[row.clone()].copy_from_slice(&b.amp_obs[row]);
                    b.terminal_critic_obs[crow.clone()].copy_from_slice(&b.critic_obs[crow]);
                }
            }
            let max_steps = self.shared.max_episode_steps() as f64;
            let budget = self.episode_budget[i];
            if let Some(curriculum) = &mut self.curriculum {
                let base = self.slots[i].state.base_pos;
                let o = self.origins[i];
                let cmd = self.slots[i].command.velocity;
                let stats = ResetStats {
                    distance: ((base[0] - o[0]).powi(2) + (base[1] - o[1]).powi(2)).sqrt(),
                    commanded_distance: (cmd[0] * cmd[0] + cmd[1] * cmd[1]).sqrt()
                        * self.shared.cfg.episode_length_s
                        * (budget / max_steps),
                    tracking: self.episode_sums[i].tracking / budget,
                    progress: self.episode_sums[i].progress(),
                };
                let g = self.shard.start + i;
                curriculum.update(g, &stats);
                self.origins[i] = curriculum.origin(g);
                self.slots[i].constant_yaw = curriculum.constant_yaw(g);
            }
            self.episode_sums[i] = EpisodeSums::default();
            self.episode_budget[i] = max_steps;
            self.finished.push(summary);
        }
        if reset_any {
            let first = self.shard.start;
            let origins = &self.origins;
            let dones = &self.buffers.dones;
            let cx = self.shared.context();
            let slots = &mut self.slots;
            self.pool_threads.install(|| {
                slots
                    .par_iter_mut()
                    .zip(dones.par_iter())
                    .for_each(|(slot, done)| {
                        if *done {
                            slot.reset(&cx, origins[slot.index - first]);
                        }
                    })
            });
        }
        self.observe_all();
        // Non-ending envs: the terminal rows mirror the live ones.
        for i in 0..n {
            if !self.buffers.dones[i] {
                let row = i * amp..(i + 1) * amp;
                let (live, term) = (&self.buffers.amp_obs, &mut self.buffers.terminal_amp_obs);
                term[row.clone()].copy_from_slice(&live[row]);
                let crow = i * critic..(i + 1) * critic;
                let (live, term) = (
                    &self.buffers.critic_obs,
                    &mut self.buffers.terminal_critic_obs,
                );
                term[crow.clone()].copy_from_slice(&live[crow]);
            }
        }
    }

    /// Fills the actor, critic and AMP buffers from every env's current state.
    fn observe_all(&mut self) {
        let (a, c, m) = (
            self.actor_layout.size,
            self.critic_layout.size,
            self.amp_layout.size,
        );
        let cx = self.shared.context();
        let slots = &mut self.slots;
        let b = &mut self.buffers;
        let layouts = (&self.actor_layout, &self.critic_layout, &self.amp_layout);
        self.pool_threads.install(|| {
            slots
                .par_iter_mut()
                .zip(b.actor_obs.par_chunks_mut(a))
                .zip(b.critic_obs.par_chunks_mut(c))
                .zip(b.amp_obs.par_chunks_mut(m))
                .for_each(|(((slot, actor), critic), amp)| {
                    slot.write_blocks(&cx, layouts.0, actor, true);
                    slot.write_blocks(&cx, layouts.1, critic, false);
                    slot.write_blocks(&cx, layouts.2, amp, false);
                })
        });
    }

    // Placement: evaluations start episodes at a pose of their choosing (a stair flight's
    // foot, a tile centre) instead of the curriculum's spawn origin.

    /// Starts a new episode of env `i` with its base above `origin` (world x, y and the ground
    /// height z there), lifted like every reset (spawn height, then the lowest foot 1 cm above
    /// the ground under it), with base yaw `yaw` (rad, about world z), and recomputes env `i`'s
    /// actor, critic and AMP rows (the terminal rows mirror them). Everything else starts as
    /// in any reset: model draw, joint pose, command (override it with
    /// [`VecEnv::set_command`]), gait-clock phase. `origin` becomes the episode's spawn
    /// origin for the curriculum's score; the env's next automatic reset spawns wherever the
    /// curriculum (if any) sends it.
    pub fn reset_at(&mut self, i: usize, origin: [f64; 3], yaw: f64) {
        self.origins[i] = origin;
        self.episode_sums[i] = EpisodeSums::default();
        self.episode_budget[i] = self.shared.max_episode_steps() as f64;
        let cx = self.shared.context();
        // The reset first places the base at the origin's z and then lifts it onto its
        // lowest foot, so the final height does not depend on that z; starting above the
        // ground under every nominal foot (unturned and turned) keeps the first placement out
        // of raised ground, where MuJoCo would collect a deep pile of contacts.
        let [x, y, _] = origin;
        let highest = self
            .shared
            .nominal_foot_xy
            .iter()
            .flat_map(|&[fx, fy]| {
                [0.0, yaw].map(|a: f64| {
                    let (s, c) = a.sin_cos();
                    cx.ground.height(x + c * fx - s * fy, y + s * fx + c * fy)
                })
            })
            .fold(origin[2], f64::max);
        let slot = &mut self.slots[i];
        slot.reset_facing(&cx, [x, y, highest], yaw);
        let layouts = [&self.actor_layout, &self.critic_layout, &self.amp_layout];
        let b = &mut self.buffers;
        for (k, (layout, rows)) in layouts
            .into_iter()
            .zip([&mut b.actor_obs, &mut b.critic_obs, &mut b.amp_obs])
            .enumerate()
        {
            let row = &mut rows[i * layout.size..(i + 1) * layout.size];
            // Sensor noise only on the actor rows, as every observation pass does.
            slot.write_blocks(&cx, layout, row, k == 0);
        }
        let (amp, critic) = (self.amp_layout.size, self.critic_layout.size);
        let (row, crow) = (i * amp..(i + 1) * amp, i * critic..(i + 1) * critic);
        b.terminal_amp_obs[row.clone()].copy_from_slice(&b.amp_obs[row]);
        b.terminal_critic_obs[crow.clone()].copy_from_slice(&b.critic_obs[crow]);
        b.dones[i] = false;
        b.timeouts[i] = false;
    }

    /// The generated height grid the envs walk on; `None` on the robot's flat floor.
    pub fn height_grid(&self) -> Option<&HeightGrid> {
        match &self.shared.ground {
            Ground::Flat => None,
            Ground::Grid(grid) => Some(grid),
        }
    }

    /// The height scan the observations sample (its points in the yaw frame).
    pub fn height_scan(&self) -> &HeightScan {
        &self.shared.scan
    }

    /// World z of the ground at (x, y), m: the grid's surface, or 0 on the flat floor.
    pub fn ground_height(&self, x: f64, y: f64) -> f64 {
        self.shared.context().ground.height(x, y)
    }
}

/// Foot xy relative to the base at the nominal pose, base frame.
fn nominal_foot_xy(robot: &Robot) -> Vec<[f64; 2]> {
    let mut data = Data::new(&robot.model);
    // Far above any terrain: at world (0, 0) a preset may have a step, and a robot placed
    // inside it fills MuJoCo's contact arena for nothing. Only the xy offsets are kept.
    robot.place_at(&mut data, [0.0, 0.0, robot.spawn_height + 100.0]);
    (0..robot.feet.len())
        .map(|i| {
            let p = robot.foot_position(&data, i);
            [p[0], p[1]]
        })
        .collect()
}

/// The config loader's check, repeated for an `EnvConfig` built in code.
fn validate(cfg: &EnvConfig) -> Result<(), EnvError> {
    use crate::config::Validate;
    Ok(cfg.validate()?)
}

/// An episode's running curriculum scores: the tracking term and the commanded and made-good
/// speeds, summed over its steps (docs/terrain.md, "Curriculum").
#[derive(Debug, Clone, Copy, Default)]
struct EpisodeSums {
    tracking: f64,
    commanded: f64,
    made_good: f64,
}

impl EpisodeSums {
    fn add(&mut self, slot: &EnvSlot) {
        self.tracking += slot.last_tracking;
        self.commanded += slot.last_progress[0];
        self.made_good += slot.last_progress[1];
    }

    fn progress(&self) -> f64 {
        if self.commanded > 0.0 {
            self.made_good / self.commanded
        } else {
            1.0
        }
    }
}
