//! The vectorized environment: shapes, determinism across threads, randomization, resets.

use std::path::Path;

use gaitforge::env::{ColliderChoice, EnvConfig, ObsBlock, VecEnv};
use gaitforge::mj::ObjKind;
use gaitforge::robot::robot_config_path;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn env(robot: &str, terrain: Option<&str>, cfg: EnvConfig, threads: usize) -> VecEnv {
    VecEnv::new(
        &robot_config_path(robot),
        terrain.map(Path::new),
        cfg,
        threads,
    )
    .unwrap_or_else(|e| panic!("{robot}: {e}"))
}

fn small(n: usize) -> EnvConfig {
    EnvConfig {
        num_envs: n,
        ..EnvConfig::default()
    }
}

fn random_actions(rng: &mut ChaCha8Rng, len: usize) -> Vec<f32> {
    (0..len).map(|_| rng.random_range(-1.0f32..1.0)).collect()
}

#[test]
fn observation_sizes_match_the_paper() {
    let cfg = EnvConfig {
        num_envs: 2,
        actor_obs: vec![ObsBlock::Proprio],
        critic_obs: vec![ObsBlock::Privileged, ObsBlock::HeightScan],
        ..EnvConfig::default()
    };
    let hex = env("hexapod", None, cfg.clone(), 1);
    assert_eq!(hex.actor_layout.size, 60);
    assert_eq!(hex.critic_layout.size, 42 + 187);
    assert_eq!(hex.amp_layout.size, 42);
    let go1 = env("go1", None, cfg, 1);
    assert_eq!(go1.actor_layout.size, 42);
    assert_eq!(go1.amp_layout.size, 30);
    for layout in [&hex.actor_layout, &hex.critic_layout, &hex.amp_layout] {
        let names = layout.slot_names();
        assert_eq!(names.len(), layout.size);
        let mut unique = names.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), names.len(), "slot names repeat");
    }
    assert!(
        hex.actor_layout
            .slot_names()
            .contains(&"dof_pos[LF_knee_joint]")
    );
}

fn rollout(threads: usize, terrain: Option<&str>) -> Vec<u32> {
    rollout_switching(threads, threads, terrain)
}

/// As [`rollout`], on `first` threads for the first half and `second` for the rest.
fn rollout_switching(first: usize, second: usize, terrain: Option<&str>) -> Vec<u32> {
    rollout_with("go1", ColliderChoice::Robot, first, second, terrain)
}

fn rollout_with(
    robot: &str,
    collider: ColliderChoice,
    first: usize,
    second: usize,
    terrain: Option<&str>,
) -> Vec<u32> {
    let mut cfg = small(6);
    cfg.terrain_collider = collider;
    let mut e = env(robot, terrain, cfg, first);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut bits = Vec::new();
    for step in 0..60 {
        if step == 30 {
            e.set_threads(second).unwrap();
            assert_eq!(e.threads(), second);
        }
        let a = random_actions(&mut rng, e.num_envs() * e.num_actions());
        e.step(&a);
        let b = &e.buffers;
        bits.extend(
            b.actor_obs
                .iter()
                .chain(&b.critic_obs)
                .chain(&b.rewards)
                .map(|x| x.to_bits()),
        );
        bits.extend(b.dones.iter().map(|d| *d as u32));
    }
    bits
}

#[test]
fn rollouts_are_bitwise_identical_for_one_and_two_threads() {
    assert_eq!(rollout(1, None), rollout(2, None));
}

#[test]
fn switching_the_thread_count_mid_run_changes_nothing() {
    // What `bench sim --compare-one-thread` relies on.
    assert_eq!(rollout_switching(2, 1, None), rollout(1, None));
}

#[test]
fn rollouts_on_the_curriculum_terrain_are_bitwise_identical_across_threads() {
    let preset = "terrains/curriculum.toml";
    assert_eq!(rollout(1, Some(preset)), rollout(2, Some(preset)));
}

#[test]
fn rollouts_with_the_exact_terrain_collider_are_bitwise_identical_across_threads() {
    let preset = Some("terrains/curriculum.toml");
    for robot in ["go1", "hexapod"] {
        let exact = |threads| rollout_with(robot, ColliderChoice::Exact, threads, threads, preset);
        let one = exact(1);
        assert_eq!(one, exact(2), "{robot}");
        // The choice took effect: MuJoCo's collider steps the same envs differently.
        assert_ne!(
            one,
            rollout_with(robot, ColliderChoice::Mujoco, 1, 1, preset),
            "{robot}"
        );
    }
}

