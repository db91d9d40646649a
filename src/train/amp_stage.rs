//! Stage 2's discriminator in the PPO loop (docs/learning.md, "Stage 2"):
//!
//! ```text
//! each env step:      d = D(norm(s_t), norm(s_t+1)) on the step's transitions
//!                     r += style_scale x dt x max(0, 1 - 0.25 (d - 1)^2)
//!                     (s_t, s_t+1) into the replay buffer
//! after PPO's update: `updates_per_iteration` discriminator minibatches of `batch_size`
//!                     replay and `batch_size` expert transitions
//! ```
//!
//! s_t+1 of an env that reset is its terminal state (captured before the reset); s_t of the
//! next transition is the state after the reset.

use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::TrainConfig;
use super::ranks::Ranks;
use super::stage::Stage;
use crate::checkpoint::{self, CheckpointMeta};
use crate::env::VecEnv;
use crate::log::read_experience;
use crate::nn::ParamStore;
use crate::rl::amp::{Amp, AmpConfig, ExpertDataset, ReplayBuffer};
use crate::rl::{ActorCritic, Ppo};

/// File name of the discriminator's state inside a run folder.
pub const AMP_STATE_FILE: &str = "amp_state.safetensors";
/// Kind tag of that file.
pub const AMP_STATE_KIND: &str = "amp_state";
/// Normalizer name of the AMP-state statistics in that file.
const AMP_NORMALIZER: &str = "amp_state";
/// Iterations in a row with a saturated discriminator before a warning.
pub const SATURATION_ITERATIONS: usize = 20;
/// Mean scores beyond which the discriminator tells expert from policy perfectly.
const SATURATED_EXPERT: f64 = 0.95;
const SATURATED_POLICY: f64 = -0.95;

/// Stage 2's columns of `metrics.csv`.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct AmpColumns {
    /// Mean style reward max(0, 1 - 0.25 (d - 1)^2) per env step of the rollout (before its
    /// scale and dt).
    #[serde(rename = "amp/style_reward")]
    pub style_reward: f64,
    /// Mean discriminator score on expert transitions during the update (target +1).
    #[serde(rename = "amp/expert_score")]
    pub expert_score: f64,
    /// Mean discriminator score on policy transitions during the update (target -1).
    #[serde(rename = "amp/policy_score")]
    pub policy_score: f64,
    /// Mean LSGAN loss E_D[(D - 1)^2] + E_pi[(D + 1)^2].
    #[serde(rename = "amp/loss")]
    pub loss: f64,
    /// Mean E_D ||grad_x D||^2 (before alpha / 2).
    #[serde(rename = "amp/grad_penalty")]
    pub grad_penalty: f64,
    /// Seconds of the discriminator update.
    #[serde(rename = "amp/update_s")]
    pub update_s: f64,
    /// Seconds spent scoring transitions during collection (part of `collect_s`).
    #[serde(rename = "amp/score_s")]
    pub score_s: f64,
    /// The discriminator's learning rate in this update.
    #[serde(rename = "amp/learning_rate")]
    pub learning_rate: f64,
}

impl AmpColumns {
    /// The column names, in order.
    pub fn names() -> Vec<String> {
        super::to_record(&AmpColumns::default())
            .expect("flat struct of numbers")
            .names
    }
}

/// The discriminator, its data and the style reward, between iterations.
pub struct AmpStage {
    amp: Amp,
    expert: ExpertDataset,
    replay: ReplayBuffer,
    /// style scale x policy dt.
    style_scale: f32,
    /// s_t of the next transition, `[envs, state_dim]`.
    state: Vec<f32>,
    /// Style rewards of the last step, `[envs]`.
    style: Vec<f32>,
    style_sum: f64,
    style_count: usize,
    score_seconds: f64,
    saturation: SaturationWatch,
    warning: Option<String>,
    /// A data-parallel run's ranks; their transitions reach the replay buffer together.
    ranks: Option<Ranks>,
    /// This rank's (s_t, s_t+1) of the rollout so far, `[steps, envs, state_dim]` each.
    pending_states: Vec<f32>,
    pending_next: Vec<f32>,
}

/// Counts iterations in a row with a saturated discriminator; one warning per streak.
#[derive(Debug, Clone, Copy, Default)]
struct SaturationWatch {
    streak: usize,
    warned: bool,
}

