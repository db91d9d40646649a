//! The DAgger loop of `gaitforge distill` (docs/learning.md, "Student"). Every iteration is one
//! segment of `num_steps_per_env` steps of every env: the student acts (early on the teacher
//! drives a falling share of the envs), the teacher labels every step with its action and its
//! latent [l_e, l_p], and the student is fitted to the labels by truncated BPTT over the
//! segment.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, ensure};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::checkpoint::{StudentCheckpoint, load_student_checkpoint, save_student_checkpoint};
use super::{DistillConfig, ObservationDelay, StartLevels, student_config_for};
use crate::config::Validate;
use crate::dist::{Comm, Solo};
use crate::env::{ObsBlock, VecEnv};
use crate::eval::checkpoint_file;
use crate::rl::student::{
    DaggerStorage, StudentPolicy, StudentRunner, StudentStats, StudentTrainer,
};
use crate::rl::{ActWorkspace, ActorCritic};
use crate::robot::robot_config_path;
use crate::train::level_columns::LevelColumns;
use crate::train::metrics::MetricsCsv;
use crate::train::progress::Progress;
use crate::train::ranks::Ranks;
use crate::train::rollout::EpisodeTally;
use crate::train::trainer::write_config;
use crate::train::{
    CHECKPOINT_FILE, METRICS_FILE, RunOptions, TrainingCheckpoint, check_layouts,
    load_policy_checkpoint, read_training_metadata, to_record,
};

/// How a distillation ended.
#[derive(Debug, Clone, PartialEq)]
pub struct DistillOutcome {
    /// Iterations completed in total (including those before a resume).
    pub iterations: usize,
    /// Env steps of this invocation.
    pub policy_steps: u64,
    pub wall_seconds: f64,
    /// Stopped by `stop` before `iterations`.
    pub interrupted: bool,
    pub checkpoint: PathBuf,
    /// The last update's losses.
    pub last: StudentStats,
}

/// One row of `metrics.csv`.
#[derive(Debug, Default, Serialize)]
struct DistillRow {
    iteration: usize,
    policy_steps: u64,
    wall_s: f64,
    collect_s: f64,
    learn_s: f64,
    steps_per_s: f64,
    teacher_share: f64,
    imitation_loss: f64,
    reconstruction_loss: f64,
    grad_norm: f64,
    episodes: usize,
    mean_episode_reward: f64,
    mean_episode_length: f64,
    terminations: usize,
    physics_blowups: usize,
    #[serde(flatten)]
    levels: LevelColumns,
}

/// The teacher's network and what it was trained with.
struct Teacher {
    ac: ActorCritic,
    meta: TrainingCheckpoint,
    file: PathBuf,
}

/// Distills `cfg.teacher` into a student in `out_dir` until `cfg.iterations` or `stop`.
pub fn distill(
    cfg: &DistillConfig,
    out_dir: &Path,
    opts: &RunOptions,
    stop: &AtomicBool,
) -> anyhow::Result<DistillOutcome> {
    distill_as(Arc::new(Solo), cfg, out_dir, opts, stop)
}

/// [`distill`] as one rank of the data-parallel run `comm` (docs/cluster.md): this rank steps
/// its share of the envs in whole `forward_tile` tiles, the student's update runs on every
/// rank's segment with the gradient shards split, rank 0 writes the run folder; the student is
/// bitwise that of one process.
pub fn distill_as(
    comm: Arc<dyn Comm>,
    cfg: &DistillConfig,
    out_dir: &Path,
    opts: &RunOptions,
    stop: &AtomicBool,
) -> anyhow::Result<DistillOutcome> {
    cfg.validate().context("the distillation config")?;
    if comm.rank() == 0 {
        std::fs::create_dir_all(out_dir)
            .with_context(|| format!("cannot create the run folder {}", out_dir.display()))?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cfg.threads)
        .build()
        .context("starting the worker threads")?;
    pool.install(|| run(cfg, out_dir, opts, stop, comm))
}

/// The envs of the run: `num_envs`, or the teacher's count.
fn total_envs(cfg: &DistillConfig, meta: &TrainingCheckpoint) -> usize {
    if cfg.num_envs > 0 {
        cfg.num_envs
    } else {
        meta.config.env.num_envs
    }
}

/// Refuses a split the run cannot make: every rank needs a tile of envs and gradient shards.
fn check_split(cfg: &DistillConfig, ranks: &Ranks) -> anyhow::Result<()> {
    let k = ranks.comm.size();
    let tiles = ranks.total_envs.div_ceil(ranks.unit);
    if k == 1 || (tiles >= k && cfg.student.grad_shards >= k) {
        return Ok(());
    }
    anyhow::bail!(
        "{k} ranks need at least {k} tiles of forward_tile = {} envs (num_envs: {}) and \
         student.grad_shards >= {k} (it is {}); raise them with --set or run fewer ranks",
        ranks.unit,
        ranks.total_envs,
        cfg.student.grad_shards
    )
}

