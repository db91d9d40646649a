//! `gaitforge eval paper --run BR=DIR --run BR+GR=DIR --run BR+ER=DIR --out REPORT/`: the
//! paper's comparison of reward designs from trained runs: the terrain-difficulty figure, the
//! stair table with 95 % intervals, sine tracking on the stairs, contact diagrams, and
//! `report.md` with the paper's claims checked, all from `summary.json` (docs/eval.md, "eval
//! paper").

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use super::stairs::{self, StairsArgs};
use crate::atomic_write::write_atomic;
use crate::cli::args::{ClipArgs, ColliderArg, JsonArg, PolicyArgs, ThreadsArg};
use crate::eval::{
    Direction, PaperRun, PaperSummary, Rate, SineSummary, SineTrackingConfig, StairsReport,
    check_claims, eval_sine_tracking, level_curves_png, read_level_curves, render_report,
    sine_signals_png, stair_tiles, velocity_tracking_png,
};
use crate::shipped_files::shipped_path;

#[derive(Debug, Args)]
pub struct PaperArgs {
    /// A training run to compare, LABEL=DIR (its folder: checkpoint.safetensors and
    /// metrics.csv); repeat. The paper's claims are checked on the runs labelled BR, BR+GR
    /// and BR+ER.
    #[arg(long = "run", value_name = "LABEL=DIR", required = true)]
    pub runs: Vec<String>,
    /// The report folder: report.md, summary.json and the figures.
    #[arg(long, value_name = "DIR", default_value = "runs/paper")]
    pub out: PathBuf,
    /// Stair trials per height and direction, for each run.
    #[arg(
        long,
        default_value_t = 100,
        value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100_000)
    )]
    pub trials: usize,
    /// Seed of the stair test's starts and commands.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The stair preset (a stairs_straight column).
    #[arg(
        long,
        value_name = "PRESET.toml",
        default_value = "terrains/stairs_eval.toml"
    )]
    pub terrain: PathBuf,
    /// Length of each sine-tracking segment, s.
    #[arg(long, default_value_t = 10.0, value_parser = positive_seconds)]
    pub sine_seconds: f64,
    #[command(flatten)]
    pub threads: ThreadsArg,
    #[command(flatten)]
    pub json: JsonArg,
}

fn positive_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (1.0..=600.0).contains(&v) => Ok(v),
        _ => Err(format!("`{s}`: a number of seconds from 1 to 600")),
    }
}

/// A run as given: its label, folder and a file-name form of the label.
struct RunSpec {
    label: String,
    dir: PathBuf,
    slug: String,
}

fn parse_runs(specs: &[String]) -> anyhow::Result<Vec<RunSpec>> {
    let mut runs: Vec<RunSpec> = Vec::new();
    for spec in specs {
        let Some((label, dir)) = spec
            .split_once('=')
            .filter(|(l, d)| !l.is_empty() && !d.is_empty())
        else {
            anyhow::bail!("--run `{spec}`: expected LABEL=DIR, for example BR+ER=runs/br_er");
        };
        if runs.iter().any(|r| r.label == label) {
            anyhow::bail!("--run `{spec}`: the label `{label}` is given twice");
        }
        let dir = PathBuf::from(dir);
        if !dir.is_dir() {
            anyhow::bail!("--run `{spec}`: {} is not a folder", dir.display());
        }
        let slug: String = label
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect();
        if runs.iter().any(|r| r.slug == slug) {
            anyhow::bail!("--run `{spec}`: `{label}` names the same files as another label");
        }
        runs.push(RunSpec {
            label: label.to_string(),
            dir,
            slug,
        });
    }
    Ok(runs)
}

fn policy_args(dir: &Path) -> PolicyArgs {
    PolicyArgs {
        policy: dir.display().to_string(),
        robot: None,
        collider: ColliderArg { collider: None },
    }
}

fn rates(report: &StairsReport, direction: Direction) -> Vec<Rate> {
    report
        .cells
        .iter()
        .filter(|c| c.direction == direction)
        .map(|c| Rate::new(c.successes, c.trials))
        .collect()
}

