//! The PPO training loop: collect a rollout from the VecEnv, update, log, checkpoint.
//!
//! Each part lives in its own file: collection in [`super::rollout`], the update in
//! [`super::update`], the metrics row, progress and checkpoints in [`super::bookkeeping`].
//! A stage's own rewards, update and columns plug in through [`super::stage::Stage`].

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Context;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::TrainConfig;
use super::amp_stage::AmpStage;
use super::bookkeeping::{Bookkeeping, CheckpointWriter};
use super::checkpoint::{load_training_checkpoint, read_training_metadata};
use super::config::shipped_or_given;
use super::finish::FinishConfig;
use super::iteration_row::IterationRow;
use super::layout_check::{check_collider, check_layouts};
use super::level_columns::LevelColumns;
use super::metrics::{Continued, MetricsCsv};
use super::progress::Progress;
use super::ranks::Ranks;
use super::rollout::Rollout;
use super::run_state::RunState;
use super::stage::{PlainPpo, Stage};
use super::update::Learner;
use super::warm_start::warm_start;
use crate::atomic_write::remove_stale_temp_files;
use crate::config::Validate;
use crate::dist::{Comm, Solo};
use crate::env::VecEnv;
use crate::mj::TerrainCollider;
use crate::rl::{ActorCritic, Ppo};
use crate::robot::robot_config_path;

/// File names inside a run folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.safetensors";
pub const METRICS_FILE: &str = "metrics.csv";
pub const CONFIG_FILE: &str = "config.toml";

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainOutcome {
    /// Iterations completed in total (including those before a resume).
    pub iterations: usize,
    /// Policy steps collected in this invocation.
    pub policy_steps: u64,
    pub wall_seconds: f64,
    /// Stopped early by Ctrl-C (a checkpoint was written).
    pub interrupted: bool,
    pub checkpoint: PathBuf,
    /// Mean episode reward and length over the last iteration's finished episodes.
    pub last_mean_reward: f64,
    pub last_mean_episode_length: f64,
}

/// Options outside the config file.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Continue the run in this folder from its checkpoint.
    pub resume: bool,
    /// Show a progress bar (on a terminal) or a line every few iterations (elsewhere).
    pub progress: bool,
    /// With `resume`: the stage's own state (stage 2's discriminator, its normalizer and
    /// replay buffer) starts afresh instead of being read back, for a checkpoint kept without
    /// it (docs/learning.md, "A new discriminator").
    pub new_discriminator: bool,
}

/// Trains `cfg` into `out_dir` until `cfg.iterations` or until `stop` becomes true.
pub fn train(
    cfg: &TrainConfig,
    out_dir: &Path,
    opts: &RunOptions,
    stop: &AtomicBool,
) -> anyhow::Result<TrainOutcome> {
    train_as(Arc::new(Solo), cfg, out_dir, opts, stop)
}

