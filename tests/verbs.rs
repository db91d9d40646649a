//! The `record`, `play` and `eval gait` verbs end to end with built-in policies (the CLI
//! wires them to checkpoints): arguments parse, files appear and open.

use clap::Parser;
use gaitforge::cli::eval::{self, gait};
use gaitforge::cli::{play, record};
use gaitforge::log::{ROLLOUT_TOPICS, read_experience, read_mcap};

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-verbs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    verb: Verb,
}

#[derive(clap::Subcommand)]
enum Verb {
    Record(record::RecordArgs),
    Play(play::PlayArgs),
    #[command(subcommand)]
    Eval(eval::EvalCommand),
}

fn parse(args: &[&str]) -> Verb {
    Cli::try_parse_from(std::iter::once("gaitforge").chain(args.iter().copied()))
        .unwrap_or_else(|e| panic!("{args:?}: {e}"))
        .verb
}

#[test]
fn record_writes_a_dataset_that_loads() {
    let out = scratch("exp.mcap");
    let Verb::Record(args) = parse(&["record", "--policy", "zero", "--out", out.to_str().unwrap()])
    else {
        unreachable!()
    };
    let source = args.source.load().unwrap();
    let o = record::execute(&args, source).unwrap();
    assert_eq!((o.frames, o.amp_dim, o.resets), (480, 42, 0));
    assert!((o.seconds - 9.6).abs() < 1e-9);
    let exp = read_experience(&out).unwrap();
    assert_eq!(exp.frames.len(), 480);
    assert_eq!(exp.meta.robot, "hexapod");
    assert_eq!(exp.meta.policy, "zero");
    assert_eq!(exp.meta.commands.len(), 6);
}

#[test]
fn play_takes_a_negative_command_and_a_terrain() {
    let out = scratch("roll.mcap");
    let Verb::Play(args) = parse(&[
        "play",
        "--policy",
        "march",
        "--robot",
        "go1",
        "--terrain",
        "terrains/flat.toml",
        "--command",
        "-0.3,0,0.2",
        "--seconds",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ]) else {
        unreachable!()
    };
    assert_eq!(args.command, [-0.3, 0.0, 0.2]);
    let source = args.source.load().unwrap();
    let o = play::execute(&args, source).unwrap();
    assert_eq!(o.steps, 25);
    assert_eq!(o.robot, "go1");
    let counts = read_mcap(&out).unwrap().topic_counts();
    for t in ROLLOUT_TOPICS {
        assert_eq!(counts[t], 26, "{t}");
    }
}

#[test]
fn eval_gait_writes_figures_and_json() {
    let dir = scratch("eval");
    let Verb::Eval(cmd) = parse(&[
        "eval",
        "gait",
        "--policy",
        "march",
        "--seconds",
        "2",
        "--discard-s",
        "0.5",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]) else {
        unreachable!()
    };
    let eval::EvalCommand::Gait(args) = cmd else {
        unreachable!()
    };
    let source = args.source.load().unwrap();
    let o = gait::execute(&args, source).unwrap();
    for png in [&o.gait_png, &o.velocity_png] {
        let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(png).unwrap()));
        let info = decoder.read_info().unwrap();
        assert!(
            info.info().width > 1000 && info.info().height > 300,
            "{png:?}"
        );
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&o.json).unwrap()).unwrap();
    assert_eq!(json["falls"], 0);
    assert_eq!(json["duty_factor"].as_array().unwrap().len(), 6);
    assert!(json["group_offset"].as_f64().unwrap() > 0.4);
    eprintln!("figures in {}", dir.display());
}

#[test]
fn eval_sim2sim_runs_the_chosen_settings_and_refuses_unknown_ones() {
    let dir = scratch("sim2sim");
    let run = |settings: &str| {
        let Verb::Eval(cmd) = parse(&[
            "eval",
            "sim2sim",
            "--policy",
            "policies/hexapod_stage1",
            "--trials",
            "1",
            "--settings",
            settings,
            "--out",
            dir.to_str().unwrap(),
            "--json",
        ]) else {
            unreachable!()
        };
        eval::run(cmd)
    };
    run("training,latency_20ms,motor_0.8").unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sim2sim.json")).unwrap()).unwrap();
    let rows = json["rows"].as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["setting"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["training", "motor_0.8", "latency_20ms"]);
    for r in rows {
        assert_eq!(r["stairs_up"].as_array().unwrap().len(), 3);
        assert!(r["lin_vel_rms_error"].as_f64().unwrap() >= 0.0);
    }
    // Acting on a stale observation tracks worse than acting on the current one.
    let lin = |i: usize| rows[i]["lin_vel_rms_error"].as_f64().unwrap();
    assert!(lin(2) > lin(0), "latency {} vs training {}", lin(2), lin(0));
    let err = format!("{:#}", run("training,icy").unwrap_err());
    assert!(err.contains("icy") && err.contains("friction_0.3"), "{err}");
}