/// The riser of the sine test: the highest height any run climbed up at least once, the
/// lowest when none did.
fn sine_height(reports: &[StairsReport]) -> f64 {
    let heights = &reports[0].heights_m;
    (0..heights.len())
        .rev()
        .find(|&k| {
            reports
                .iter()
                .any(|r| r.success.up.get(k).is_some_and(|&s| s > 0.0))
        })
        .map_or(heights[0], |k| heights[k])
}

/// Runs the comparison and writes the report; returns the summary.
pub fn execute(args: &PaperArgs) -> anyhow::Result<PaperSummary> {
    let started = Instant::now();
    let specs = parse_runs(&args.runs)?;
    let terrain = shipped_path(&args.terrain)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let progress = !args.json.json;

    // Terrain difficulty: the runs that logged levels.
    let mut curves = Vec::new();
    let mut levels = Vec::new();
    for s in &specs {
        match read_level_curves(&s.dir, &s.label) {
            Ok(c) => {
                levels.push((
                    c.iterations.last().copied(),
                    c.column("mean").and_then(|m| m.last().copied()),
                ));
                curves.push(c);
            }
            Err(e) => {
                if progress {
                    eprintln!("{}: no terrain levels ({e})", s.label);
                }
                levels.push((None, None));
            }
        }
    }
    let levels_png = if curves.is_empty() {
        None
    } else {
        let png = args.out.join("levels.png");
        let title = "Terrain difficulty: mean terrain level\nmean over every env, from each \
                     run's metrics.csv";
        level_curves_png(&curves, title, &png)
            .with_context(|| format!("writing {}", png.display()))?;
        Some("levels.png".to_string())
    };

    // The stair test, each run in its own sub-folder.
    let mut stair_reports = Vec::new();
    let mut contact_pngs = Vec::new();
    for s in &specs {
        if progress {
            eprintln!("{}: stair test, {} trials per cell", s.label, args.trials);
        }
        let stairs_args = StairsArgs {
            source: policy_args(&s.dir),
            trials: args.trials,
            seed: args.seed,
            terrain: terrain.clone(),
            out: args.out.join(format!("stairs_{}", s.slug)),
            contact_threshold: 0.0,
            threads: ThreadsArg {
                threads: args.threads.threads,
            },
            video: ClipArgs::none(),
            json: JsonArg { json: true },
        };
        let source = stairs_args.source.load()?;
        let o = stairs::execute(&stairs_args, source).with_context(|| s.label.clone())?;
        contact_pngs.push(
            o.diagram_png
                .is_some()
                .then(|| format!("stairs_{}/stairs_climb.png", s.slug)),
        );
        stair_reports.push(o.report);
    }
    let heights_m = stair_reports[0].heights_m.clone();
    if let Some(other) = stair_reports.iter().find(|r| r.heights_m != heights_m) {
        anyhow::bail!(
            "the runs' stair tests have different heights ({:?} and {:?})",
            heights_m,
            other.heights_m
        );
    }
    let height = sine_height(&stair_reports);

    // Sine tracking on those stairs, one env per run.
    let cfg = SineTrackingConfig {
        duration_s: args.sine_seconds,
        ..SineTrackingConfig::default()
    };
    let mut sine_reports = Vec::new();
    let mut velocity_pngs = Vec::new();
    for s in &specs {
        if progress {
            eprintln!(
                "{}: sine tracking on the {:.0} cm stairs",
                s.label,
                100.0 * height
            );
        }
        let mut source = policy_args(&s.dir).load()?;
        let mut env = source.evaluation_env(Some(terrain.as_path()))?;
        let tiles = env.height_grid().map(stair_tiles).unwrap_or_default();
        let tile = tiles
            .iter()
            .min_by(|a, b| {
                (a.riser_m - height)
                    .abs()
                    .total_cmp(&(b.riser_m - height).abs())
            })
            .copied()
            .with_context(|| format!("{} has no stairs_straight column", terrain.display()))?;
        let report = eval_sine_tracking(&mut env, source.policy.as_mut(), &tile, &cfg)
            .with_context(|| format!("{}: sine tracking", s.label))?;
        let png = format!("sine_velocity_{}.png", s.slug);
        let title = format!(
            "{}: sine commands on the {:.0} cm stairs\ncommanded (black) and measured (blue) \
             velocity; each segment starts at the foot of the flight",
            s.label,
            100.0 * height
        );
        velocity_tracking_png(&report.trace.gait, &title, &args.out.join(&png))
            .with_context(|| format!("writing {png}"))?;
        velocity_pngs.push(png);
        sine_reports.push(report);
    }
    let signals_png = "sine_signals.png".to_string();
    let traces: Vec<(String, &crate::eval::SineTrace)> = specs
        .iter()
        .zip(&sine_reports)
        .map(|(s, r)| (s.label.clone(), &r.trace))
        .collect();
    sine_signals_png(
        &traces,
        &format!(
            "Sine commands on the {:.0} cm stairs\nbase z velocity, joint torque and joint \
             velocity norms",
            100.0 * height
        ),
        &args.out.join(&signals_png),
    )
    .with_context(|| format!("writing {signals_png}"))?;

    let mut runs = Vec::new();
    for (k, s) in specs.iter().enumerate() {
        let (st, si) = (&stair_reports[k], &sine_reports[k]);
        runs.push(PaperRun {
            label: s.label.clone(),
            run: s.dir.display().to_string(),
            iterations: levels[k].0,
            final_level: levels[k].1,
            stairs_up: rates(st, Direction::Up),
            stairs_down: rates(st, Direction::Down),
            stairs_gait: st.gait.clone(),
            sine: SineSummary {
                rms_error: si.rms_error,
                oscillation: si.oscillation,
                falls: si.falls,
                measured_s: si.measured_s,
                duty_factor: si.duty_factor.clone(),
                group_phase_spread: si.group_phase_spread,
                group_offset: si.group_offset,
                segments: si.segments.clone(),
            },
            contact_png: contact_pngs[k].clone(),
            velocity_png: velocity_pngs[k].clone(),
        });
    }
    let mut command = String::from("gaitforge eval paper");
    for s in &specs {
        command.push_str(&format!(" --run {}={}", s.label, s.dir.display()));
    }
    command.push_str(&format!(
        " --trials {} --out {}",
        args.trials,
        args.out.display()
    ));
    let summary = PaperSummary {
        robot: stair_reports[0].robot.clone(),
        heights_m: heights_m.clone(),
        trials_per_cell: args.trials,
        sine_height_m: height,
        sine_highpass_hz: cfg.highpass_hz,
        claims: check_claims(&runs, &heights_m),
        runs,
        levels_png,
        signals_png,
        command,
        wall_s: started.elapsed().as_secs_f64(),
    };
    let json_file = args.out.join("summary.json");
    write_atomic(
        &json_file,
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )
    .with_context(|| format!("writing {}", json_file.display()))?;
    // The report is rendered from the file just written, so it says what the JSON says.
    let text = std::fs::read_to_string(&json_file)
        .with_context(|| format!("reading {}", json_file.display()))?;
    let written: PaperSummary =
        serde_json::from_str(&text).with_context(|| format!("reading {}", json_file.display()))?;
    let report = args.out.join("report.md");
    write_atomic(&report, render_report(&written).as_bytes())
        .with_context(|| format!("writing {}", report.display()))?;
    Ok(written)
}

/// Runs `eval paper`; the last line printed is the summary as one JSON object.
pub fn run(args: PaperArgs) -> anyhow::Result<ExitCode> {
    let s = execute(&args)?;
    if !args.json.json {
        let head: Vec<String> = s
            .heights_m
            .iter()
            .map(|h| format!("{:>16}", format!("{:.0} cm up", 100.0 * h)))
            .collect();
        println!("  {:<8} {}  final level", "run", head.join(" "));
        for r in &s.runs {
            let cells: Vec<String> = r
                .stairs_up
                .iter()
                .map(|c| format!("{:>16}", c.cell()))
                .collect();
            println!(
                "  {:<8} {}  {}",
                r.label,
                cells.join(" "),
                r.final_level.map_or("-".into(), |l| format!("{l:.2}"))
            );
        }
        for c in &s.claims {
            println!("  [{}] {}: {}", c.verdict.text(), c.claim, c.evidence);
        }
        println!(
            "wrote {}, {}",
            args.out.join("report.md").display(),
            args.out.join("summary.json").display()
        );
    }
    println!("{}", serde_json::to_string(&s)?);
    Ok(ExitCode::SUCCESS)
}