/// [`train`] as one rank of the data-parallel run `comm` (docs/cluster.md): this rank steps
/// its share of the envs, the update runs on every rank's rollout with the gradient shards
/// split, and rank 0 writes the run folder. Any number of ranks gives the parameters of one
/// process, bit for bit.
pub fn train_as(
    comm: Arc<dyn Comm>,
    cfg: &TrainConfig,
    out_dir: &Path,
    opts: &RunOptions,
    stop: &AtomicBool,
) -> anyhow::Result<TrainOutcome> {
    // Configs loaded from files are checked at load; one built in code is checked here, before
    // the run folder exists.
    cfg.validate().context("the training config")?;
    if opts.new_discriminator && !opts.resume {
        anyhow::bail!("--new-discriminator continues a run: it needs --resume");
    }
    let start = if cfg.finish.is_set() && opts.resume {
        read_training_metadata(&out_dir.join(CHECKPOINT_FILE))?.iteration
    } else {
        0
    };
    let switch = cfg.finish.from_iteration;
    if !(cfg.finish.is_set() && start < switch && switch < cfg.iterations) {
        let finishing = cfg.finish.reached_at(start);
        let phase = Phase {
            terrain: cfg.terrain_at(start),
            end: cfg.iterations,
            config_file: cfg,
        };
        let cfg = if finishing {
            cfg.at_finish()
        } else {
            cfg.clone()
        };
        // A run stopped at the switch has trained no finishing iteration yet: the finish
        // starts here as it would have in the stopped run.
        let opts = RunOptions {
            new_discriminator: opts.new_discriminator
                || (finishing && start == switch && cfg.finish.new_discriminator),
            ..opts.clone()
        };
        return train_phase(comm, &cfg, &phase, out_dir, &opts, stop);
    }
    // The finish (docs/learning.md, "Finishing on another terrain"): up to `switch` on
    // `terrain`, then a resume of that checkpoint on `finish.terrain`, as two commands would.
    let main = Phase {
        terrain: &cfg.terrain,
        end: switch,
        config_file: cfg,
    };
    let first = train_phase(Arc::clone(&comm), cfg, &main, out_dir, opts, stop)?;
    if first.interrupted {
        return Ok(first);
    }
    if comm.rank() == 0 {
        eprintln!(
            "iteration {switch}: the run finishes on {} (finish.terrain)",
            cfg.finish.terrain
        );
    }
    let finish = Phase {
        terrain: &cfg.finish.terrain,
        end: cfg.iterations,
        config_file: cfg,
    };
    let resume = RunOptions {
        resume: true,
        new_discriminator: cfg.finish.new_discriminator,
        ..opts.clone()
    };
    let second = train_phase(comm, &cfg.at_finish(), &finish, out_dir, &resume, stop)?;
    Ok(TrainOutcome {
        policy_steps: first.policy_steps + second.policy_steps,
        wall_seconds: first.wall_seconds + second.wall_seconds,
        ..second
    })
}

/// The part of a run on one terrain preset: iterations up to `end` on `terrain`.
struct Phase<'a> {
    terrain: &'a str,
    end: usize,
    /// The run's config as given, written to the run folder (the phase may train with
    /// [`TrainConfig::at_finish`] of it).
    config_file: &'a TrainConfig,
}

/// One [`Phase`] trained with `cfg`.
fn train_phase(
    comm: Arc<dyn Comm>,
    cfg: &TrainConfig,
    phase: &Phase,
    out_dir: &Path,
    opts: &RunOptions,
    stop: &AtomicBool,
) -> anyhow::Result<TrainOutcome> {
    let ranks = Ranks::new(comm, cfg.env.num_envs, split_unit(cfg));
    check_split(cfg, &ranks)?;
    if ranks.is_root() {
        std::fs::create_dir_all(out_dir)
            .with_context(|| format!("cannot create the run folder {}", out_dir.display()))?;
    }
    let threads = cfg.threads;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker threads")?;
    pool.install(|| {
        let env = build_env(cfg, phase.terrain, ranks.shard())?;
        if cfg.experience.is_empty() {
            run(cfg, phase, out_dir, opts, stop, env, &ranks, &mut PlainPpo)
        } else {
            let mut stage = AmpStage::new(cfg, &env)?.with_ranks(&ranks);
            run(cfg, phase, out_dir, opts, stop, env, &ranks, &mut stage)
        }
    })
}

/// The envs a data-parallel run hands out together: whole forward tiles of the policy
/// (`ppo.tile`) and of the discriminator's scoring (`amp.tile`), so every rank runs the
/// networks on exactly the tiles one process would (docs/cluster.md).
fn split_unit(cfg: &TrainConfig) -> usize {
    let gcd = |mut a: usize, mut b: usize| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    };
    let (p, a) = (cfg.ppo.tile, cfg.amp.tile);
    if cfg.experience.is_empty() {
        p
    } else {
        p / gcd(p, a) * a
    }
}

