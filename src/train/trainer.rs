//! The PPO training loop: collect a rollout from the VecEnv, update, log, checkpoint.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::checkpoint::{TrainingCheckpoint, load_training_checkpoint, save_training_checkpoint};
use super::{MetricsCsv, TrainConfig};
use crate::env::{EpisodeEnd, VecEnv};
use crate::rl::{ActWorkspace, ActorCritic, PolicyOutput, Ppo, RolloutStorage, StepRecord};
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
}

/// Trains `cfg` into `out_dir` until `cfg.iterations` or until `stop` becomes true.
pub fn train(
    cfg: &TrainConfig,
    out_dir: &Path,
    opts: &RunOptions,
    stop: &AtomicBool,
) -> anyhow::Result<TrainOutcome> {
    std::fs::create_dir_all(out_dir)
        .with_context(|| format!("cannot create the run folder {}", out_dir.display()))?;
    let threads = cfg.threads;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker threads")?;
    pool.install(|| run(cfg, out_dir, opts, stop))
}

fn run(
    cfg: &TrainConfig,
    out_dir: &Path,
    opts: &RunOptions,
    stop: &AtomicBool,
) -> anyhow::Result<TrainOutcome> {
    let robot_path = robot_config_path(&cfg.robot);
    let terrain = cfg.terrain_path();
    let mut env = VecEnv::new(
        &robot_path,
        terrain.as_deref(),
        cfg.env.clone(),
        cfg.threads,
    )
    .with_context(|| format!("building the environment for {}", robot_path.display()))?;
    if cfg.random_initial_episode_progress {
        env.randomize_episode_progress();
    }
    let (obs_dim, critic_dim, act_dim) = (
        env.actor_layout.size,
        env.critic_layout.size,
        env.num_actions(),
    );
    let mut ac = ActorCritic::new(&cfg.policy, obs_dim, Some(critic_dim), act_dim);
    let mut ppo = Ppo::new(cfg.ppo.clone(), &ac);
    let checkpoint_path = out_dir.join(CHECKPOINT_FILE);
    let mut start_iteration = 0;
    if opts.resume {
        let state = load_training_checkpoint(&checkpoint_path, &mut ac, &mut ppo)?;
        anyhow::ensure!(
            state.observation_layout == serde_json::to_value(&env.actor_layout)?,
            "{}: the checkpoint's observation layout differs from this config's",
            checkpoint_path.display()
        );
        start_iteration = state.iteration;
        eprintln!(
            "resuming {} at iteration {start_iteration}",
            checkpoint_path.display()
        );
    }
    write_config(cfg, out_dir)?;

    let n = env.num_envs();
    let steps = cfg.ppo.num_steps_per_env;
    let mut storage = RolloutStorage::new(steps, n, obs_dim, Some(critic_dim), act_dim);
    let mut ws = ActWorkspace::default();
    let mut out = PolicyOutput::default();
    let mut obs_t = vec![0.0f32; n * obs_dim];
    let mut critic_t = vec![0.0f32; n * critic_dim];
    let mut last_values = vec![0.0f32; n];
    let mut last_mu = vec![0.0f32; n * act_dim];

    let term_names = env.reward_term_names();
    let mut columns: Vec<String> = [
        "iteration",
        "policy_steps",
        "steps_per_s",
        "collect_s",
        "learn_s",
        "mean_step_reward",
        "mean_episode_reward",
        "mean_episode_length",
        "episodes",
        "terminations",
        "timeouts",
        "physics_blowups",
        "value_loss",
        "surrogate_loss",
        "entropy",
        "kl",
        "clip_fraction",
        "grad_norm",
        "learning_rate",
        "action_std",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    columns.extend(term_names.iter().map(|t| format!("reward/{t}")));
    let mut metrics = MetricsCsv::open(&out_dir.join(METRICS_FILE), columns, opts.resume)
        .with_context(|| format!("cannot write {}", out_dir.join(METRICS_FILE).display()))?;

    let bar = progress_bar(opts.progress, cfg.iterations, start_iteration);
    let started = Instant::now();
    let mut total_steps = 0u64;
    let mut outcome_reward = f64::NAN;
    let mut outcome_length = f64::NAN;
    let mut iteration = start_iteration;
    let mut interrupted = false;
    while iteration < cfg.iterations {
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        // One stream per iteration: a resumed run samples exactly as an uninterrupted one.
        let mut rng = ChaCha8Rng::seed_from_u64(
            cfg.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ iteration as u64,
        );

        // Collect.
        let t0 = Instant::now();
        let mut reward_sum = 0.0f64;
        let (mut episodes, mut ep_reward, mut ep_length) = (0usize, 0.0f64, 0.0f64);
        let mut term_sums = vec![0.0f64; term_names.len()];
        let (mut terminations, mut timeouts, mut blowups) = (0usize, 0usize, 0usize);
        for _ in 0..steps {
            obs_t.copy_from_slice(&env.buffers.actor_obs);
            critic_t.copy_from_slice(&env.buffers.critic_obs);
            ac.act(&obs_t, Some(&critic_t), &mut rng, &mut ws, &mut out);
            env.step(&out.actions);
            storage
                .add_step(StepRecord {
                    obs: &obs_t,
                    critic_obs: Some(&critic_t),
                    actions: &out.actions,
                    log_probs: &out.log_probs,
                    values: &out.values,
                    mu: &out.mu,
                    log_std: &out.log_std,
                    rewards: &env.buffers.rewards,
                    dones: &env.buffers.dones,
                    timeouts: &env.buffers.timeouts,
                })
                .context("rollout storage")?;
            reward_sum += env.buffers.rewards.iter().map(|r| *r as f64).sum::<f64>();
            for f in &env.finished {
                episodes += 1;
                ep_reward += f.reward;
                ep_length += f.length as f64;
                for (s, t) in term_sums.iter_mut().zip(&f.terms) {
                    *s += t;
                }
                match f.end {
                    EpisodeEnd::Terminated => terminations += 1,
                    EpisodeEnd::Timeout => timeouts += 1,
                    EpisodeEnd::PhysicsBlowUp => blowups += 1,
                }
            }
            if stop.load(Ordering::Relaxed) {
                break;
            }
        }
        if storage.filled() < steps {
            // Interrupted mid-rollout: drop the partial rollout, keep the last checkpoint state.
            interrupted = true;
            storage.clear();
            break;
        }
        let collect_s = t0.elapsed().as_secs_f64();

        // Learn.
        let t1 = Instant::now();
        ac.evaluate(
            &env.buffers.actor_obs,
            Some(&env.buffers.critic_obs),
            &mut ws,
            &mut last_mu,
            &mut last_values,
        );
        storage
            .compute_returns(
                &last_values,
                cfg.ppo.gamma,
                cfg.ppo.lam,
                cfg.ppo.normalize_advantage,
            )
            .context("computing returns")?;
        let stats = ppo.update(&mut ac, &storage, &mut rng);
        storage.clear();
        let learn_s = t1.elapsed().as_secs_f64();
        iteration += 1;

        let collected = (steps * n) as u64;
        total_steps += collected;
        let per_episode = |x: f64| {
            if episodes > 0 {
                x / episodes as f64
            } else {
                f64::NAN
            }
        };
        outcome_reward = per_episode(ep_reward);
        outcome_length = per_episode(ep_length);
        let action_std = out.log_std.iter().map(|l| (*l as f64).exp()).sum::<f64>()
            / out.log_std.len().max(1) as f64;
        let steps_per_s = collected as f64 / (collect_s + learn_s);
        let mut row = vec![
            iteration as f64,
            (iteration * steps * n) as f64,
            steps_per_s,
            collect_s,
            learn_s,
            reward_sum / collected as f64,
            outcome_reward,
            outcome_length,
            episodes as f64,
            terminations as f64,
            timeouts as f64,
            blowups as f64,
            stats.value_loss,
            stats.surrogate_loss,
            stats.entropy,
            stats.kl,
            stats.clip_fraction,
            stats.grad_norm,
            stats.learning_rate as f64,
            action_std,
        ];
        row.extend(term_sums.iter().map(|s| per_episode(*s)));
        metrics.row(&row).context("writing metrics.csv")?;

        let msg = format!(
            "{steps_per_s:.0} steps/s | reward {:.3} | episode {:.0} steps | std {action_std:.2}",
            outcome_reward, outcome_length
        );
        match &bar {
            Some(bar) => {
                bar.set_position(iteration as u64);
                bar.set_message(msg);
            }
            None if opts.progress && (iteration % 10 == 0 || iteration == cfg.iterations) => {
                let eta = started.elapsed().as_secs_f64() / (iteration - start_iteration) as f64
                    * (cfg.iterations - iteration) as f64;
                eprintln!(
                    "iteration {iteration}/{} | {msg} | eta {eta:.0} s",
                    cfg.iterations
                );
            }
            None => {}
        }

        if cfg.checkpoint_every > 0 && iteration % cfg.checkpoint_every == 0 {
            save(&checkpoint_path, &env, &ac, &ppo, cfg, iteration)?;
        }
    }
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    save(&checkpoint_path, &env, &ac, &ppo, cfg, iteration)?;
    Ok(TrainOutcome {
        iterations: iteration,
        policy_steps: total_steps,
        wall_seconds: started.elapsed().as_secs_f64(),
        interrupted,
        checkpoint: checkpoint_path,
        last_mean_reward: outcome_reward,
        last_mean_episode_length: outcome_length,
    })
}

fn save(
    path: &Path,
    env: &VecEnv,
    ac: &ActorCritic,
    ppo: &Ppo,
    cfg: &TrainConfig,
    iteration: usize,
) -> anyhow::Result<()> {
    let state = TrainingCheckpoint {
        iteration,
        robot: env.robot().config.name.clone(),
        observation_layout: serde_json::to_value(&env.actor_layout)?,
        critic_layout: serde_json::to_value(&env.critic_layout)?,
        config: serde_json::to_value(cfg)?,
    };
    save_training_checkpoint(path, ac, ppo, &state)
        .with_context(|| format!("writing the checkpoint {}", path.display()))
}

fn write_config(cfg: &TrainConfig, out_dir: &Path) -> anyhow::Result<()> {
    let path = out_dir.join(CONFIG_FILE);
    let text = toml::to_string_pretty(cfg).context("serializing the config")?;
    crate::atomic_write::write_atomic(&path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

fn progress_bar(enabled: bool, total: usize, start: usize) -> Option<ProgressBar> {
    if !enabled || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] it {pos}/{len} eta {eta} | {msg}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_position(start as u64);
    Some(bar)
}
