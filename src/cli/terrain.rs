//! `gaitforge terrain`: generate a terrain preset, summarize it, draw it, check it in MuJoCo.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use crate::shipped_files::shipped_path;
use crate::terrain::{
    FLOOR_ONLY_MJCF, HeightGrid, PngOptions, TerrainConfig, TerrainType, ray_check, render_png,
    riser_profile, terrain_model,
};

#[derive(Debug, Args)]
pub struct TerrainArgs {
    /// Terrain preset (TOML).
    #[arg(
        long,
        value_name = "PATH.toml",
        default_value = "terrains/curriculum.toml"
    )]
    pub preset: PathBuf,
    /// Seed of the generators (overrides the preset's `seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override a preset key, e.g. `--set levels=4` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Write a shaded height map with type and level labels.
    #[arg(long, value_name = "OUT.png")]
    pub png: Option<PathBuf>,
    /// Ground size of one PNG pixel, m.
    #[arg(long, default_value_t = 0.05)]
    pub metres_per_pixel: f64,
    /// Load the grid into MuJoCo (a floor-only scene), compare the height query with this
    /// many random `mj_ray` / `mj_rayHfield` casts, and measure the top stair risers.
    #[arg(long, value_name = "RAYS", num_args = 0..=1, default_missing_value = "10000")]
    pub check_mujoco: Option<usize>,
    /// Print every tile.
    #[arg(long)]
    pub tiles: bool,
}

pub fn run(args: TerrainArgs) -> anyhow::Result<ExitCode> {
    let preset = shipped_path(&args.preset)?;
    let config = TerrainConfig::from_path_with(&preset, &args.overrides)?;
    let spec = config.spec(&preset)?;
    let seed = args.seed.unwrap_or(config.seed);
    let t = Instant::now();
    let grid = HeightGrid::from_spec(spec, seed);
    let gen_s = t.elapsed().as_secs_f64();
    let (lo, hi) = grid.range();
    println!(
        "preset {}  seed {seed}: {} levels x {} columns of {} m tiles, cell {} m, border {} m",
        preset.display(),
        grid.levels(),
        grid.columns(),
        grid.spec().tile_size(),
        grid.scale(),
        config.border
    );
    println!(
        "grid {} x {} samples ({:.1} MB f32), heights {lo:.3} .. {hi:.3} m, generated in {gen_s:.2} s, checksum {:016x}",
        grid.nx(),
        grid.ny(),
        grid.bytes() as f64 / 1e6,
        grid.checksum()
    );
    for (column, kind) in grid.spec().column_types.iter().enumerate() {
        let (prop, unit) = kind.property();
        let values: Vec<String> = (0..grid.levels())
            .map(|l| format!("{:.3}", grid.tile(l, column).value))
            .collect();
        println!(
            "  column {column}: {:<16} {prop} [{unit}]: {}",
            kind.name(),
            values.join(" ")
        );
    }
    if args.tiles {
        for t in grid.tiles() {
            println!(
                "  tile level {} column {} {:<16} value {:.4} origin ({:.3}, {:.3}, {:.3})",
                t.level,
                t.column,
                t.kind.name(),
                t.value,
                t.origin[0],
                t.origin[1],
                t.origin[2]
            );
        }
    }
    if let Some(path) = &args.png {
        let title = format!(
            "gaitforge terrain: {}  seed {seed}",
            preset.file_name().unwrap_or_default().to_string_lossy()
        );
        let (w, h) = render_png(
            &grid,
            path,
            &PngOptions {
                metres_per_pixel: args.metres_per_pixel,
                title,
            },
        )?;
        println!("wrote {} ({w} x {h} px)", path.display());
    }
    let mut ok = true;
    if let Some(rays) = args.check_mujoco {
        let t = Instant::now();
        let in_mujoco = || format!("{}: checking the terrain in MuJoCo", preset.display());
        let (model, handle) =
            terrain_model(FLOOR_ONLY_MJCF, &grid, &preset).with_context(in_mujoco)?;
        let load_s = t.elapsed().as_secs_f64();
        let check =
            ray_check(&model, handle, &grid, rays, seed ^ 0x5eed).with_context(in_mujoco)?;
        println!(
            "mujoco: compiled in {load_s:.2} s; {rays} random vertical rays: max |h - hit| = {:.3e} m (mj_rayHfield), {:.3e} m (mj_ray, {} skipped)",
            check.max_diff_hfield, check.max_diff_ray, check.skipped
        );
        ok &= check.max_diff_hfield < 1e-3 && check.max_diff_ray < 1e-3;
        for (column, &kind) in grid.spec().column_types.iter().enumerate() {
            if !matches!(
                kind,
                TerrainType::StairsUp | TerrainType::StairsDown | TerrainType::StairsStraight
            ) {
                continue;
            }
            for level in [0, grid.levels() - 1] {
                if let Some(r) = riser_profile(&model, handle, &grid, level, column, 1e-4)
                    .with_context(in_mujoco)?
                {
                    println!(
                        "mujoco: {} level {level} riser {:.3} m: measured {:.4} m over a run of {:.4} m -> {:.1} deg (steepest between rays {:.1} deg; a cell is {} m)",
                        kind.name(),
                        r.step,
                        r.measured_step,
                        r.run,
                        r.steepness_deg,
                        r.max_slope_deg,
                        grid.scale()
                    );
                }
            }
        }
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
