//! `gaitforge eval stairs --policy CKPT [--trials N] [--json]`: the paper's stair test (success
//! up and down 10, 15 and 20 cm risers), the gait on the stairs and a contact diagram of one
//! 20 cm climb. Criteria: docs/eval.md, "eval stairs".

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use super::trial_env::trial_env;
use crate::atomic_write::write_atomic;
use crate::cli::args::{ClipArgs, JsonArg, PolicyArgs, ThreadsArg};
use crate::cli::policy_source::PolicySource;
use crate::eval::{
    ClipInfo, Direction, StairsEvalConfig, StairsReport, eval_stairs_filmed, gait_diagram_png,
    trials_csv,
};
use crate::shipped_files::shipped_path;

#[derive(Debug, Args)]
pub struct StairsArgs {
    #[command(flatten)]
    pub source: PolicyArgs,
    /// Trials per riser height and direction.
    #[arg(
        long,
        default_value_t = 100,
        value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100_000)
    )]
    pub trials: usize,
    /// Seed of the randomized starts and commands.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The stair preset (a stairs_straight column; its [scan] must match the policy's).
    #[arg(
        long,
        value_name = "PRESET.toml",
        default_value = "terrains/stairs_eval.toml"
    )]
    pub terrain: PathBuf,
    /// Folder for stairs_climb.png, stairs.json and trials.csv.
    #[arg(long, value_name = "DIR", default_value = "runs/eval_stairs")]
    pub out: PathBuf,
    /// Foot force above which a foot counts as in contact, N (0 = 2% of the robot's weight).
    #[arg(long, default_value_t = 0.0)]
    pub contact_threshold: f64,
    #[command(flatten)]
    pub threads: ThreadsArg,
    #[command(flatten)]
    pub video: ClipArgs,
    #[command(flatten)]
    pub json: JsonArg,
}

/// What `eval stairs` measured and wrote.
#[derive(Debug, Clone)]
pub struct StairsOutcome {
    pub report: StairsReport,
    /// The report with the run's own keys (policy, terrain, files, wall_s).
    pub json: serde_json::Value,
    pub diagram_png: Option<PathBuf>,
    pub json_file: PathBuf,
    pub trials_file: PathBuf,
}

pub fn execute(args: &StairsArgs, mut source: PolicySource) -> anyhow::Result<StairsOutcome> {
    let started = Instant::now();
    let terrain = shipped_path(&args.terrain)?;
    let mut env = trial_env(&source, &terrain, args.trials, args.threads.threads)?;
    let cfg = StairsEvalConfig {
        trials: args.trials,
        seed: args.seed,
        contact_threshold_n: args.contact_threshold,
        ..StairsEvalConfig::default()
    };
    let mut clips = args.video.open()?;
    let report = eval_stairs_filmed(&mut env, source.policy.as_mut(), &cfg, clips.as_mut())
        .with_context(|| format!("the stair test on {}", terrain.display()))?;
    let clips: Vec<ClipInfo> = clips.map(|c| c.written().to_vec()).unwrap_or_default();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let diagram_png = match &report.diagram {
        Some(shown) => {
            let path = args.out.join("stairs_climb.png");
            let ended = match shown.end {
                "success" => "reached the top",
                "fall" => "fell",
                _ => "timed out",
            };
            let gait = report
                .gait
                .as_ref()
                .map_or("no successful climb up".into(), |g| {
                    let opt = |v: Option<f64>| v.map_or("n/a".into(), |x| format!("{x:.2}"));
                    format!(
                        "gait on the {:.0} cm stairs over {} climbs: group phase spread {}, \
                     group offset {}",
                        100.0 * g.height_m,
                        g.climbs,
                        opt(g.group_phase_spread),
                        opt(g.group_offset)
                    )
                });
            let title = format!(
                "{} climbing {:.0} cm stairs ({ended}), driven by {}\n{gait}",
                report.robot,
                100.0 * shown.height_m,
                source.name
            );
            let robot = env.robot();
            let names: Vec<String> = (0..robot.gait_groups.len())
                .map(|g| format!("{} {}", robot.config.gait.name, (b'A' + g as u8) as char))
                .collect();
            gait_diagram_png(&shown.trace, &robot.gait_groups, &names, &title, &path)?;
            Some(path)
        }
        None => None,
    };
    let mut json = serde_json::to_value(&report)?;
    let extra = [
        ("policy", serde_json::json!(source.name)),
        ("terrain", serde_json::json!(terrain.display().to_string())),
        (
            "diagram_png",
            serde_json::json!(diagram_png.as_ref().map(|p| p.display().to_string())),
        ),
        ("clips", serde_json::to_value(&clips)?),
        ("wall_s", serde_json::json!(started.elapsed().as_secs_f64())),
    ];
    if let Some(map) = json.as_object_mut() {
        for (k, v) in extra {
            map.insert(k.into(), v);
        }
    }
    let trials_file = args.out.join("trials.csv");
    write_atomic(&trials_file, trials_csv(&report.trials).as_bytes())
        .with_context(|| format!("writing {}", trials_file.display()))?;
    let json_file = args.out.join("stairs.json");
    write_atomic(
        &json_file,
        (serde_json::to_string_pretty(&json)? + "\n").as_bytes(),
    )
    .with_context(|| format!("writing {}", json_file.display()))?;
    Ok(StairsOutcome {
        report,
        json,
        diagram_png,
        json_file,
        trials_file,
    })
}