/// This rank's envs of the teacher's env at this run's size and seed, on this run's terrain
/// (or the teacher's).
fn build_env(
    cfg: &DistillConfig,
    meta: &TrainingCheckpoint,
    shard: std::ops::Range<usize>,
) -> anyhow::Result<VecEnv> {
    let mut env_cfg = meta.config.env.clone();
    env_cfg.num_envs = total_envs(cfg, meta);
    env_cfg.seed = cfg.seed;
    env_cfg.terrain_collider = meta.terrain_collider.into();
    let terrain = cfg.terrain_path().or_else(|| meta.config.terrain_path());
    let robot = robot_config_path(&meta.config.robot);
    let mut env = VecEnv::new_shard(&robot, terrain.as_deref(), env_cfg, cfg.threads, shard)
        .with_context(|| format!("building the environment for {}", robot.display()))?;
    if cfg.random_initial_episode_progress {
        env.randomize_episode_progress();
    }
    Ok(env)
}

fn load_teacher(
    cfg: &DistillConfig,
    env: &VecEnv,
    meta: TrainingCheckpoint,
    file: PathBuf,
) -> anyhow::Result<Teacher> {
    check_layouts(&file, &meta, &env.actor_layout, &env.critic_layout)?;
    let mut ac = ActorCritic::new(
        &meta.config.policy,
        env.actor_layout.size,
        Some(env.critic_layout.size),
        env.num_actions(),
    );
    load_policy_checkpoint(&file, &mut ac)?;
    ensure!(
        ac.latent_dim() > 0,
        "teacher {}: not a stage-2 teacher: its actor has no terrain and privileged encoders \
         (teacher = {:?})",
        file.display(),
        cfg.teacher
    );
    Ok(Teacher { ac, meta, file })
}

