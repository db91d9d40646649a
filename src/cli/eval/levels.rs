//! `gaitforge eval levels --run [LABEL=]DIR ... [--out PNG] [--json]`: terrain level against
//! iteration from training runs' metrics.csv, as a table and a PNG (docs/eval.md, "eval
//! levels").

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use crate::cli::args::JsonArg;
use crate::eval::{LevelCurves, level_curves_png, read_level_curves};

#[derive(Debug, Args)]
pub struct LevelsArgs {
    /// A training run's folder (or its metrics.csv), as DIR or LABEL=DIR; repeat to compare
    /// runs (their mean levels in one figure).
    #[arg(long = "run", value_name = "[LABEL=]DIR", required = true)]
    pub runs: Vec<String>,
    /// The PNG to write (default: levels.png in the first run's folder).
    #[arg(long, value_name = "PNG")]
    pub out: Option<PathBuf>,
    /// Rows of the printed table (evenly spaced iterations, the last one included).
    #[arg(long, default_value_t = 10)]
    pub rows: usize,
    #[command(flatten)]
    pub json: JsonArg,
}

pub fn run(args: LevelsArgs) -> anyhow::Result<ExitCode> {
    let mut runs = Vec::new();
    let mut first_dir = None;
    for spec in &args.runs {
        let (label, dir) = match spec.split_once('=') {
            Some((l, d)) if !l.is_empty() => (l.to_string(), PathBuf::from(d)),
            _ => {
                let d = PathBuf::from(spec);
                let label = d
                    .file_name()
                    .map_or_else(|| spec.clone(), |n| n.to_string_lossy().into_owned());
                (label, d)
            }
        };
        runs.push(read_level_curves(&dir, &label)?);
        if first_dir.is_none() {
            // A run folder, or the folder of the metrics.csv named.
            first_dir = Some(if dir.is_dir() {
                dir
            } else {
                dir.parent().map(PathBuf::from).unwrap_or_default()
            });
        }
    }
    let png = args
        .out
        .clone()
        .unwrap_or_else(|| first_dir.unwrap_or_default().join("levels.png"));
    let title = match runs.as_slice() {
        [one] => format!(
            "Terrain level per type: {}\nmean over the envs of each type, from metrics.csv",
            one.label
        ),
        _ => "Mean terrain level\nmean over every env, from each run's metrics.csv".to_string(),
    };
    level_curves_png(&runs, &title, &png).with_context(|| format!("writing {}", png.display()))?;
    if !args.json.json {
        for run in &runs {
            print_table(run, args.rows.max(1));
        }
        println!("wrote {}", png.display());
    }
    let json = serde_json::json!({
        "png": png.display().to_string(),
        "runs": runs.iter().map(|r| serde_json::json!({
            "label": r.label,
            "rows": r.iterations.len(),
            "last_iteration": r.iterations.last(),
            "final": r.last().into_iter().map(|(k, v)| (k, serde_json::json!(v))).collect::<serde_json::Map<_, _>>(),
        })).collect::<Vec<_>>(),
    });
    println!("{}", serde_json::to_string(&json)?);
    Ok(ExitCode::SUCCESS)
}

fn print_table(run: &LevelCurves, rows: usize) {
    println!("{}", run.label);
    let names: Vec<&str> = run.columns.iter().map(|(n, _)| n.as_str()).collect();
    println!("| iteration | {} |", names.join(" | "));
    println!("|---|{}", "---|".repeat(names.len()));
    let n = run.iterations.len();
    let mut picks: Vec<usize> = (1..=rows).map(|k| (k * n).div_ceil(rows) - 1).collect();
    picks.dedup();
    for i in picks {
        let cells: Vec<String> = run
            .columns
            .iter()
            .map(|(_, v)| format!("{:.2}", v[i]))
            .collect();
        println!("| {} | {} |", run.iterations[i], cells.join(" | "));
    }
}