/// Refuses a split the run cannot make: every rank needs envs and gradient shards.
fn check_split(cfg: &TrainConfig, ranks: &Ranks) -> anyhow::Result<()> {
    let k = ranks.comm.size();
    if k == 1 {
        return Ok(());
    }
    let mut short = Vec::new();
    let unit = ranks.unit;
    if cfg.env.num_envs.div_ceil(unit) < k {
        short.push(format!(
            "tiles of {unit} envs (env.num_envs = {} in tiles of ppo.tile{})",
            cfg.env.num_envs,
            if cfg.experience.is_empty() {
                ""
            } else {
                " and amp.tile"
            }
        ));
    }
    if cfg.ppo.grad_shards < k {
        short.push(format!("ppo.grad_shards = {}", cfg.ppo.grad_shards));
    }
    if !cfg.experience.is_empty() && cfg.amp.grad_shards < k {
        short.push(format!("amp.grad_shards = {}", cfg.amp.grad_shards));
    }
    if short.is_empty() {
        return Ok(());
    }
    anyhow::bail!(
        "{k} ranks need at least {k} of each of: {} (each rank takes a share of them); raise \
         them with --set or run fewer ranks",
        short.join(", ")
    )
}

/// The random stream of iteration `iteration` (0-based): a resumed run samples exactly as an
/// uninterrupted one.
fn iteration_rng(seed: u64, iteration: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ iteration as u64)
}