impl SaturationWatch {
    /// Takes one update's mean scores; the warning when the streak reaches its length.
    fn observe(&mut self, expert: f64, policy: f64) -> Option<String> {
        if !(expert > SATURATED_EXPERT && policy < SATURATED_POLICY) {
            *self = SaturationWatch::default();
            return None;
        }
        self.streak += 1;
        if self.streak < SATURATION_ITERATIONS || self.warned {
            return None;
        }
        self.warned = true;
        Some(format!(
            "warning: the discriminator has saturated for {} iterations (expert score above \
             {SATURATED_EXPERT}, policy score below {SATURATED_POLICY}): the style reward is \
             near 0 everywhere and no longer guides the policy. Try a larger \
             amp.gradient_penalty_coef, fewer amp.updates_per_iteration or a smaller \
             amp.learning_rate (docs/learning.md, \"AMP schedule\").",
            self.streak
        ))
    }
}

impl AmpStage {
    /// The discriminator of `cfg` for the envs of `env`, on the experience `cfg.experience`.
    pub fn new(cfg: &TrainConfig, env: &VecEnv) -> anyhow::Result<AmpStage> {
        let path = cfg
            .experience_path()
            .context("stage 2 needs an experience dataset (config key `experience`)")?;
        let expert = load_expert(&path, env)?;
        let amp_cfg = AmpConfig {
            state_dim: env.amp_layout.size,
            ..cfg.amp.clone()
        };
        let replay = ReplayBuffer::new(amp_cfg.state_dim, amp_cfg.replay_capacity);
        Ok(AmpStage {
            amp: Amp::new(amp_cfg),
            expert,
            replay,
            style_scale: env.style_reward_scale() as f32,
            state: env.buffers.amp_obs.clone(),
            style: vec![0.0; env.num_envs()],
            style_sum: 0.0,
            style_count: 0,
            score_seconds: 0.0,
            saturation: SaturationWatch::default(),
            warning: None,
            ranks: None,
            pending_states: Vec::new(),
            pending_next: Vec::new(),
        })
    }

    /// Runs as one rank of `ranks` (docs/cluster.md): the discriminator's gradient shards are
    /// split over the ranks, and every rank's transitions enter the replay buffer in the order
    /// one process would insert them.
    pub fn with_ranks(mut self, ranks: &Ranks) -> AmpStage {
        if !ranks.is_solo() {
            self.amp.set_comm(std::sync::Arc::clone(&ranks.comm));
            self.ranks = Some(ranks.clone());
        }
        self
    }

    /// Inserts every rank's transitions of the rollout, step by step, into the replay
    /// buffer; returns the whole run's style-reward sum and count.
    fn insert_gathered(&mut self, ranks: &Ranks) -> (f64, usize) {
        let d = self.replay.state_dim();
        let n = ranks.total_envs;
        let steps = self.pending_states.len() / (d * self.style.len()).max(1);
        let mut states = vec![0.0; steps * n * d];
        let mut next = vec![0.0; steps * n * d];
        ranks.gather_steps_into(&self.pending_states, &mut states, steps, d);
        ranks.gather_steps_into(&self.pending_next, &mut next, steps, d);
        for t in 0..steps {
            let rows = t * n * d..(t + 1) * n * d;
            self.replay.insert(&states[rows.clone()], &next[rows]);
        }
        self.pending_states.clear();
        self.pending_next.clear();
        let sums = ranks.sum(&[self.style_sum, self.style_count as f64]);
        (sums[0], sums[1] as usize)
    }
}

/// Reads the experience at `path` and checks it against the env: same robot, same AMP layout,
/// same policy step.
pub fn load_expert(path: &Path, env: &VecEnv) -> anyhow::Result<ExpertDataset> {
    let exp = read_experience(path).context("reading the experience dataset")?;
    let robot = &env.robot().config.name;
    if &exp.meta.robot != robot {
        anyhow::bail!(
            "experience {}: recorded from robot `{}`, this run trains `{robot}`",
            path.display(),
            exp.meta.robot
        );
    }
    let env_slots = env.amp_layout.slot_names();
    if let Some(reason) = exp.layout_mismatch(&env_slots) {
        anyhow::bail!(
            "experience {}: its AMP layout differs from this env's: {reason}\n  dataset: [{}]\n  env:     [{}]",
            path.display(),
            exp.meta.layout.join(", "),
            env_slots.join(", ")
        );
    }
    let dt = env.policy_dt();
    if (exp.meta.dt - dt).abs() > 1e-9 {
        anyhow::bail!(
            "experience {}: recorded at a policy step of {} s, this run steps {dt} s (its \
             transitions would mean other velocities)",
            path.display(),
            exp.meta.dt
        );
    }
    ExpertDataset::new(exp.dim(), &[exp.states()])
        .with_context(|| format!("experience {}", path.display()))
}

impl Stage for AmpStage {
    type Columns = AmpColumns;

    fn column_names(&self) -> Vec<String> {
        AmpColumns::names()
    }