#[test]
fn standing_feet_carry_the_robots_weight() {
    let mut cfg = small(1);
    cfg.randomization.enabled = false;
    let mut e = env("go1", None, cfg, 1);
    let zeros = vec![0.0; e.num_actions()];
    for _ in 0..100 {
        e.step(&zeros);
    }
    let weight = e.robot().model.total_mass() * 9.81;
    let up: f64 = e.state(0).foot_force.iter().map(|f| f[2]).sum();
    // Nearly at rest after 2 s: the ground pushes the feet up with the weight (equilibrium).
    assert!(
        (up - weight).abs() < 0.05 * weight,
        "feet carry {up:.1} N of {weight:.1} N"
    );
}

#[test]
fn randomized_parameters_stay_in_their_ranges_and_change_the_model() {
    let cfg = small(64);
    let dr = cfg.randomization.clone();
    let e = env("hexapod", None, cfg, 2);
    let nominal = e.robot().model.total_mass();
    let mut masses = Vec::new();
    for i in 0..e.num_envs() {
        let v = e.variant(i);
        assert!((dr.friction[0]..=dr.friction[1]).contains(&v.friction));
        assert!((dr.payload_mass[0]..=dr.payload_mass[1]).contains(&v.payload));
        assert!(
            v.payload_offset
                .iter()
                .all(|x| x.abs() <= dr.payload_offset)
        );
        let m = v.model.total_mass();
        let payload_free = m - v.payload;
        assert!(payload_free > 0.8 * nominal - 1e-9 && payload_free < 1.2 * nominal + 1e-9);
        masses.push(m);
        // MuJoCo's own contact friction (priority: the ground's coefficient) is the draw.
        let floor = v.model.id(ObjKind::Geom, "floor").unwrap();
        assert_eq!(v.model.geom_friction()[3 * floor], v.friction);
    }
    masses.sort_by(f64::total_cmp);
    masses.dedup();
    assert!(masses.len() > 4, "the pool should hold distinct models");
}

#[test]
fn a_randomized_mass_changes_the_simulated_weight() {
    let mut cfg = small(16);
    cfg.randomization.initial_joint_pos = [1.0, 1.0];
    cfg.randomization.initial_base_vel = 0.0;
    cfg.randomization.push_interval_s = 0.0;
    let mut e = env("go1", None, cfg, 1);
    let zeros = vec![0.0; e.num_envs() * e.num_actions()];
    for _ in 0..100 {
        e.step(&zeros);
    }
    for i in 0..e.num_envs() {
        let weight = e.variant(i).model.total_mass() * 9.81;
        let up: f64 = e.state(i).foot_force.iter().map(|f| f[2]).sum();
        if e.state(i).penalized_contact.iter().any(|c| *c) {
            continue;
        }
        assert!(
            (up - weight).abs() < 0.1 * weight,
            "env {i}: {up:.1} N vs {weight:.1} N"
        );
    }
}

#[test]
fn timeouts_are_flagged_and_terminal_states_kept() {
    let mut cfg = small(3);
    cfg.episode_length_s = 0.2; // 10 policy steps
    cfg.randomization.enabled = false;
    let mut e = env("hexapod", None, cfg, 1);
    let zeros = vec![0.0; e.num_envs() * e.num_actions()];
    for step in 1..=10 {
        e.step(&zeros);
        let ended = step == 10;
        assert!(e.buffers.dones.iter().all(|d| *d == ended), "step {step}");
        assert!(
            e.buffers.timeouts.iter().all(|t| *t == ended),
            "step {step}"
        );
    }
    assert_eq!(e.counters.timeouts, 3);
    assert_eq!(e.finished.len(), 3);
    assert!(e.finished.iter().all(|f| f.length == 10));
    let amp = e.amp_layout.size;
    // After the reset the live state is a fresh spawn; the terminal row keeps the end state.
    assert_ne!(e.buffers.amp_obs[..amp], e.buffers.terminal_amp_obs[..amp]);
}

#[test]
fn random_episode_progress_spreads_the_timeouts() {
    let mut cfg = small(64);
    cfg.episode_length_s = 0.4; // 20 policy steps
    cfg.randomization.enabled = false;
    let mut e = env("hexapod", None, cfg.clone(), 2);
    e.randomize_episode_progress();
    let zeros = vec![0.0; e.num_envs() * e.num_actions()];
    let mut ended_per_step = Vec::new();
    let mut first_end = vec![None; e.num_envs()];
    for step in 0..20 {
        e.step(&zeros);
        ended_per_step.push(e.buffers.dones.iter().filter(|d| **d).count());
        for (i, done) in e.buffers.dones.iter().enumerate() {
            if *done && first_end[i].is_none() {
                first_end[i] = Some(step);
            }
        }
    }
    // Every env's first episode ends within one episode length, exactly once, and the ends
    // spread: 64 envs over 20 steps average 3.2 per step, while without the draw all 64 end in
    // the same step.
    assert!(first_end.iter().all(Option::is_some), "{first_end:?}");
    assert_eq!(ended_per_step.iter().sum::<usize>(), 64);
    assert!(
        *ended_per_step.iter().max().unwrap() <= 12,
        "{ended_per_step:?}"
    );
    let distinct: std::collections::BTreeSet<_> = first_end.iter().collect();
    assert!(distinct.len() >= 10, "{first_end:?}");
    // The draw comes from each env's own stream: the same for any thread count.
    let mut one = env("hexapod", None, cfg, 1);
    one.randomize_episode_progress();
    for _ in 0..20 {
        one.step(&zeros);
    }
    assert_eq!(one.counters.timeouts, e.counters.timeouts);
    assert_eq!(one.buffers.actor_obs, e.buffers.actor_obs);
}