/// The loop of every stage: collect, update (PPO, then the stage's), bookkeeping.
#[allow(clippy::too_many_arguments)]
fn run(
    cfg: &TrainConfig,
    phase: &Phase,
    out_dir: &Path,
    opts: &RunOptions,
    stop: &AtomicBool,
    mut env: VecEnv,
    ranks: &Ranks,
    stage: &mut impl Stage,
) -> anyhow::Result<TrainOutcome> {
    let mut ac = ActorCritic::new(
        &cfg.policy,
        env.actor_layout.size,
        Some(env.critic_layout.size),
        env.num_actions(),
    );
    let mut ppo = Ppo::new(cfg.ppo.clone(), &ac);
    if !ranks.is_solo() {
        ppo.set_comm(Arc::clone(&ranks.comm));
    }
    let checkpoints = CheckpointWriter::new(out_dir.join(CHECKPOINT_FILE), &env, cfg);
    let start_iteration = if opts.resume {
        let iteration = resume_from_checkpoint(
            cfg,
            phase.terrain,
            out_dir,
            &checkpoints.path,
            ranks,
            &mut env,
            &mut ac,
            &mut ppo,
        )?;
        if opts.new_discriminator {
            stage.restart(&env)?;
            if ranks.is_root() {
                eprintln!(
                    "the discriminator, its normalizer and its replay buffer start afresh \
                     (--new-discriminator)"
                );
            }
        } else {
            stage.resume(out_dir, iteration, &env)?;
        }
        iteration
    } else {
        if let Some(source) = cfg.init_from_path() {
            let copied = warm_start(&source, &env, &mut ac)?;
            if ranks.is_root() {
                eprintln!("{copied}");
            }
        }
        0
    };
    let mut books = if ranks.is_root() {
        write_config(phase.config_file, out_dir)?;
        let names = env.reward_term_names();
        let logged: Vec<_> = env
            .logged_reward_terms()
            .iter()
            .map(|&k| names[k])
            .collect();
        let mut columns = IterationRow::columns(&logged).context("metrics columns")?;
        columns.extend(LevelColumns::of(&env).names);
        columns.extend(stage.column_names());
        let metrics = open_metrics(
            out_dir,
            columns,
            env.terrain_collider(),
            opts.resume.then_some(start_iteration),
        )?;
        let progress = Progress::new(opts.progress, cfg.iterations, start_iteration);
        Some(Bookkeeping::new(metrics, checkpoints, progress, &env, cfg))
    } else {
        None
    };
    let (steps, tile) = (cfg.ppo.num_steps_per_env, cfg.ppo.tile);
    let mut rollout = Rollout::new(&env, steps, tile);
    let mut learner = Learner::new(&env, ranks.clone(), steps, tile);

    let mut state = RunState::new(start_iteration);
    while state.iteration < phase.end {
        if ranks.any_stop(stop.load(Ordering::Relaxed)) {
            state.interrupted = true;
            break;
        }
        let mut rng = iteration_rng(cfg.seed, state.iteration);
        let collected = rollout
            .collect(&mut env, &ac, stage, ranks, &mut rng, stop)
            .context("rollout storage")?;
        let Some(mut collected) = collected else {
            // Interrupted mid-rollout: the partial rollout is dropped, the state is the last
            // iteration's.
            state.interrupted = true;
            break;
        };
        let learned = learner
            .update(&env, &mut ac, &mut ppo, &mut rollout.storage, &mut rng)
            .context("computing returns")?;
        let stage_started = std::time::Instant::now();
        let stage_columns = stage.after_update(&env, &ac, &ppo, &mut rng)?;
        let stage_seconds = stage_started.elapsed().as_secs_f64();
        state.iteration += 1;
        if !ranks.is_solo() {
            ranks.share_curriculum(&mut env)?;
            collected.finished = ranks.sum_tally(&collected.finished);
            collected.step_reward_sum = ranks.sum(&[collected.step_reward_sum])[0];
        }
        match &mut books {
            Some(books) => {
                let row = books.row(&state, &collected, &learned, stage_seconds);
                books.record(&mut state, &row, &stage_columns, (&env, &ac, &ppo, stage))?;
            }
            None => {
                let per_iteration = cfg.ppo.num_steps_per_env * ranks.total_envs;
                state.policy_steps += per_iteration as u64;
                let finished = &collected.finished;
                state.last_mean_reward = finished.per_episode(finished.reward);
                state.last_mean_episode_length = finished.per_episode(finished.length);
            }
        }
    }
    let checkpoint = out_dir.join(CHECKPOINT_FILE);
    if let Some(books) = &mut books {
        books.progress.finish();
        books
            .checkpoints
            .save(&env, &ac, &ppo, &*stage, state.iteration)?;
    }
    Ok(TrainOutcome {
        iterations: state.iteration,
        policy_steps: state.policy_steps,
        wall_seconds: state.started.elapsed().as_secs_f64(),
        interrupted: state.interrupted,
        checkpoint,
        last_mean_reward: state.last_mean_reward,
        last_mean_episode_length: state.last_mean_episode_length,
    })
}

fn build_env(
    cfg: &TrainConfig,
    terrain: &str,
    shard: std::ops::Range<usize>,
) -> anyhow::Result<VecEnv> {
    let robot_path = robot_config_path(&cfg.robot);
    let terrain = shipped_or_given(terrain);
    let mut env = VecEnv::new_shard(
        &robot_path,
        terrain.as_deref(),
        cfg.env.clone(),
        cfg.threads,
        shard,
    )
    .with_context(|| format!("building the environment for {}", robot_path.display()))?;
    if cfg.random_initial_episode_progress {
        env.randomize_episode_progress();
    }
    Ok(env)
}