    fn shape_rewards(&mut self, env: &VecEnv, rewards: &mut [f32]) {
        let started = Instant::now();
        let next = &env.buffers.terminal_amp_obs;
        self.amp.style_rewards(&self.state, next, &mut self.style);
        for (r, s) in rewards.iter_mut().zip(&self.style) {
            *r += self.style_scale * s;
        }
        self.style_sum += self.style.iter().map(|&s| s as f64).sum::<f64>();
        self.style_count += self.style.len();
        if self.ranks.is_some() {
            self.pending_states.extend_from_slice(&self.state);
            self.pending_next.extend_from_slice(next);
        } else {
            self.replay.insert(&self.state, next);
        }
        self.state.copy_from_slice(&env.buffers.amp_obs);
        self.score_seconds += started.elapsed().as_secs_f64();
    }

    fn after_update(
        &mut self,
        _env: &VecEnv,
        _ac: &ActorCritic,
        ppo: &Ppo,
        rng: &mut ChaCha8Rng,
    ) -> anyhow::Result<AmpColumns> {
        let cfg = &self.amp.cfg;
        let lr = if cfg.learning_rate > 0.0 {
            cfg.learning_rate
        } else {
            ppo.learning_rate
        };
        let (updates, batch) = (cfg.updates_per_iteration, cfg.batch_size);
        let started = Instant::now();
        if let Some(ranks) = self.ranks.take() {
            (self.style_sum, self.style_count) = self.insert_gathered(&ranks);
            self.ranks = Some(ranks);
        }
        let stats = self
            .amp
            .update(&self.replay, &self.expert, updates, batch, lr, rng);
        let columns = AmpColumns {
            style_reward: self.style_sum / self.style_count.max(1) as f64,
            expert_score: stats.expert_d,
            policy_score: stats.policy_d,
            loss: stats.expert_loss + stats.policy_loss,
            grad_penalty: stats.grad_penalty,
            update_s: started.elapsed().as_secs_f64(),
            score_s: self.score_seconds,
            learning_rate: lr as f64,
        };
        (self.style_sum, self.style_count, self.score_seconds) = (0.0, 0, 0.0);
        self.warning = self.saturation.observe(stats.expert_d, stats.policy_d);
        Ok(columns)
    }

    fn warning(&mut self) -> Option<String> {
        self.warning.take()
    }

    fn save(&self, dir: &Path, iteration: usize) -> anyhow::Result<()> {
        let path = dir.join(AMP_STATE_FILE);
        save_amp_state(&path, &self.amp, &self.replay, iteration)
            .with_context(|| format!("writing {}", path.display()))
    }

    fn restart(&mut self, env: &VecEnv) -> anyhow::Result<()> {
        // The discriminator as `new` built it; the transition chain starts at the reset envs.
        self.state.copy_from_slice(&env.buffers.amp_obs);
        Ok(())
    }

    fn resume(&mut self, dir: &Path, iteration: usize, env: &VecEnv) -> anyhow::Result<()> {
        // The envs were reset: the transition chain starts again from their new states.
        self.state.copy_from_slice(&env.buffers.amp_obs);
        let path = dir.join(AMP_STATE_FILE);
        if !path.exists() {
            anyhow::bail!(
                "{}: not found, so the run's discriminator cannot be continued (a shipped policy \
                 folder keeps none); continue with --new-discriminator to start the \
                 discriminator, its normalizer and its replay buffer afresh",
                path.display()
            );
        }
        let saved = load_amp_state(&path, &mut self.amp, &mut self.replay)?;
        if saved != iteration {
            anyhow::bail!(
                "{}: holds the discriminator of iteration {saved}, the checkpoint is of \
                 iteration {iteration} (the run was stopped while writing them); continue from \
                 a copy of the run with matching files",
                path.display()
            );
        }
        Ok(())
    }
}

/// Metadata key `extra` of the AMP state file.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct AmpExtra {
    iteration: usize,
    state_dim: usize,
    adam_steps: u64,
    replay_transitions: usize,
    replay_next_slot: usize,
}

const DISC: &str = "discriminator.";
const DISC_M: &str = "discriminator_optimizer.exp_avg.";
const DISC_V: &str = "discriminator_optimizer.exp_avg_sq.";
const REPLAY: &str = "replay.";

fn filled(like: &ParamStore, values: &[f32]) -> ParamStore {
    let mut store = like.clone();
    store.values_mut().copy_from_slice(values);
    store
}

/// The replay buffer's stored transitions as two `[n, state_dim]` tensors.
fn replay_store(state_dim: usize, transitions: usize) -> ParamStore {
    let mut store = ParamStore::new();
    // A tensor needs at least one row; an empty buffer stores one zero row and says 0.
    let rows = transitions.max(1);
    store.alloc("states", &[rows, state_dim]);
    store.alloc("next_states", &[rows, state_dim]);
    store
}