/// Runs `eval stairs`; the last line printed is the report as one JSON object.
pub fn run(args: StairsArgs) -> anyhow::Result<ExitCode> {
    let o = execute(&args, args.source.load()?)?;
    let r = &o.report;
    if !args.json.json {
        println!(
            "{} on stairs, {} trials per cell, vx {:.1}-{:.1} m/s, starts +-{:.2} m across, \
             yaw +-{:.2} rad",
            r.robot,
            r.trials_per_cell,
            r.speed_mps[0],
            r.speed_mps[1],
            r.lateral_offset_m,
            r.yaw_perturbation_rad
        );
        print!("  {:<8}", "success");
        for h in &r.heights_m {
            print!(" {:>14}", format!("{:.0} cm", 100.0 * h));
        }
        println!();
        for d in Direction::BOTH {
            print!("  {:<8}", d.name());
            for c in r.cells.iter().filter(|c| c.direction == d) {
                print!(
                    " {:>14}",
                    format!("{:.0}% ({}/{})", 100.0 * c.success, c.successes, c.trials)
                );
            }
            println!();
        }
        for c in &r.cells {
            println!(
                "  {:<4} {:>4.0} cm: {} falls, {} timeouts ({} stalled), time limit {:.1} s, \
                 x {:.2} -> {:.2} m",
                c.direction.name(),
                100.0 * c.height_m,
                c.falls,
                c.timeouts,
                c.stalled_timeouts,
                c.time_limit_s,
                c.flight.start_x,
                c.flight.goal_x
            );
        }
        for c in r.cells.iter().filter(|c| c.feet.is_some()) {
            let f = c.feet.as_ref().expect("filtered");
            let per_foot = |v: &[f64]| {
                r.feet
                    .iter()
                    .zip(v)
                    .map(|(n, x)| format!("{} {:.2}", n.trim_end_matches("_foot"), x))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            println!(
                "  {:<4} {:>4.0} cm, feet on the stairs over all trials ({:.0} s): duty {}; \
                 riser pushes {}",
                c.direction.name(),
                100.0 * c.height_m,
                f.measured_s,
                per_foot(&f.duty),
                per_foot(&f.face_push)
            );
        }
        match &r.gait {
            Some(g) => {
                let opt = |v: Option<f64>| v.map_or("-".into(), |x| format!("{x:.3}"));
                println!(
                    "  gait on the {:.0} cm stairs ({} climbs up, {:.1} s): spread {}, offset {}",
                    100.0 * g.height_m,
                    g.climbs,
                    g.measured_s,
                    opt(g.group_phase_spread),
                    opt(g.group_offset)
                );
                for (foot, d) in r.feet.iter().zip(&g.duty_factor) {
                    println!("    {foot:<12} duty {d:.3}");
                }
            }
            None => println!("  gait: no successful climb up"),
        }
        match &o.diagram_png {
            Some(p) => println!(
                "wrote {}, {}, {}",
                p.display(),
                o.json_file.display(),
                o.trials_file.display()
            ),
            None => println!(
                "wrote {}, {}",
                o.json_file.display(),
                o.trials_file.display()
            ),
        }
    }
    println!("{}", serde_json::to_string(&o.json)?);
    Ok(ExitCode::SUCCESS)
}