/// Clears what a killed run left in `out_dir`, checks that the checkpoint fits this env and
/// loads it into `ac` and `ppo`, puts the envs back at their curriculum levels; returns its
/// iteration.
#[allow(clippy::too_many_arguments)]
fn resume_from_checkpoint(
    cfg: &TrainConfig,
    terrain: &str,
    out_dir: &Path,
    checkpoint: &Path,
    ranks: &Ranks,
    env: &mut VecEnv,
    ac: &mut ActorCritic,
    ppo: &mut Ppo,
) -> anyhow::Result<usize> {
    let root = ranks.is_root();
    if root {
        let stale = remove_stale_temp_files(out_dir)
            .with_context(|| format!("clearing temporary files in {}", out_dir.display()))?;
        for path in stale {
            eprintln!("removed the stale temporary file {}", path.display());
        }
    }
    let saved = read_training_metadata(checkpoint)?;
    check_layouts(checkpoint, &saved, &env.actor_layout, &env.critic_layout)?;
    check_collider(checkpoint, &saved, env.terrain_collider())?;
    let state = load_training_checkpoint(checkpoint, ac, ppo)?;
    let previous = previous_terrain(out_dir, state.iteration);
    match (&state.curriculum, env.curriculum_state()) {
        (Some(_), Some(_)) if previous.as_ref().is_some_and(|p| p != terrain) => {
            if !root {
                return Ok(state.iteration);
            }
            // Another preset's levels name other tiles (docs/learning.md, "Continuing on
            // another terrain").
            eprintln!(
                "terrain changed from `{}` to `{}`: the curriculum levels start again from the \
                 new preset's initial levels",
                previous.unwrap_or_default(),
                terrain
            );
        }
        (Some(levels), Some(_)) => {
            env.restore_curriculum(levels).map_err(|reason| {
                anyhow::anyhow!(
                    "checkpoint {}: metadata key `extra.curriculum`: {reason}",
                    checkpoint.display()
                )
            })?;
            if cfg.random_initial_episode_progress {
                env.randomize_episode_progress();
            }
        }
        (None, Some(_)) if root => eprintln!(
            "{}: records no curriculum levels; the envs start again from the preset's initial levels",
            checkpoint.display()
        ),
        _ => {}
    }
    if root {
        eprintln!(
            "resuming {} at iteration {}",
            checkpoint.display(),
            state.iteration
        );
    }
    Ok(state.iteration)
}

/// `metrics.csv` with `columns`: fresh, or on resume cut back to `resume_after`.
fn open_metrics(
    out_dir: &Path,
    columns: Vec<String>,
    collider: TerrainCollider,
    resume_after: Option<usize>,
) -> anyhow::Result<MetricsCsv> {
    let path = out_dir.join(METRICS_FILE);
    let Some(iteration) = resume_after else {
        return MetricsCsv::create(&path, columns, collider).context("starting metrics.csv");
    };
    let (metrics, continued) = MetricsCsv::resume_after(&path, columns, collider, iteration)
        .context("continuing metrics.csv")?;
    match continued {
        Continued::Kept { dropped: 0, .. } => {}
        Continued::Kept { rows, dropped } => eprintln!(
            "{}: kept {rows} rows up to iteration {iteration}, dropped {dropped} written after the checkpoint",
            path.display()
        ),
        Continued::Restarted => eprintln!(
            "{}: no rows with this run's columns; starting it afresh",
            path.display()
        ),
    }
    Ok(metrics)
}

/// The terrain preset the checkpoint of iteration `iteration` of the run in `out_dir` trained
/// its last iteration on, by the config the run last wrote, if it can be read.
fn previous_terrain(out_dir: &Path, iteration: usize) -> Option<String> {
    let text = std::fs::read_to_string(out_dir.join(CONFIG_FILE)).ok()?;
    let table: toml::Table = text.parse().ok()?;
    let terrain = table.get("terrain")?.as_str()?;
    let finish: Option<FinishConfig> = table.get("finish").and_then(|f| f.clone().try_into().ok());
    let last = iteration.saturating_sub(1);
    Some(
        finish
            .unwrap_or_default()
            .terrain_at(terrain, last)
            .to_owned(),
    )
}

/// Writes a run's resolved config to `out_dir/config.toml`, atomically.
pub(super) fn write_config<C: serde::Serialize>(cfg: &C, out_dir: &Path) -> anyhow::Result<()> {
    let path = out_dir.join(CONFIG_FILE);
    let text = toml::to_string_pretty(cfg).context("serializing the config")?;
    crate::atomic_write::write_atomic(&path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}