fn run(
    cfg: &DistillConfig,
    out_dir: &Path,
    opts: &RunOptions,
    stop: &AtomicBool,
    comm: Arc<dyn Comm>,
) -> anyhow::Result<DistillOutcome> {
    let teacher_file = checkpoint_file(&cfg.teacher_path());
    let meta = read_training_metadata(&teacher_file)
        .with_context(|| format!("reading the teacher (teacher = {:?})", cfg.teacher))?;
    let ranks = Ranks::new(comm, total_envs(cfg, &meta), cfg.forward_tile);
    check_split(cfg, &ranks)?;
    let root = ranks.is_root();
    let mut env = build_env(cfg, &meta, ranks.shard())?;
    let teacher = load_teacher(cfg, &env, meta, teacher_file)?;
    let proprio = env
        .actor_layout
        .span(ObsBlock::Proprio)
        .context("the teacher's observation has no proprio block for the student's memory")?
        .range();
    let mut resolved = cfg.clone();
    resolved.student = student_config_for(&cfg.student, &teacher.meta.config.policy, proprio)
        .context("the student's networks from the teacher's")?;
    let (obs_dim, act_dim) = (env.actor_layout.size, env.num_actions());
    let mut student = StudentPolicy::new(&resolved.student, obs_dim, act_dim);
    student.init_low_level_from(&teacher.ac);
    let steps = cfg.num_steps_per_env;
    let mut trainer = StudentTrainer::new(student, steps);
    if !ranks.is_solo() {
        trainer.set_comm(Arc::clone(&ranks.comm));
    }
    let checkpoint_path = out_dir.join(CHECKPOINT_FILE);
    let template = StudentCheckpoint {
        iteration: 0,
        robot: env.robot().config.name.clone(),
        observation_layout: env.actor_layout.clone(),
        config: resolved.clone(),
        env: env.config().clone(),
        teacher: teacher.file.display().to_string(),
        terrain_collider: env.terrain_collider(),
        curriculum: None,
    };
    let start = if opts.resume {
        resume(&checkpoint_path, &mut trainer, &mut env, cfg, root)?
    } else {
        start_at_teacher_levels(cfg, &teacher.meta, &mut env)?;
        0
    };
    let columns = to_record(&DistillRow {
        levels: LevelColumns::of(&env),
        ..DistillRow::default()
    })
    .context("metrics columns")?
    .names;
    let mut metrics = if root {
        write_config(&resolved, out_dir)?;
        let metrics_path = out_dir.join(METRICS_FILE);
        Some(if opts.resume {
            MetricsCsv::resume_after(&metrics_path, columns, env.terrain_collider(), start)?.0
        } else {
            MetricsCsv::create(&metrics_path, columns, env.terrain_collider())?
        })
    } else {
        None
    };
    let progress = Progress::new(opts.progress && root, cfg.iterations, start);

    // This rank's envs; `total` of the whole run.
    let n = env.num_envs();
    let total = ranks.total_envs;
    let own = ranks.shard();
    let latent_dim = teacher.ac.latent_dim();
    let mut data = DaggerStorage::new(
        steps,
        n,
        obs_dim,
        act_dim,
        latent_dim,
        trainer.policy.state_dim(),
    );
    // The whole run's segment, gathered from every rank (a multi-rank run only).
    let mut whole = (!ranks.is_solo()).then(|| {
        DaggerStorage::new(
            steps,
            total,
            obs_dim,
            act_dim,
            latent_dim,
            trainer.policy.state_dim(),
        )
    });
    let mut runner = StudentRunner::with_tile(&trainer.policy, n, cfg.forward_tile);
    let mut ws = ActWorkspace::with_tile(cfg.forward_tile);
    let (mut mu, mut values, mut latents) = (
        vec![0.0; n * act_dim],
        vec![0.0; n],
        vec![0.0; n * latent_dim],
    );
    let (mut obs, mut critic_obs) = (
        vec![0.0; n * obs_dim],
        vec![0.0; env.critic_layout.size * n],
    );
    let (mut student_actions, mut actions) = (vec![0.0; n * act_dim], vec![0.0; n * act_dim]);
    let mut delay = ObservationDelay::new(cfg.max_observation_delay, n, obs_dim);
    let mut seen = vec![0.0; n * obs_dim];
    let started = Instant::now();
    let mut iteration = start;
    let mut policy_steps = 0u64;
    let mut last = StudentStats::default();
    let mut interrupted = false;
    while iteration < cfg.iterations {
        if ranks.any_stop(stop.load(Ordering::Relaxed)) {
            interrupted = true;
            break;
        }
        let mut rng = iteration_rng(cfg.seed, iteration);
        let share = cfg.teacher_share.at(iteration);
        // Drawn for every env of the run, so the stream continues as in one process.
        let drawn: Vec<bool> = (0..total).map(|_| rng.random::<f64>() < share).collect();
        let by_teacher = &drawn[own.clone()];
        delay.draw(cfg.seed, iteration, total, own.clone());
        let collect_started = Instant::now();
        data.clear();
        let (h, c) = runner.state();
        data.set_initial_state(h, c)?;
        let mut tally = EpisodeTally::new(env.reward_term_names().len());
        for _ in 0..steps {
            obs.copy_from_slice(&env.buffers.actor_obs);
            critic_obs.copy_from_slice(&env.buffers.critic_obs);
            teacher.ac.teacher_labels(
                &obs,
                Some(&critic_obs),
                &mut ws,
                &mut mu,
                &mut values,
                &mut latents,
            );
            // The student's view: the observation its delay old (the current one when off).
            let student_obs = if delay.is_off() {
                &obs
            } else {
                delay.view(&obs, &mut seen);
                &seen
            };
            runner.act(&trainer.policy, student_obs, &mut student_actions, None);
            for (e, &teacher_acts) in by_teacher.iter().enumerate() {
                let from = if teacher_acts { &mu } else { &student_actions };
                let r = e * act_dim..(e + 1) * act_dim;
                actions[r.clone()].copy_from_slice(&from[r]);
            }
            env.step(&actions);
            data.add_step(student_obs, &mu, &latents, &env.buffers.dones)?;
            delay.after_step(&env.buffers.dones);
            runner.reset(&env.buffers.dones);
            for episode in &env.finished {
                tally.add(episode);
            }
            if ranks.any_stop(stop.load(Ordering::Relaxed)) {
                break;
            }
        }
        if data.filled() < steps {
            interrupted = true;
            break;
        }
        let collect_s = collect_started.elapsed().as_secs_f64();
        let learn_started = Instant::now();
        last = match &mut whole {
            None => trainer.update(&data, &mut rng),
            Some(whole) => {
                gather_segment(&ranks, &data, whole);
                trainer.update(whole, &mut rng)
            }
        };
        let learn_s = learn_started.elapsed().as_secs_f64();
        iteration += 1;
        policy_steps += (total * steps) as u64;
        ranks.share_curriculum(&mut env)?;
        let tally = ranks.sum_tally(&tally);
        let Some(metrics) = &mut metrics else {
            continue;
        };
        let levels = LevelColumns::of(&env);
        let row = DistillRow {
            iteration,
            policy_steps: (iteration * total * steps) as u64,
            wall_s: started.elapsed().as_secs_f64(),
            collect_s,
            learn_s,
            steps_per_s: (total * steps) as f64 / (collect_s + learn_s),
            teacher_share: share,
            imitation_loss: last.imitation_loss,
            reconstruction_loss: last.reconstruction_loss,
            grad_norm: last.grad_norm,
            episodes: tally.episodes,
            mean_episode_reward: tally.per_episode(tally.reward),
            mean_episode_length: tally.per_episode(tally.length),
            terminations: tally.terminations,
            physics_blowups: tally.physics_blowups,
            levels,
        };
        metrics.row(&row)?;
        let level = row
            .levels
            .mean()
            .map_or(String::new(), |l| format!(" | level {l:.2}"));
        progress.report(
            iteration,
            format!(
                "imitation {:.4} | reconstruction {:.4} | teacher {:.2}{level}",
                last.imitation_loss, last.reconstruction_loss, share
            ),
        );
        if iteration.is_multiple_of(cfg.checkpoint_every) && iteration < cfg.iterations {
            save(&checkpoint_path, &trainer, &template, &env, iteration)?;
        }
    }
    progress.finish();
    if root {
        save(&checkpoint_path, &trainer, &template, &env, iteration)?;
    }
    Ok(DistillOutcome {
        iterations: iteration,
        policy_steps,
        wall_seconds: started.elapsed().as_secs_f64(),
        interrupted,
        checkpoint: checkpoint_path,
        last,
    })
}

