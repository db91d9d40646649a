//! Stage 2 end to end: PPO + AMP on a small curriculum, its checkpoint and resume, determinism,
//! the discriminator's style reward, the warm start, and refusals of bad inputs.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gaitforge::config::{Validate, load_toml_with_overrides};
use gaitforge::env::{EnvConfig, VecEnv};
use gaitforge::log::{read_experience, write_experience};
use gaitforge::rl::ActorCritic;
use gaitforge::rl::amp::{Amp, AmpConfig, ReplayBuffer};
use gaitforge::robot::robot_config_path;
use gaitforge::train::{
    AMP_STATE_FILE, CHECKPOINT_FILE, FinishConfig, METRICS_FILE, RunOptions, TrainConfig,
    load_expert, load_policy_checkpoint, read_training_metadata, train, warm_start,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod common;

use common::tensors;

const STAGE2: &str = "configs/hexapod_stage2.toml";
const EXPERIENCE: &str = "policies/hexapod_stage1/experience.mcap";
const STAGE1_POLICY: &str = "policies/hexapod_stage1";

/// A 2 x 2 tile curriculum (slopes, stairs up) of 4 m tiles at 0.1 m, written once per test.
fn tiny_terrain(name: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!(
        "gaitforge-stage2-terrain-{name}-{}.toml",
        std::process::id()
    ));
    std::fs::write(
        &path,
        "levels = 2\ncolumns = 2\ntile_size = 4.0\nhorizontal_scale = 0.1\nborder = 1.0\n\
         platform_size = 2.0\n[proportions]\nslope = 1.0\nstairs_up = 1.0\n",
    )
    .unwrap();
    path
}

/// The shipped stage-2 config shrunk to seconds: 8 envs x 8 steps, small critic and
/// discriminator, a small replay buffer.
fn tiny(iterations: usize, terrain: &Path, threads: usize) -> TrainConfig {
    let sets: Vec<String> = [
        format!("iterations={iterations}"),
        format!("terrain={:?}", terrain.display().to_string()),
        format!("threads={threads}"),
        "checkpoint_every=1".into(),
        "env.num_envs=8".into(),
        "env.randomization.model_pool=2".into(),
        "ppo.num_steps_per_env=8".into(),
        "ppo.num_mini_batches=2".into(),
        "ppo.num_learning_epochs=1".into(),
        "policy.critic_hidden=[64, 32]".into(),
        "amp.hidden=[64, 32]".into(),
        "amp.batch_size=32".into(),
        "amp.updates_per_iteration=2".into(),
        "amp.replay_capacity=100".into(),
    ]
    .to_vec();
    load_toml_with_overrides(&PathBuf::from(STAGE2), &sets).unwrap()
}

fn run_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-stage2-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn quiet(resume: bool) -> RunOptions {
    RunOptions {
        resume,
        progress: false,
        new_discriminator: false,
    }
}

/// metrics.csv as (header, rows), without the columns that measure time.
fn untimed_metrics(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let timed = |name: &str| name.ends_with("_s") || name == "steps_per_s";
    let keep: Vec<usize> = (0..header.len()).filter(|&i| !timed(&header[i])).collect();
    let rows = lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| v[i].to_string()).collect()
        })
        .collect();
    (keep.iter().map(|&i| header[i].clone()).collect(), rows)
}

