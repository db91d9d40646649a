//! `eval paper` end to end on three small runs: every file of the report is written, the
//! report's tables are the numbers of the summary.json it wrote, bad `--run`s are refused.

mod common;

use clap::Parser;
use gaitforge::cli::eval::paper::{self, PaperArgs};
use gaitforge::eval::{PaperSummary, Verdict};

#[derive(Parser)]
struct Cli {
    #[command(flatten)]
    args: PaperArgs,
}

fn parse(args: &[String]) -> Result<PaperArgs, clap::Error> {
    Cli::try_parse_from(std::iter::once("paper".to_string()).chain(args.iter().cloned()))
        .map(|c| c.args)
}

#[test]
fn eval_paper_writes_the_report_from_its_summary() {
    let tiny = common::tiny_teacher("paper");
    let out = common::temp("paper-report");
    // BR: the stage-1 policy, which logged no terrain levels; BR+GR a one-iteration teacher;
    // BR+ER the shipped teacher.
    let args = parse(&[
        "--run".into(),
        "BR=policies/hexapod_stage1".into(),
        "--run".into(),
        format!("BR+GR={}", tiny.display()),
        "--run".into(),
        "BR+ER=policies/hexapod_stage2".into(),
        "--trials".into(),
        "1".into(),
        "--sine-seconds".into(),
        "2".into(),
        "--threads".into(),
        "2".into(),
        "--json".into(),
        "--out".into(),
        out.display().to_string(),
    ])
    .unwrap();
    let summary = paper::execute(&args).unwrap();

    let mut files = vec![
        "report.md".to_string(),
        "summary.json".into(),
        "levels.png".into(),
        "sine_signals.png".into(),
    ];
    for slug in ["br", "br_gr", "br_er"] {
        files.push(format!("sine_velocity_{slug}.png"));
        files.push(format!("stairs_{slug}/stairs.json"));
    }
    for r in &summary.runs {
        files.extend(r.contact_png.clone());
    }
    for f in &files {
        assert!(out.join(f).is_file(), "no {f} in {}", out.display());
    }

    let written: PaperSummary =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(written, summary);
    assert_eq!(written.runs.len(), 3);
    assert_eq!(written.heights_m.len(), 3);
    assert_eq!(written.claims.len(), 6);
    // Only the shipped teacher and the tiny one logged levels.
    assert!(written.runs[0].final_level.is_none());
    assert!(written.runs[1].final_level.is_some() && written.runs[2].final_level.is_some());
    for r in &written.runs {
        assert_eq!(r.stairs_up.len(), 3);
        assert!(r.stairs_up.iter().all(|c| c.trials == 1));
        assert_eq!(r.sine.segments.len(), 4);
        assert!(r.sine.rms_error.iter().all(|e| e.is_finite() && *e >= 0.0));
    }
    assert!(
        written
            .claims
            .iter()
            .all(|c| c.verdict != Verdict::NotTested)
    );

    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for r in &written.runs {
        let cells: Vec<String> = r.stairs_up.iter().map(|c| c.cell()).collect();
        let row = format!("| {} | {} |", r.label, cells.join(" | "));
        assert!(report.contains(&row), "no row `{row}` in\n{report}");
        let sine = format!("| {} | {:.3} |", r.label, r.sine.rms_error[0]);
        assert!(report.contains(&sine), "no `{sine}` in\n{report}");
    }
    for c in &written.claims {
        assert!(
            report.contains(&c.evidence),
            "claim evidence missing: {}",
            c.evidence
        );
    }
    for f in files.iter().filter(|f| f.ends_with(".png")) {
        assert!(report.contains(&format!("({f})")), "{f} not embedded");
    }
}

#[test]
fn eval_paper_refuses_bad_runs_before_evaluating() {
    let out = common::temp("paper-refused");
    let refuse = |runs: &[&str]| {
        let mut args: Vec<String> = Vec::new();
        for r in runs {
            args.push("--run".into());
            args.push(r.to_string());
        }
        args.push("--out".into());
        args.push(out.display().to_string());
        let err = paper::execute(&parse(&args).unwrap()).unwrap_err();
        format!("{err:#}")
    };
    let e = refuse(&["policies/hexapod_stage2"]);
    assert!(e.contains("LABEL=DIR"), "{e}");
    let e = refuse(&["BR=policies/hexapod_stage2", "BR=policies/hexapod_stage1"]);
    assert!(e.contains("given twice"), "{e}");
    let e = refuse(&["BR=policies/no_such_run"]);
    assert!(
        e.contains("no_such_run") && e.contains("not a folder"),
        "{e}"
    );
    assert!(!out.exists(), "a refused report made its folder");
    assert!(
        parse(&["--out".into(), "x".into()]).is_err(),
        "--run is required"
    );
}

/// The sine test on a robot that stands still (the `zero` policy): its measured velocity is
/// about zero, so the tracking error is the RMS of the command itself over the measured
/// samples (computed here from the segment's formula), and a standing base neither moves
/// vertically nor shakes.
#[test]
fn sine_tracking_of_a_standing_robot_measures_the_command_itself() {
    use gaitforge::cli::builtin_policy;
    use gaitforge::eval::{SineSegment, SineTrackingConfig, eval_sine_tracking, stair_tiles};

    let mut source = builtin_policy("zero", "hexapod").unwrap().unwrap();
    let terrain = std::path::Path::new("terrains/stairs_eval.toml");
    let mut env = source.evaluation_env(Some(terrain)).unwrap();
    let tiles = env.height_grid().map(stair_tiles).unwrap();
    let segment = SineSegment {
        name: "vx".into(),
        offset: [0.35, 0.0, 0.0],
        amplitude: [0.15, 0.0, 0.2],
        frequency_hz: 0.5,
    };
    let cfg = SineTrackingConfig {
        segments: vec![segment.clone()],
        duration_s: 4.0,
        settle_s: 1.0,
        ..SineTrackingConfig::default()
    };
    let r = eval_sine_tracking(&mut env, source.policy.as_mut(), &tiles[0], &cfg).unwrap();
    let dt = env.policy_dt();
    let (first, n) = ((1.0 / dt).round() as usize, (4.0 / dt).round() as usize);
    assert_eq!((r.falls, r.segments[0].steps), (0, n));
    let rms = |c: usize| {
        let s: f64 = (first..n)
            .map(|k| segment.command(k as f64 * dt)[c].powi(2))
            .sum();
        (s / (n - first) as f64).sqrt()
    };
    for c in [0, 2] {
        assert!(
            (r.rms_error[c] - rms(c)).abs() < 0.02,
            "component {c}: error {} vs command RMS {}",
            r.rms_error[c],
            rms(c)
        );
    }
    assert!(r.rms_error[1] < 0.02, "vy error {}", r.rms_error[1]);
    assert!(r.oscillation.z_velocity < 0.01, "{:?}", r.oscillation);
    assert!(r.oscillation.joint_velocity < 0.05, "{:?}", r.oscillation);
    // Six feet on the ground throughout.
    assert!(
        r.duty_factor.iter().all(|&d| d > 0.99),
        "{:?}",
        r.duty_factor
    );
    assert!((r.measured_s - (n - first) as f64 * dt).abs() < 1e-9);
}