fn save_amp_state(
    path: &Path,
    amp: &Amp,
    replay: &ReplayBuffer,
    iteration: usize,
) -> anyhow::Result<()> {
    let d = replay.state_dim();
    let (m, v) = amp.optimizer().moments();
    let m = filled(&amp.disc.params, m);
    let v = filled(&amp.disc.params, v);
    let mut buffer = replay_store(d, replay.len());
    let (states, next) = replay.stored();
    let half = buffer.len() / 2;
    buffer.values_mut()[..states.len()].copy_from_slice(states);
    buffer.values_mut()[half..half + next.len()].copy_from_slice(next);
    let stores = [
        (DISC, &amp.disc.params),
        (DISC_M, &m),
        (DISC_V, &v),
        (REPLAY, &buffer),
    ];
    let mut meta = CheckpointMeta::new(AMP_STATE_KIND, &stores);
    meta.normalizers
        .insert(AMP_NORMALIZER.into(), amp.normalizer.clone());
    meta.config = serde_json::to_value(&amp.cfg)?;
    meta.extra = serde_json::to_value(AmpExtra {
        iteration,
        state_dim: d,
        adam_steps: amp.optimizer().steps(),
        replay_transitions: replay.len(),
        replay_next_slot: replay.next_slot(),
    })?;
    checkpoint::save(path, &stores, &meta)?;
    Ok(())
}

/// Loads the AMP state file into `amp` and `replay`; returns its iteration.
fn load_amp_state(path: &Path, amp: &mut Amp, replay: &mut ReplayBuffer) -> anyhow::Result<usize> {
    let bad = |what: String| anyhow::anyhow!("{}: {what}", path.display());
    let meta = checkpoint::load_metadata(path)?;
    if meta.kind != AMP_STATE_KIND {
        return Err(bad(format!(
            "metadata key `kind` is {:?}, expected {AMP_STATE_KIND:?}",
            meta.kind
        )));
    }
    let extra: AmpExtra = serde_json::from_value(meta.extra.clone())
        .map_err(|e| bad(format!("metadata key `extra`: {e}")))?;
    let d = replay.state_dim();
    if extra.state_dim != d {
        return Err(bad(format!(
            "AMP states of {} values, this run's have {d}",
            extra.state_dim
        )));
    }
    let mut m = amp.disc.params.clone();
    let mut v = amp.disc.params.clone();
    let mut buffer = replay_store(d, extra.replay_transitions);
    {
        let mut stores = [
            (DISC, &mut amp.disc.params),
            (DISC_M, &mut m),
            (DISC_V, &mut v),
            (REPLAY, &mut buffer),
        ];
        checkpoint::load(path, &mut stores)?;
    }
    amp.optimizer_mut()
        .set_state(m.values(), v.values(), extra.adam_steps);
    let normalizer = meta
        .normalizers
        .get(AMP_NORMALIZER)
        .ok_or_else(|| bad(format!("no normalizer `{AMP_NORMALIZER}`")))?;
    if normalizer.dim() != d {
        return Err(bad(format!(
            "normalizer `{AMP_NORMALIZER}` has {} features, expected {d}",
            normalizer.dim()
        )));
    }
    amp.normalizer = normalizer.clone();
    let n = extra.replay_transitions * d;
    let half = buffer.len() / 2;
    let values = buffer.values();
    replay
        .restore(
            &values[..n],
            &values[half..half + n],
            extra.replay_next_slot,
        )
        .map_err(|e| bad(format!("replay buffer: {e}")))?;
    Ok(extra.iteration)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saturated_discriminator_is_reported_once_per_streak() {
        let mut watch = SaturationWatch::default();
        let warnings = |watch: &mut SaturationWatch, n: usize, e: f64, p: f64| {
            (0..n).filter_map(|_| watch.observe(e, p)).count()
        };
        assert_eq!(
            warnings(&mut watch, SATURATION_ITERATIONS - 1, 0.97, -0.97),
            0
        );
        assert_eq!(warnings(&mut watch, 1, 0.97, -0.97), 1);
        assert_eq!(warnings(&mut watch, 50, 0.97, -0.97), 0, "once per streak");
        // One healthy iteration ends the streak; a new one warns again.
        assert_eq!(warnings(&mut watch, 1, 0.90, -0.97), 0);
        assert_eq!(warnings(&mut watch, SATURATION_ITERATIONS, 0.99, -0.99), 1);
        // Only both scores past their bounds count.
        let mut watch = SaturationWatch::default();
        assert_eq!(warnings(&mut watch, 100, 0.99, -0.5), 0);
    }
}