#[test]
fn two_iterations_with_amp_checkpoint_and_resume() {
    let terrain = tiny_terrain("resume");
    let dir = run_dir("resume");
    let stop = AtomicBool::new(false);
    let first = train(&tiny(2, &terrain, 2), &dir, &quiet(false), &stop).unwrap();
    assert_eq!((first.iterations, first.policy_steps), (2, 2 * 8 * 8));
    assert!(dir.join(AMP_STATE_FILE).is_file());
    let meta = read_training_metadata(&dir.join(CHECKPOINT_FILE)).unwrap();
    let levels = meta.curriculum.expect("the curriculum is recorded");
    assert_eq!(levels.levels.len(), 8);

    let (header, rows) = untimed_metrics(&dir);
    for column in [
        "level/mean",
        "level/slope",
        "level/stairs_up",
        "amp/style_reward",
        "amp/expert_score",
        "amp/policy_score",
        "amp/loss",
        "amp/grad_penalty",
    ] {
        assert!(
            header.iter().any(|h| h == column),
            "no column {column}: {header:?}"
        );
    }
    let full = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    for column in ["amp/update_s", "amp/score_s", "collect_s", "learn_s"] {
        assert!(full.lines().next().unwrap().contains(column), "no {column}");
    }
    assert_eq!(rows.len(), 2);
    let style = header.iter().position(|h| h == "amp/style_reward").unwrap();
    for row in &rows {
        let r: f64 = row[style].parse().unwrap();
        assert!((0.0..=1.0).contains(&r), "style reward {r} outside [0, 1]");
    }

    let resumed = train(&tiny(3, &terrain, 2), &dir, &quiet(true), &stop).unwrap();
    assert_eq!((resumed.iterations, resumed.policy_steps), (3, 8 * 8));
    let (_, rows) = untimed_metrics(&dir);
    let iterations: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(iterations, ["1", "2", "3"]);
    let meta = read_training_metadata(&dir.join(CHECKPOINT_FILE)).unwrap();
    assert_eq!(meta.iteration, 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_resume_refuses_a_discriminator_of_another_iteration() {
    let terrain = tiny_terrain("mismatch");
    let dir = run_dir("mismatch");
    let stop = AtomicBool::new(false);
    train(&tiny(1, &terrain, 2), &dir, &quiet(false), &stop).unwrap();
    let amp_state = std::fs::read(dir.join(AMP_STATE_FILE)).unwrap();
    train(&tiny(2, &terrain, 2), &dir, &quiet(true), &stop).unwrap();
    // The discriminator of iteration 1 beside the checkpoint of iteration 2.
    std::fs::write(dir.join(AMP_STATE_FILE), amp_state).unwrap();
    let err = format!(
        "{:#}",
        train(&tiny(3, &terrain, 2), &dir, &quiet(true), &stop).unwrap_err()
    );
    assert!(
        err.contains("iteration 1") && err.contains("iteration 2") && err.contains(AMP_STATE_FILE),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Bytes of the replay buffer's stored states in the AMP state file of the run in `dir`.
fn replay_bytes(dir: &Path) -> usize {
    let tensors = tensors(&dir.join(AMP_STATE_FILE));
    let (_, data) = tensors
        .iter()
        .find(|(name, _)| name == "replay.states")
        .expect("the replay buffer's states are stored");
    data.len()
}

#[test]
fn a_new_discriminator_continues_a_run_kept_without_its_amp_state() {
    let terrain = tiny_terrain("newdisc");
    let stop = AtomicBool::new(false);
    let (kept, bare) = (run_dir("newdisc-kept"), run_dir("newdisc-bare"));
    for dir in [&kept, &bare] {
        train(&tiny(1, &terrain, 2), dir, &quiet(false), &stop).unwrap();
    }
    // A shipped policy folder: the checkpoint without the discriminator's file.
    std::fs::remove_file(bare.join(AMP_STATE_FILE)).unwrap();
    let err = format!(
        "{:#}",
        train(&tiny(2, &terrain, 2), &bare, &quiet(true), &stop).unwrap_err()
    );
    assert!(
        err.contains(AMP_STATE_FILE) && err.contains("--new-discriminator"),
        "{err}"
    );
    let fresh = RunOptions {
        new_discriminator: true,
        ..quiet(true)
    };
    let resumed = train(&tiny(2, &terrain, 2), &bare, &fresh, &stop).unwrap();
    assert_eq!((resumed.iterations, resumed.policy_steps), (2, 8 * 8));
    let (_, rows) = untimed_metrics(&bare);
    let iterations: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(iterations, ["1", "2"], "the metrics continue");
    train(&tiny(2, &terrain, 2), &kept, &quiet(true), &stop).unwrap();
    // One iteration is 8 envs x 8 steps = 64 transitions; the buffer holds 100. The continued
    // buffer holds both iterations' (100, full), the new one only the second's (64).
    let state_dim = replay_bytes(&kept) / (100 * 4);
    assert_eq!(replay_bytes(&kept), 100 * state_dim * 4);
    assert_eq!(replay_bytes(&bare), 64 * state_dim * 4);

    // Stage 1 has no discriminator to start afresh; a fresh run has nothing to continue.
    let plain = tiny_plain(2, &terrain);
    let stage1 = run_dir("newdisc-stage1");
    train(&tiny_plain(1, &terrain), &stage1, &quiet(false), &stop).unwrap();
    let err = format!("{:#}", train(&plain, &stage1, &fresh, &stop).unwrap_err());
    assert!(err.contains("no discriminator"), "{err}");
    let fresh_run = RunOptions {
        new_discriminator: true,
        ..quiet(false)
    };
    let err = format!(
        "{:#}",
        train(
            &tiny(1, &terrain, 2),
            &run_dir("newdisc-none"),
            &fresh_run,
            &stop
        )
        .unwrap_err()
    );
    assert!(err.contains("--resume"), "{err}");
    for d in [kept, bare, stage1] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// [`tiny`] without the experience: PPO alone, as stage 1.
fn tiny_plain(iterations: usize, terrain: &Path) -> TrainConfig {
    let mut cfg = tiny(iterations, terrain, 2);
    cfg.experience = String::new();
    cfg
}

/// The checkpoint's curriculum levels of the run in `dir`.
fn recorded_levels(dir: &Path) -> Vec<u16> {
    let meta = read_training_metadata(&dir.join(CHECKPOINT_FILE)).unwrap();
    meta.curriculum.expect("the curriculum is recorded").levels
}

#[test]
fn a_resume_on_another_terrain_starts_its_curriculum_afresh() {
    let first = tiny_terrain("before");
    // The same grid, but envs start anywhere in levels 0..=1, so a restart shows.
    let other = std::env::temp_dir().join(format!(
        "gaitforge-stage2-terrain-after-{}.toml",
        std::process::id()
    ));
    let text = std::fs::read_to_string(&first).unwrap();
    std::fs::write(
        &other,
        format!("{text}[curriculum]\nmax_initial_level = 1\n"),
    )
    .unwrap();
    // Without random episode progress no episode of 1000 steps ends in these few iterations,
    // so the levels are the ones each run started with.
    let config = |iterations: usize, terrain: &Path| {
        let mut cfg = tiny(iterations, terrain, 2);
        cfg.random_initial_episode_progress = false;
        cfg
    };
    let stop = AtomicBool::new(false);
    let fresh = run_dir("fresh-other");
    train(&config(1, &other), &fresh, &quiet(false), &stop).unwrap();
    let initial_other = recorded_levels(&fresh);
    assert!(initial_other.contains(&1), "{initial_other:?}");

    let dir = run_dir("switch");
    train(&config(1, &first), &dir, &quiet(false), &stop).unwrap();
    assert_eq!(recorded_levels(&dir), vec![0; 8]);
    // Same preset: the levels carry over.
    train(&config(2, &first), &dir, &quiet(true), &stop).unwrap();
    assert_eq!(recorded_levels(&dir), vec![0; 8]);
    // Another preset: its own initial levels, as a fresh run on it draws them.
    train(&config(3, &other), &dir, &quiet(true), &stop).unwrap();
    assert_eq!(recorded_levels(&dir), initial_other);
    let meta = read_training_metadata(&dir.join(CHECKPOINT_FILE)).unwrap();
    assert_eq!(meta.iteration, 3);
    for d in [fresh, dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// The tiny curriculum of [`tiny_terrain`] with envs starting anywhere in levels 0..=1.
fn tiny_terrain_from_level_1(name: &str) -> PathBuf {
    let path = tiny_terrain(name);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(
        &path,
        format!("{text}[curriculum]\nmax_initial_level = 1\n"),
    )
    .unwrap();
    path
}

/// [`tiny`] on `main` (2 threads) that finishes on `other` from iteration 2, with `finish`'s
/// other keys.
fn finishing_on(iterations: usize, main: &Path, other: &Path, finish: FinishConfig) -> TrainConfig {
    let mut cfg = tiny(iterations, main, 2);
    cfg.finish = FinishConfig {
        terrain: other.display().to_string(),
        from_iteration: 2,
        ..finish
    };
    cfg
}

#[test]
fn a_finish_trains_as_a_resume_on_its_terrain_would() {
    let main = tiny_terrain("finish-main");
    let other = tiny_terrain_from_level_1("finish-other");
    let stop = AtomicBool::new(false);
    let finishing = |iterations| finishing_on(iterations, &main, &other, FinishConfig::default());
    // One command: iterations 0 and 1 on `main`, 2 on `other`.
    let one = run_dir("finish-one");
    let outcome = train(&finishing(3), &one, &quiet(false), &stop).unwrap();
    assert_eq!((outcome.iterations, outcome.policy_steps), (3, 3 * 8 * 8));
    // Two: two iterations on `main`, then `--resume --set terrain=other`.
    let two = run_dir("finish-two");
    train(&tiny(2, &main, 2), &two, &quiet(false), &stop).unwrap();
    train(&tiny(3, &other, 2), &two, &quiet(true), &stop).unwrap();
    let same = |one: &Path, two: &Path| {
        assert!(tensors(&one.join(CHECKPOINT_FILE)) == tensors(&two.join(CHECKPOINT_FILE)));
        assert!(tensors(&one.join(AMP_STATE_FILE)) == tensors(&two.join(AMP_STATE_FILE)));
        assert_eq!(untimed_metrics(one), untimed_metrics(two));
        assert_eq!(recorded_levels(one), recorded_levels(two));
    };
    same(&one, &two);
    // Resumed past the switch, both keep `other`'s levels.
    train(&finishing(4), &one, &quiet(true), &stop).unwrap();
    train(&tiny(4, &other, 2), &two, &quiet(true), &stop).unwrap();
    same(&one, &two);
    let (_, rows) = untimed_metrics(&one);
    assert_eq!(rows.len(), 4);

    // A finish whose preset would change the observation is refused at load.
    let mut bad = finishing(3);
    bad.finish.terrain = "terrains/stairs_eval.toml".into();
    let err = bad.validate().unwrap_err();
    assert_eq!(err.key, "finish.terrain", "{err}");
    for d in [one, two] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn a_finish_with_a_new_discriminator_trains_as_the_two_commands_would() {
    let main = tiny_terrain("finish-nd-main");
    let other = tiny_terrain_from_level_1("finish-nd-other");
    let stop = AtomicBool::new(false);
    let restarting = FinishConfig {
        new_discriminator: true,
        style: Some(0.25),
        ..FinishConfig::default()
    };
    let finishing = |iterations| finishing_on(iterations, &main, &other, restarting.clone());
    let one = run_dir("finish-nd-one");
    train(&finishing(3), &one, &quiet(false), &stop).unwrap();
    // The same as two iterations on `main`, then
    // `--resume --new-discriminator --set terrain=other --set env.rewards.style=0.25`.
    let two = run_dir("finish-nd-two");
    train(&tiny(2, &main, 2), &two, &quiet(false), &stop).unwrap();
    let mut second = tiny(3, &other, 2);
    second.env.rewards.style = 0.25;
    let restart = RunOptions {
        new_discriminator: true,
        ..quiet(true)
    };
    train(&second, &two, &restart, &stop).unwrap();
    let same = |one: &Path, two: &Path| {
        assert!(tensors(&one.join(CHECKPOINT_FILE)) == tensors(&two.join(CHECKPOINT_FILE)));
        assert!(tensors(&one.join(AMP_STATE_FILE)) == tensors(&two.join(AMP_STATE_FILE)));
        assert_eq!(untimed_metrics(one), untimed_metrics(two));
    };
    same(&one, &two);
    // Stopped at the switch (a run of `from_iteration` iterations), a resume starts the finish
    // as the uninterrupted run did.
    let stopped = run_dir("finish-nd-stopped");
    train(&finishing(2), &stopped, &quiet(false), &stop).unwrap();
    train(&finishing(3), &stopped, &quiet(true), &stop).unwrap();
    same(&one, &stopped);
    // A new discriminator is not the run's own: without it the finish trains otherwise.
    let kept = run_dir("finish-nd-kept");
    let mut own = finishing(3);
    own.finish.new_discriminator = false;
    train(&own, &kept, &quiet(false), &stop).unwrap();
    assert!(tensors(&kept.join(AMP_STATE_FILE)) != tensors(&one.join(AMP_STATE_FILE)));
    // Resumed past the switch, the finish's style scale still holds and the discriminator
    // carries over, as a plain resume of the two-command run does.
    train(&finishing(4), &one, &quiet(true), &stop).unwrap();
    second.iterations = 4;
    train(&second, &two, &quiet(true), &stop).unwrap();
    same(&one, &two);
    // The run folder keeps the config as given, finish included.
    let written = std::fs::read_to_string(one.join("config.toml")).unwrap();
    assert!(written.contains("new_discriminator = true"), "{written}");
    assert!(written.contains("style = 0.25"), "{written}");

    // A new discriminator needs one.
    let mut plain = finishing(3);
    plain.experience.clear();
    let err = plain.validate().unwrap_err();
    assert_eq!(err.key, "finish.new_discriminator", "{err}");
    let mut negative = finishing(3);
    negative.finish.style = Some(-1.0);
    assert_eq!(negative.validate().unwrap_err().key, "finish.style");
    for d in [one, two, kept, stopped] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn stage2_is_bitwise_identical_for_one_and_two_threads() {
    let terrain = tiny_terrain("det");
    let run = |threads: usize| {
        let dir = run_dir(&format!("det{threads}"));
        let cfg = tiny(2, &terrain, threads);
        train(&cfg, &dir, &quiet(false), &AtomicBool::new(false)).unwrap();
        let out = (
            tensors(&dir.join(CHECKPOINT_FILE)),
            tensors(&dir.join(AMP_STATE_FILE)),
            untimed_metrics(&dir),
        );
        std::fs::remove_dir_all(&dir).unwrap();
        out
    };
    let (policy1, amp1, metrics1) = run(1);
    let (policy2, amp2, metrics2) = run(2);
    assert_eq!(metrics1, metrics2, "metrics differ between 1 and 2 threads");
    assert!(
        policy1 == policy2,
        "policy tensors differ between 1 and 2 threads"
    );
    assert!(
        amp1 == amp2,
        "discriminator or replay buffer differ between 1 and 2 threads"
    );
}

/// A flat-ground env of the hexapod with the stage-2 observations.
fn flat_env(num_envs: usize) -> VecEnv {
    let cfg: TrainConfig = load_toml_with_overrides(&PathBuf::from(STAGE2), &[]).unwrap();
    let env = EnvConfig {
        num_envs,
        ..cfg.env
    };
    VecEnv::new(&robot_config_path("hexapod"), None, env, 2).unwrap()
}

#[test]
fn expert_transitions_score_above_random_actions_after_a_few_updates() {
    let mut env = flat_env(16);
    let expert = load_expert(Path::new(EXPERIENCE), &env).unwrap();
    let d = env.amp_layout.size;
    // Policy transitions: uniform random actions in [-1, 1] (x the action scale).
    let mut replay = ReplayBuffer::new(d, 4096);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut actions = vec![0.0f32; env.num_envs() * env.num_actions()];
    let (mut s, mut s1) = (Vec::new(), Vec::new());
    for _ in 0..100 {
        let before = env.buffers.amp_obs.clone();
        actions
            .iter_mut()
            .for_each(|a| *a = rng.random_range(-1.0..1.0));
        env.step(&actions);
        replay.insert(&before, &env.buffers.terminal_amp_obs);
        s.extend_from_slice(&before);
        s1.extend_from_slice(&env.buffers.terminal_amp_obs);
    }
    let mut amp = Amp::new(AmpConfig {
        state_dim: d,
        hidden: vec![256, 128],
        ..AmpConfig::default()
    });
    let mean = |r: &[f32]| r.iter().map(|&x| x as f64).sum::<f64>() / r.len() as f64;
    let (mut es, mut es1) = (Vec::new(), Vec::new());
    for i in 0..expert.len() {
        let (a, b) = expert.get(i);
        es.extend_from_slice(a);
        es1.extend_from_slice(b);
    }
    let score = |amp: &mut Amp, a: &[f32], b: &[f32]| {
        let mut r = vec![0.0; a.len() / d];
        amp.style_rewards(a, b, &mut r);
        mean(&r)
    };
    let untrained = (score(&mut amp, &es, &es1), score(&mut amp, &s, &s1));
    amp.update(&replay, &expert, 20, 256, 1e-4, &mut rng);
    let (expert_style, random_style) = (score(&mut amp, &es, &es1), score(&mut amp, &s, &s1));
    // Untrained, both sit near the same value (0.672 and 0.676 when written); after 20
    // minibatches the expert's style reward clearly beats the random actions' (0.80 and 0.58).
    assert!(
        (untrained.0 - untrained.1).abs() < 0.05,
        "untrained scores differ: {untrained:?}"
    );
    assert!(
        expert_style > random_style + 0.15,
        "expert {expert_style:.3} vs random {random_style:.3} (untrained {untrained:?})"
    );
}

/// The stage-1 actor's mean action on `obs` (its own layout).
fn stage1_mean(obs: &[f32]) -> Vec<f32> {
    let file = Path::new(STAGE1_POLICY).join(CHECKPOINT_FILE);
    let meta = read_training_metadata(&file).unwrap();
    let mut ac = ActorCritic::new(
        &meta.config.policy,
        meta.observation_layout.size,
        Some(meta.critic_layout.size),
        18,
    );
    load_policy_checkpoint(&file, &mut ac).unwrap();
    let mut mu = vec![0.0; 18];
    ac.actor_mean(obs, &mut ac.tape(1), &mut mu);
    mu
}

#[test]
fn the_warm_started_actor_acts_as_the_stage1_actor_without_its_clock() {
    // At stage 1's own action scale the output layer is copied as it is.
    let cfg: TrainConfig = load_toml_with_overrides(&PathBuf::from(STAGE2), &[]).unwrap();
    let env = EnvConfig {
        num_envs: 1,
        action_scale: 0.25,
        ..cfg.env
    };
    let env = VecEnv::new(&robot_config_path("hexapod"), None, env, 2).unwrap();
    let line = check_warm_start(env, 1.0);
    assert!(!line.contains("scaled"), "{line}");
}

#[test]
fn a_warm_start_under_another_action_scale_keeps_the_joint_targets() {
    // The shipped stage-2 config moves 0.5 rad per unit action, stage 1 0.25: half the
    // pre-tanh output.
    let line = check_warm_start(flat_env(1), 0.5);
    assert!(line.contains("output layer scaled by 0.5"), "{line}");
}

/// Warm-starts the shipped stage-2 actor in `env` and checks its actions against tanh(`ratio`
/// x the stage-1 actor's) on a random observation; returns the warm start's line.
fn check_warm_start(env: VecEnv, ratio: f32) -> String {
    let cfg: TrainConfig = load_toml_with_overrides(&PathBuf::from(STAGE2), &[]).unwrap();
    let mut ac = ActorCritic::new(
        &cfg.policy,
        env.actor_layout.size,
        Some(env.critic_layout.size),
        env.num_actions(),
    );
    let line = warm_start(Path::new(STAGE1_POLICY), &env, &mut ac).unwrap();
    assert!(
        line.contains("63 of 87 first-layer inputs mapped"),
        "{line}"
    );
    // A stage-2 observation with random values everywhere; the stage-1 observation is its
    // proprioception and command with the gait clock at zero.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let obs: Vec<f32> = (0..env.actor_layout.size)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let meta = read_training_metadata(&Path::new(STAGE1_POLICY).join(CHECKPOINT_FILE)).unwrap();
    let old_slots = meta.observation_layout.slot_names();
    let new_slots = env.actor_layout.slot_names();
    let old_obs: Vec<f32> = old_slots
        .iter()
        .map(|name| {
            new_slots
                .iter()
                .position(|n| n == name)
                .map_or(0.0, |k| obs[k])
        })
        .collect();
    let expected: Vec<f32> = stage1_mean(&old_obs)
        .iter()
        .map(|m| (ratio * m).tanh())
        .collect();
    let mut mu = vec![0.0; 18];
    ac.actor_mean(&obs, &mut ac.tape(1), &mut mu);
    for (a, b) in mu.iter().zip(&expected) {
        // Same products in another summation order (zero columns added): f32 rounding only.
        assert!(
            (a - b).abs() < 1e-5,
            "{mu:?}\nvs tanh({ratio} x stage 1) {expected:?}"
        );
    }
    line
}

#[test]
fn an_actor_narrower_than_the_stage1_actor_names_the_tensor() {
    let terrain = tiny_terrain("narrow");
    let dir = run_dir("narrow");
    let mut cfg = tiny(1, &terrain, 2);
    cfg.policy.actor_hidden = vec![64, 64, 64];
    let err = format!(
        "{:#}",
        train(&cfg, &dir, &quiet(false), &AtomicBool::new(false)).unwrap_err()
    );
    assert!(
        err.contains("actor.0.weight") && err.contains("[128, 75]") && err.contains("[64, 87]"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn experience_of_another_robot_or_layout_is_refused_naming_both() {
    let env = flat_env(1);
    let err = load_expert(Path::new("policies/go1_stage1/experience.mcap"), &env)
        .unwrap_err()
        .to_string();
    assert!(err.contains("`go1`") && err.contains("`hexapod`"), "{err}");

    // The hexapod's dataset without its last slot.
    let mut exp = read_experience(Path::new(EXPERIENCE)).unwrap();
    let dropped = exp.meta.layout.pop().unwrap();
    for frame in &mut exp.frames {
        frame.amp_state.pop();
    }
    let path = std::env::temp_dir().join(format!("gaitforge-short-{}.mcap", std::process::id()));
    write_experience(&path, &exp.meta, &exp.frames).unwrap();
    let err = format!("{:#}", load_expert(&path, &env).unwrap_err());
    assert!(
        err.contains("dataset: [") && err.contains("env:     [") && err.contains(&dropped),
        "{err}"
    );

    // Truncated: the path is named.
    let bytes = std::fs::read(EXPERIENCE).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let err = format!("{:#}", load_expert(&path, &env).unwrap_err());
    assert!(err.contains(&path.display().to_string()), "{err}");
    std::fs::remove_file(&path).unwrap();

    // Missing: the config names the key and the path.
    let mut cfg: TrainConfig = load_toml_with_overrides(&PathBuf::from(STAGE2), &[]).unwrap();
    cfg.experience = "policies/nowhere/experience.mcap".into();
    let err = cfg.validate().unwrap_err();
    assert_eq!(err.key, "experience");
    assert!(
        err.reason.contains("policies/nowhere/experience.mcap"),
        "{err}"
    );
}