#[test]
fn a_physics_blow_up_resets_that_env_and_is_counted() {
    let mut e = env("hexapod", None, small(4), 2);
    let zeros = vec![0.0; e.num_envs() * e.num_actions()];
    e.step(&zeros);
    e.corrupt_state_for_test(2);
    e.step(&zeros);
    assert_eq!(e.counters.physics_blowups, 1);
    assert!(e.buffers.dones[2] && !e.buffers.timeouts[2]);
    assert!(!e.buffers.dones[0] && !e.buffers.dones[1] && !e.buffers.dones[3]);
    assert!(e.buffers.actor_obs.iter().all(|x| x.is_finite()));
    assert!(e.buffers.terminal_amp_obs.iter().all(|x| x.is_finite()));
    e.step(&zeros);
    assert!(e.data(2).qpos().iter().all(|x| x.is_finite()));
}

#[test]
fn episode_reward_terms_are_reported_by_name() {
    let mut cfg = small(2);
    cfg.episode_length_s = 0.1;
    let mut e = env("go1", None, cfg, 1);
    let zeros = vec![0.0; e.num_envs() * e.num_actions()];
    for _ in 0..5 {
        e.step(&zeros);
    }
    let names = e.reward_term_names();
    let f = &e.finished[0];
    assert_eq!(f.terms.len(), names.len());
    let total: f64 = f.terms.iter().sum();
    assert!((total - f.reward).abs() < 1e-9);
    let tracking = names.iter().position(|n| *n == "tracking_lin_vel").unwrap();
    assert!(f.terms[tracking] > 0.0);
}

#[test]
fn terrain_spawns_follow_the_curriculum_origins() {
    let mut e = env("hexapod", Some("terrains/curriculum.toml"), small(12), 2);
    let levels = e.mean_level_per_type();
    assert!(!levels.is_empty());
    let zeros = vec![0.0; e.num_envs() * e.num_actions()];
    for _ in 0..20 {
        e.step(&zeros);
    }
    for i in 0..e.num_envs() {
        let base = e.state(i).base_pos;
        assert!(
            base[0] > 0.0 && base[1] > 0.0,
            "env {i} spawned at {base:?}"
        );
    }
    assert_eq!(e.counters.physics_blowups, 0);
}

/// A robot whose MJCF arena is far too small: MuJoCo cannot allocate its stack, a fatal
/// `mju_error` that by default exits the process. Every step of every env must instead be a
/// counted blow-up that resets that env, and the batch goes on.
#[test]
fn fatal_mujoco_errors_are_counted_resets() {
    let dir = std::env::temp_dir().join(format!("gaitforge-tiny-arena-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let xml = std::fs::read_to_string("mjcf/hexapod.xml").unwrap();
    assert!(xml.contains(r#"memory="4M""#));
    let mjcf = dir.join("hexapod_tiny_arena.xml");
    std::fs::write(&mjcf, xml.replace(r#"memory="4M""#, r#"memory="16K""#)).unwrap();
    let robot = std::fs::read_to_string(robot_config_path("hexapod")).unwrap();
    let line = r#"mjcf = "mjcf/hexapod.xml""#;
    assert!(robot.contains(line));
    let config = dir.join("robot.toml");
    // MuJoCo's collider keeps the MJCF's arena (the exact one would set its own).
    let swapped = robot
        .replace(line, &format!("mjcf = {:?}", mjcf.display().to_string()))
        .replace(r#"collider = "exact""#, r#"collider = "mujoco""#);
    std::fs::write(&config, swapped).unwrap();

    let mut e = VecEnv::new(&config, None, small(4), 2).unwrap();
    let zeros = vec![0.0; e.num_envs() * e.num_actions()];
    for _ in 0..3 {
        e.step(&zeros);
    }
    assert_eq!(e.counters.physics_blowups, 3 * 4);
    assert!(e.buffers.actor_obs.iter().all(|x| x.is_finite()));
    std::fs::remove_dir_all(&dir).unwrap();
}