/// The whole run's segment in `whole` from every rank's `local` one, laid out as one process
/// would store it.
fn gather_segment(ranks: &Ranks, local: &DaggerStorage, whole: &mut DaggerStorage) {
    let steps = local.steps();
    let fields: [(&[f32], &mut [f32], usize); 4] = [
        (&local.obs, &mut whole.obs, local.obs_dim()),
        (
            &local.teacher_actions,
            &mut whole.teacher_actions,
            local.act_dim(),
        ),
        (
            &local.teacher_latents,
            &mut whole.teacher_latents,
            local.latent_dim(),
        ),
        (&local.dones, &mut whole.dones, 1),
    ];
    for (src, dst, dim) in fields {
        ranks.gather_steps_into(src, dst, steps, dim);
    }
    whole.h0 = ranks.gather_rows(&local.h0);
    whole.c0 = ranks.gather_rows(&local.c0);
    whole.mark_full();
}

/// The random stream of iteration `iteration`: a resumed run draws as an uninterrupted one.
fn iteration_rng(seed: u64, iteration: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ iteration as u64 ^ 0xd15)
}

fn save(
    path: &Path,
    trainer: &StudentTrainer,
    template: &StudentCheckpoint,
    env: &VecEnv,
    iteration: usize,
) -> anyhow::Result<()> {
    let state = StudentCheckpoint {
        iteration,
        curriculum: env.curriculum_state(),
        ..template.clone()
    };
    save_student_checkpoint(path, trainer, &state)
        .with_context(|| format!("writing the checkpoint {}", path.display()))
}

/// With `start_levels = "teacher"` on the teacher's own terrain, puts the envs at the levels
/// the teacher's envs had reached.
fn start_at_teacher_levels(
    cfg: &DistillConfig,
    teacher: &TrainingCheckpoint,
    env: &mut VecEnv,
) -> anyhow::Result<()> {
    let same_terrain = cfg
        .terrain_path()
        .is_none_or(|t| Some(t) == teacher.config.terrain_path());
    let Some(levels) = teacher.curriculum.as_ref() else {
        return Ok(());
    };
    if cfg.start_levels != StartLevels::Teacher || !same_terrain || env.curriculum_state().is_none()
    {
        return Ok(());
    }
    env.restore_curriculum(&levels.resized(env.total_envs()))
        .map_err(|reason| {
            anyhow::anyhow!("start_levels = \"teacher\": the teacher's levels: {reason}")
        })?;
    if cfg.random_initial_episode_progress {
        env.randomize_episode_progress();
    }
    Ok(())
}

/// Loads the student and its optimizer, puts the envs back at their levels; returns the
/// iteration.
fn resume(
    path: &Path,
    trainer: &mut StudentTrainer,
    env: &mut VecEnv,
    cfg: &DistillConfig,
    root: bool,
) -> anyhow::Result<usize> {
    let state = load_student_checkpoint(path, trainer)?;
    if let Some(levels) = &state.curriculum
        && env.curriculum_state().is_some()
    {
        env.restore_curriculum(levels).map_err(|reason| {
            anyhow::anyhow!(
                "checkpoint {}: metadata key `extra.curriculum`: {reason}",
                path.display()
            )
        })?;
        if cfg.random_initial_episode_progress {
            env.randomize_episode_progress();
        }
    }
    if root {
        eprintln!(
            "resuming {} at iteration {}",
            path.display(),
            state.iteration
        );
    }
    Ok(state.iteration)
}
