//! Terrain geometry measured from the generated grid, the MuJoCo conversion checked against
//! MuJoCo's own ray casts, the height scan against analytic values, and determinism.

use std::path::{Path, PathBuf};

use gaitforge::mj::{Data, GeomKind, ObjKind};
use gaitforge::terrain::{
    Curriculum, CurriculumConfig, HeightGrid, HeightScan, Move, PromotionRule, ResetStats,
    ScanConfig, ScanMode, TerrainConfig, TerrainError, TerrainType, cell_height, ray_check,
    riser_profile, terrain_model, terrain_model_from_path, write_heights,
};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn preset(name: &str, overrides: &[&str]) -> TerrainConfig {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    TerrainConfig::from_path_with(&root().join("terrains").join(name), &o).unwrap()
}

fn grid(name: &str, overrides: &[&str], seed: u64) -> HeightGrid {
    HeightGrid::generate(&preset(name, overrides), seed).unwrap()
}

fn box_scene() -> String {
    std::fs::read_to_string(root().join("tests/assets/box_on_plane.xml")).unwrap()
}

/// Columns of `kind` in the grid.
fn columns_of(g: &HeightGrid, kind: TerrainType) -> Vec<usize> {
    (0..g.columns())
        .filter(|&c| g.spec().column_types[c] == kind)
        .collect()
}

/// Jumps along one line of samples: (index of the sample after the jump, height change).
fn jumps(line: &[f32]) -> Vec<(usize, f64)> {
    line.windows(2)
        .enumerate()
        .filter_map(|(i, w)| {
            let d = w[1] as f64 - w[0] as f64;
            (d.abs() > 1e-6).then_some((i + 1, d))
        })
        .collect()
}

/// Checks one line of stairs from a tile edge to the centre: every riser equals `step` (sign
/// included) within 1 mm, every tread between risers is `tread` wide, and the line ends flat.
fn check_stairs_line(line: &[f32], step: f64, tread: f64, h: f64, what: &str) -> usize {
    let j = jumps(line);
    assert!(!j.is_empty(), "{what}: no risers");
    for &(_, d) in &j {
        assert!(
            (d - step).abs() < 1e-3,
            "{what}: riser {d} m, level {step} m"
        );
    }
    // The first riser is one tread in from the edge; then one per tread.
    let mut last = 0;
    for &(i, _) in &j {
        let width = (i - last) as f64 * h;
        assert!(
            (width - tread).abs() < 1e-9,
            "{what}: tread {width} m, want {tread} m"
        );
        last = i;
    }
    j.len()
}

#[test]
fn stair_risers_and_treads_match_their_level() {
    let g = grid("curriculum.toml", &[], 0);
    let spec = g.spec();
    let (n, h) = (spec.tile_cells, g.scale());
    let tread = spec.step_cells as f64 * h;
    assert!((tread - 0.30).abs() < 1e-12);
    for (kind, sign) in [
        (TerrainType::StairsUp, -1.0),
        (TerrainType::StairsDown, 1.0),
    ] {
        for column in columns_of(&g, kind) {
            for level in 0..g.levels() {
                let step = g.tile(level, column).value;
                let t = g.tile_samples(level, column);
                // Centre row from the -x edge to the centre, the same from the +x edge, and
                // the centre column from the -y edge.
                let row: Vec<f32> = t[(n / 2) * n..(n / 2) * n + n / 2 + 1].to_vec();
                // From the +x edge: the edge sample is the next tile's first (tiles share it).
                let (r0, c0) = (
                    spec.border_cells + column * n + n / 2,
                    spec.border_cells + level * n,
                );
                let back: Vec<f32> = (n / 2..=n).rev().map(|k| g.at(r0, c0 + k)).collect();
                let col: Vec<f32> = (0..=n / 2).map(|m| t[m * n + n / 2]).collect();
                let what = format!("{kind} level {level}");
                let a = check_stairs_line(&row, sign * step, tread, h, &what);
                let b = check_stairs_line(&back, sign * step, tread, h, &what);
                let c = check_stairs_line(&col, sign * step, tread, h, &what);
                assert_eq!((a, b), (c, c), "{what}: riser counts differ by direction");
                assert_eq!(a, 8, "{what}: 8 risers between the edge and a 3 m platform");
                // The platform (robot spawn) is flat and at least platform_size wide.
                let top = t[(n / 2) * n + n / 2];
                let p = spec.platform_cells / 2;
                for m in n / 2 - p..n / 2 + p {
                    for k in n / 2 - p..n / 2 + p {
                        assert_eq!(t[m * n + k], top, "{what}: platform not flat");
                    }
                }
            }
        }
    }
}

#[test]
fn eval_stairs_have_fixed_risers() {
    let g = grid("stairs_eval.toml", &[], 0);
    let (n, h) = (g.spec().tile_cells, g.scale());
    let tread = g.spec().step_cells as f64 * h;
    for (level, want) in [0.10, 0.15, 0.20].into_iter().enumerate() {
        let tile = g.tile(level, 0);
        assert_eq!(tile.kind, TerrainType::StairsStraight);
        assert!((tile.value - want).abs() < 1e-12);
        let t = g.tile_samples(level, 0);
        let landing = g.spec().landing_cells;
        assert!(
            (landing as f64 * h - 1.0).abs() < 1e-9,
            "a 1.0 m top landing"
        );
        for m in [0, n / 3, n - 1] {
            // From the centre outward the robot climbs: from the -x edge inward, past the flat
            // top landing, risers fall.
            let top = t[m * n];
            assert!(t[m * n..m * n + landing].iter().all(|&z| z == top));
            let line: Vec<f32> = t[m * n + landing..m * n + n / 2 + 1].to_vec();
            let count = check_stairs_line(&line, -want, tread, h, &format!("eval {want}"));
            assert_eq!(count, 10, "((10 - 2) / 2 - 1.0) / 0.3 = 10 risers each way");
        }
        assert_eq!(tile.origin[2], 0.0, "landing at height 0");
    }
}

/// Least-squares slope of z over u.
fn fit_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (su, sz) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mu, mz) = (su / n, sz / n);
    let (num, den) = points.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mu) * (p.1 - mz), b + (p.0 - mu) * (p.0 - mu))
    });
    num / den
}

#[test]
fn slope_angles_match_their_level() {
    let g = grid("curriculum.toml", &[], 0);
    let spec = g.spec();
    let (n, h) = (spec.tile_cells, g.scale());
    let top = (n - spec.platform_cells) / 2;
    for kind in [TerrainType::Slope, TerrainType::RoughSlope] {
        for column in columns_of(&g, kind) {
            for level in 0..g.levels() {
                let want = g.tile(level, column).value;
                let t = g.tile_samples(level, column);
                // The -x face: samples nearer the -x edge than any other edge, off the platform.
                let mut pts = Vec::new();
                for m in 0..n {
                    for k in 1..top {
                        if k < m && k < n - m {
                            pts.push((k as f64 * h, t[m * n + k] as f64));
                        }
                    }
                }
                let got = fit_slope(&pts).abs().atan().to_degrees();
                assert!(
                    (got - want).abs() < 0.5,
                    "{kind} level {level}: measured {got:.3} deg, level {want:.3} deg"
                );
                if kind == TerrainType::Slope {
                    assert!(
                        (got - want).abs() < 1e-3,
                        "smooth slope is exact: {got} vs {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn rough_noise_stays_within_its_amplitude() {
    let g = grid("curriculum.toml", &[], 3);
    let spec = g.spec();
    let n = spec.tile_cells;
    let top = (n - spec.platform_cells) / 2;
    let h = g.scale();
    for column in columns_of(&g, TerrainType::RoughSlope) {
        for level in 0..g.levels() {
            let grade = g.tile(level, column).value.to_radians().tan();
            let t = g.tile_samples(level, column);
            // Whichever sign the tile drew, the residual from the smooth pyramid is the noise.
            let mut worst = [0.0f64; 2];
            for m in 0..n {
                for k in 0..n {
                    let d = k.min(n - k).min(m).min(n - m).min(top) as f64 * h;
                    for (i, s) in [1.0, -1.0].into_iter().enumerate() {
                        worst[i] = worst[i].max((t[m * n + k] as f64 - s * grade * d).abs());
                    }
                }
            }
            let noise = worst[0].min(worst[1]);
            assert!(noise <= 0.05 + 1e-6, "level {level}: noise {noise}");
            assert!(
                noise > 0.03,
                "level {level}: noise {noise} suspiciously small"
            );
        }
    }
}

#[test]
fn discrete_steps_stay_in_their_level_range() {
    let g = grid("curriculum.toml", &[], 0);
    let spec = g.spec();
    let n = spec.tile_cells;
    for column in columns_of(&g, TerrainType::Discrete) {
        for level in 0..g.levels() {
            let hs = g.tile(level, column).value;
            let t = g.tile_samples(level, column);
            let allowed = [0.0, -hs, -hs / 2.0, hs / 2.0, hs];
            let mut max = 0.0f64;
            for &z in &t {
                let z = z as f64;
                assert!(
                    allowed.iter().any(|a| (z - a).abs() < 1e-3),
                    "level {level}: block height {z} not in {allowed:?}"
                );
                max = max.max(z.abs());
            }
            assert!(
                (max - hs).abs() < 1e-3,
                "level {level}: tallest block {max}, level {hs}"
            );
            let p0 = (n - spec.platform_cells) / 2;
            for m in p0..p0 + spec.platform_cells {
                for k in p0..p0 + spec.platform_cells {
                    assert_eq!(t[m * n + k], 0.0, "platform not cleared");
                }
            }
        }
    }
}

#[test]
fn wave_amplitude_matches_its_level() {
    let g = grid("curriculum.toml", &[], 0);
    for column in columns_of(&g, TerrainType::Waves) {
        for level in 0..g.levels() {
            let a = g.tile(level, column).value;
            let t = g.tile_samples(level, column);
            let (lo, hi) = t.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &z| {
                (lo.min(z as f64), hi.max(z as f64))
            });
            let measured = (hi - lo) / 2.0;
            assert!(
                (measured - a).abs() <= 0.02 * a,
                "level {level}: amplitude {measured}, level {a}"
            );
        }
    }
}

#[test]
fn flat_is_flat() {
    let g = grid("flat.toml", &[], 7);
    assert!(g.heights().iter().all(|&z| z == 0.0));
    assert_eq!(g.tile(0, 0).kind, TerrainType::Flat);
    // The curriculum's border and level-0 slopes are flat too.
    let g = grid("curriculum.toml", &[], 0);
    let b = g.spec().border_cells;
    for c in 0..g.nx() {
        for r in (0..b).chain(g.ny() - b..g.ny()) {
            assert_eq!(g.at(r, c), 0.0);
        }
    }
    for column in columns_of(&g, TerrainType::Slope) {
        assert!(g.tile_samples(0, column).iter().all(|&z| z == 0.0));
    }
}

#[test]
fn height_query_interpolates_between_samples() {
    let g = grid(
        "curriculum.toml",
        &["levels=2", "columns=1", "proportions={slope=1.0}"],
        0,
    );
    let o = g.origin();
    let h = g.scale();
    for r in [0, 5, 200, g.ny() - 1] {
        for c in [0, 9, 321, g.nx() - 1] {
            let z = g.height(o[0] + c as f64 * h, o[1] + r as f64 * h);
            assert!((z - g.at(r, c) as f64).abs() < 1e-9, "sample ({r}, {c})");
        }
    }
    // A plane is reproduced exactly by either triangle.
    assert!((cell_height(0.0, 1.0, 2.0, 3.0, 0.3, 0.6) - (0.3 + 1.2)).abs() < 1e-12);
    assert!((cell_height(0.0, 1.0, 2.0, 3.0, 0.6, 0.3) - (0.6 + 0.6)).abs() < 1e-12);
}

/// MuJoCo's triangulation, found by ray casts on a heightfield of independent random heights:
/// the (r, c)-(r+1, c+1) diagonal agrees to float rounding, the other diagonal does not.
#[test]
fn triangulation_rule_matches_mujoco() {
    let cfg = preset(
        "curriculum.toml",
        &[
            "levels=1",
            "columns=1",
            "tile_size=2.0",
            "horizontal_scale=0.1",
            "border=0.0",
            "platform_size=0.0",
            "step_width=0.1",
            "proportions={rough_slope=1.0}",
            "rough_slope.angle_deg=[0.0, 0.0]",
            "rough_slope.noise=0.3",
            "rough_slope.noise_step=0.1",
            "waves.wavelength=2.0",
        ],
    );
    let g = HeightGrid::generate(&cfg, 11).unwrap();
    let (model, handle) =
        terrain_model(&box_scene(), &g, Path::new("box_on_plane+terrain")).unwrap();
    let mut data = Data::new(&model);
    data.forward(&model).unwrap();
    let o = g.origin();
    let h = g.scale();
    let (mut ours, mut other, mut inside) = (0.0f64, 0.0f64, 0);
    let mut k = 0u64;
    for r in 0..g.ny() - 1 {
        for c in 0..g.nx() - 1 {
            // Two points per cell, one on each side of the u = v diagonal.
            for (u, v) in [(0.7, 0.2), (0.15, 0.8)] {
                k += 1;
                let (x, y) = (o[0] + (c as f64 + u) * h, o[1] + (r as f64 + v) * h);
                let hit = 5.0
                    - data
                        .ray_hfield(&model, handle.geom, [x, y, 5.0], [0.0, 0.0, -1.0])
                        .unwrap();
                let (z00, z10, z01, z11) = (
                    g.at(r, c) as f64,
                    g.at(r, c + 1) as f64,
                    g.at(r + 1, c) as f64,
                    g.at(r + 1, c + 1) as f64,
                );
                ours = ours.max((hit - g.height(x, y)).abs());
                // The other diagonal, (r, c+1)-(r+1, c).
                let alt = if u + v <= 1.0 {
                    z00 + (z10 - z00) * u + (z01 - z00) * v
                } else {
                    z11 + (z01 - z11) * (1.0 - u) + (z10 - z11) * (1.0 - v)
                };
                other = other.max((hit - alt).abs());
                inside += 1;
            }
        }
    }
    assert!(k > 500 && inside == k);
    assert!(ours < 1e-6, "(r,c)-(r+1,c+1) diagonal: max diff {ours}");
    assert!(
        other > 0.05,
        "the other diagonal should disagree, max diff {other}"
    );
}

#[test]
fn height_query_matches_mujoco_ray_casts() {
    let g = grid("curriculum.toml", &[], 0);
    let (model, handle) =
        terrain_model(&box_scene(), &g, Path::new("box_on_plane+terrain")).unwrap();
    let check = ray_check(&model, handle, &g, 5000, 1).unwrap();
    println!("{check:?}");
    assert!(check.max_diff_hfield < 1e-3, "{check:?}");
    assert!(check.max_diff_ray < 1e-3, "{check:?}");
    assert!(check.skipped < 50, "{check:?}");
    // Risers as MuJoCo sees them: one cell wide.
    let column = columns_of(&g, TerrainType::StairsUp)[0];
    let r = riser_profile(&model, handle, &g, g.levels() - 1, column, 1e-4)
        .unwrap()
        .unwrap();
    println!("{r:?}");
    assert!((r.measured_step - 0.20).abs() < 1e-3);
    assert!((r.run - g.scale()).abs() < 1e-3, "{r:?}");
    // atan(0.20 / 0.05) = 76.0 deg at the curriculum's 0.05 m cells.
    assert!(r.steepness_deg > 75.0, "{r:?}");
}

#[test]
fn mujoco_scene_replaces_the_floor_and_collides() {
    let g = grid(
        "curriculum.toml",
        &[
            "levels=2",
            "columns=2",
            "proportions={slope=1.0, stairs_down=1.0}",
        ],
        0,
    );
    // The floor plane became the heightfield's geom, keeping its name; no plane is left.
    let (model, handle) = terrain_model(&box_scene(), &g, Path::new("box")).unwrap();
    assert_eq!(model.name(ObjKind::Geom, handle.geom), Some("floor"));
    assert_eq!(model.geom_kind(handle.geom), GeomKind::Hfield);
    assert!((0..model.ngeom()).all(|i| model.geom_kind(i) != GeomKind::Plane));
    // Drop the box onto the top of a stairs-down platform: it rests on the terrain.
    let column = columns_of(&g, TerrainType::StairsDown)[0];
    let tile = *g.tile(1, column);
    assert!((tile.origin[2] - 1.6).abs() < 1e-6, "8 risers of 0.20 m");
    let mut data = Data::new(&model);
    let q = data.qpos_mut();
    q[0] = tile.origin[0];
    q[1] = tile.origin[1];
    q[2] = tile.origin[2] + 0.15;
    for _ in 0..1000 {
        data.step(&model).unwrap();
    }
    let z = data.qpos()[2];
    assert!(
        (z - (tile.origin[2] + 0.1)).abs() < 5e-3,
        "box centre at {z}, terrain {}",
        tile.origin[2]
    );
}

#[test]
fn mujoco_scene_errors_are_clear() {
    let g = grid("flat.toml", &[], 0);
    // Two planes, neither named "floor": refused, naming both.
    let two = "<mujoco><worldbody><geom name=\"a\" type=\"plane\" size=\"1 1 1\"/><geom name=\"b\" type=\"plane\" size=\"1 1 1\"/></worldbody></mujoco>";
    let e = terrain_model(two, &g, Path::new("x.xml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("x.xml") && e.contains("\"a\"") && e.contains("\"b\""),
        "{e}"
    );
    let tilted = "<mujoco><worldbody><geom type=\"plane\" size=\"1 1 1\" euler=\"0.1 0 0\"/></worldbody></mujoco>";
    let e = terrain_model(tilted, &g, Path::new("x.xml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("rotated"), "{e}");
    let raised = "<mujoco><worldbody><geom type=\"plane\" size=\"1 1 1\" pos=\"0 0 0.3\"/></worldbody></mujoco>";
    let e = terrain_model(raised, &g, Path::new("x.xml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("origin"), "{e}");
    // No plane at all: a terrain geom is added.
    let bare = "<mujoco><worldbody><body><freejoint/><geom type=\"sphere\" size=\"0.1\"/></body></worldbody></mujoco>";
    let (model, handle) = terrain_model(bare, &g, Path::new("bare.xml")).unwrap();
    assert_eq!(model.name(ObjKind::Geom, handle.geom), Some("terrain"));
    // A grid whose heights exceed the compiled range is refused.
    let (mut model, handle) = terrain_model(&box_scene(), &g, Path::new("flat")).unwrap();
    let bigger = grid(
        "flat.toml",
        &["proportions={slope=1.0}", "slope.angle_deg=[10.0, 10.0]"],
        0,
    );
    let e = write_heights(&mut model, handle, &bigger).unwrap_err();
    assert!(matches!(e, TerrainError::Hfield { .. }), "{e}");
}

#[test]
fn scan_of_a_known_ramp_equals_the_analytic_values() {
    let g = grid(
        "curriculum.toml",
        &[
            "levels=1",
            "columns=1",
            "proportions={slope=1.0}",
            "slope.angle_deg=[20.0, 20.0]",
        ],
        5,
    );
    let tile = *g.tile(0, 0);
    let grade = 20f64.to_radians().tan();
    let sign = if tile.origin[2] > 0.0 { 1.0 } else { -1.0 };
    // On the -x face the surface is z = sign * grade * (x - x_corner).
    let ramp = |x: f64| sign * grade * (x - tile.corner[0]);
    let base = [tile.corner[0] + 1.25, tile.corner[1] + 4.0, 0.9];
    let scan = HeightScan::new(&ScanConfig::default());
    assert_eq!(scan.len(), 187);
    assert_eq!(scan.points()[0], [-0.8, -0.5]);
    assert_eq!(scan.points()[1], [-0.8, -0.4]);
    let mut out = vec![0.0f32; 187];
    for yaw in [0.0, 0.7, std::f64::consts::FRAC_PI_2, -2.5] {
        scan.scan(&g, base, yaw, &mut out);
        let (s, c) = f64::sin_cos(yaw);
        for (p, &v) in scan.points().iter().zip(&out) {
            let x = base[0] + c * p[0] - s * p[1];
            let want = base[2] - ramp(x);
            assert!(
                (v as f64 - want).abs() < 1e-5,
                "yaw {yaw} point {p:?}: {v} vs {want}"
            );
        }
    }
    // legged_gym's clip(base_z - 0.5 - h, -1, 1) * 5.
    let lg = HeightScan::new(&ScanConfig {
        mode: ScanMode::LeggedGym,
        ..ScanConfig::default()
    });
    lg.scan(&g, base, 0.0, &mut out);
    for (p, &v) in lg.points().iter().zip(&out) {
        let want = ((base[2] - 0.5 - ramp(base[0] + p[0])).clamp(-1.0, 1.0)) * 5.0;
        assert!((v as f64 - want).abs() < 1e-4, "{p:?}: {v} vs {want}");
    }
}

/// Golden checksum of the curriculum preset at seed 0: any change to the generators shows here
/// (update it deliberately, with the reason in the commit).
const GOLDEN_CURRICULUM_SEED0: u64 = 0xd2ba_b6fb_b3be_b0f3;

#[test]
fn generation_is_deterministic_for_any_thread_count() {
    let cfg = preset("curriculum.toml", &[]);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let a = one.install(|| HeightGrid::generate(&cfg, 0).unwrap());
    let b = three.install(|| HeightGrid::generate(&cfg, 0).unwrap());
    assert!(
        a.heights() == b.heights(),
        "thread count changed the heights"
    );
    assert_eq!(
        a.checksum(),
        GOLDEN_CURRICULUM_SEED0,
        "got {:#x}",
        a.checksum()
    );
    let c = HeightGrid::generate(&cfg, 1).unwrap();
    assert_ne!(c.checksum(), a.checksum(), "the seed must matter");
}

fn curriculum(rule: PromotionRule, envs: usize) -> (Curriculum, HeightGrid) {
    let g = grid("curriculum.toml", &["levels=4"], 0);
    let cfg = CurriculumConfig {
        rule,
        ..CurriculumConfig::default()
    };
    (Curriculum::new(&cfg, &g, envs, 9), g)
}

#[test]
fn curriculum_distance_rule() {
    let (mut c, g) = curriculum(PromotionRule::Distance, 12);
    assert!((0..12).all(|e| c.cell(e).level == 0));
    assert_eq!(c.cell(0).column, 0);
    assert_eq!(c.cell(11).column, 5);
    let far = ResetStats {
        distance: 4.5,
        commanded_distance: 10.0,
        tracking: 0.0,
        ..ResetStats::default()
    };
    let short = ResetStats {
        distance: 1.0,
        commanded_distance: 10.0,
        tracking: 1.0,
        ..ResetStats::default()
    };
    let fine = ResetStats {
        distance: 3.0,
        commanded_distance: 4.0,
        tracking: 0.0,
        ..ResetStats::default()
    };
    assert_eq!(c.update(0, &far), Move::Up);
    assert_eq!(c.update(0, &far), Move::Up);
    assert_eq!(c.cell(0).level, 2);
    assert_eq!(c.origin(0), g.tile(2, 0).origin);
    assert_eq!(c.update(0, &short), Move::Down);
    assert_eq!(c.update(0, &fine), Move::Stay);
    assert_eq!(c.cell(0).level, 1);
    assert_eq!(c.update(1, &short), Move::Stay, "level 0 cannot go down");
}

#[test]
fn curriculum_tracking_rule_wraps_past_the_top() {
    let (mut c, _) = curriculum(PromotionRule::Tracking, 60);
    let good = ResetStats {
        tracking: 0.9,
        ..ResetStats::default()
    };
    let bad = ResetStats {
        tracking: 0.1,
        ..ResetStats::default()
    };
    let meh = ResetStats {
        tracking: 0.6,
        ..ResetStats::default()
    };
    for _ in 0..3 {
        assert_eq!(c.update(0, &good), Move::Up);
    }
    assert_eq!(c.cell(0).level, 3);
    assert!(!c.constant_yaw(0));
    assert_eq!(c.update(0, &good), Move::Wrapped);
    assert!(c.cell(0).level < 4);
    assert_eq!(c.cell(0).column, 0, "the type stays");
    assert!(c.constant_yaw(0), "constant yaw after mastering the top");
    assert_eq!(c.update(5, &bad), Move::Stay);
    assert_eq!(c.update(5, &meh), Move::Stay);
    // Mean level per type: envs 0..10 are on the first column (slope).
    for e in 0..10 {
        c.update(e, &good);
    }
    let per = c.mean_level_per_type();
    assert_eq!(per.len(), 6);
    assert_eq!(per[0].kind, TerrainType::Slope);
    assert_eq!(per[0].envs, 10);
    assert!(per[0].mean_level > 0.5);
    assert_eq!(per[5].mean_level, 0.0);
}

#[test]
fn curriculum_tracking_rule_with_a_progress_gate() {
    let g = grid("curriculum.toml", &["levels=4"], 0);
    let cfg = CurriculumConfig {
        rule: PromotionRule::Tracking,
        progress_gate: 0.5,
        ..CurriculumConfig::default()
    };
    let mut c = Curriculum::new(&cfg, &g, 4, 9);
    let stats = |tracking, progress| ResetStats {
        tracking,
        progress,
        ..ResetStats::default()
    };
    assert_eq!(c.update(0, &stats(0.9, 0.9)), Move::Up);
    assert_eq!(c.update(0, &stats(0.9, 0.9)), Move::Up);
    // A robot that stood still most of the episode under a slow command can still track well
    // (|v_cmd| = 0.2 m/s standing: exp(-0.04 / 0.25) = 0.85): not a promotion, a demotion.
    assert_eq!(c.update(0, &stats(0.85, 0.2)), Move::Down);
    // A middling score, which alone stays, goes down short of the gate.
    assert_eq!(c.update(0, &stats(0.6, 0.2)), Move::Down);
    assert_eq!(c.update(0, &stats(0.6, 0.7)), Move::Stay);
    assert_eq!(c.cell(0).level, 0);
    // Without the gate (the paper's rule) the same stall is promoted.
    let paper_rule = CurriculumConfig {
        progress_gate: 0.0,
        ..cfg.clone()
    };
    let mut paper = Curriculum::new(&paper_rule, &g, 4, 9);
    assert_eq!(paper.update(0, &stats(0.85, 0.2)), Move::Up);
    // The gate is a fraction: refused outside [0, 1], naming the key.
    let bad = CurriculumConfig {
        progress_gate: 1.5,
        ..cfg
    };
    let err = bad
        .validate(std::path::Path::new("t.toml"), 4)
        .unwrap_err()
        .to_string();
    assert!(err.contains("curriculum.progress_gate"), "{err}");
}

#[test]
fn progress_counts_only_the_speed_made_good_along_the_command() {
    use gaitforge::terrain::progress_along_command as p;
    // Values by hand: speed |(0.3, 0.4)| = 0.5; the velocity's projection on the command.
    assert_eq!(p([0.3, 0.4, 0.1], [0.3, 0.4, 0.0]), [0.5, 0.5]);
    assert_eq!(
        p([0.3, 0.4, 0.0], [0.6, 0.8, 0.0]),
        [0.5, 0.5],
        "faster is capped"
    );
    assert_eq!(
        p([0.5, 0.0, 0.0], [-0.2, 0.3, 0.0]),
        [0.5, 0.0],
        "backward counts 0"
    );
    let [s, m] = p([0.0, 0.4, 0.0], [0.1, 0.2, 0.0]);
    assert_eq!(s, 0.4);
    assert!((m - 0.2).abs() < 1e-15);
    assert_eq!(
        p([0.0, 0.0, 0.5], [0.1, 0.0, 0.0]),
        [0.0, 0.0],
        "a turn in place asks nothing"
    );
}

#[test]
fn curriculum_randomness_is_per_env() {
    // Wrapping draws from the env's own stream: the order of resets does not matter.
    let good = ResetStats {
        tracking: 1.0,
        ..ResetStats::default()
    };
    let run = |order: &[usize]| {
        let (mut c, _) = curriculum(PromotionRule::Tracking, 8);
        for _ in 0..20 {
            for &e in order {
                c.update(e, &good);
            }
        }
        (0..8).map(|e| c.cell(e)).collect::<Vec<_>>()
    };
    assert_eq!(
        run(&[0, 1, 2, 3, 4, 5, 6, 7]),
        run(&[7, 3, 5, 1, 0, 2, 6, 4])
    );
}

#[test]
fn png_renders() {
    let g = grid("stairs_eval.toml", &[], 0);
    let path = std::env::temp_dir().join(format!("gaitforge-terrain-{}.png", std::process::id()));
    let (w, h) = gaitforge::terrain::render_png(
        &g,
        &path,
        &gaitforge::terrain::PngOptions {
            metres_per_pixel: 0.05,
            title: "test".into(),
        },
    )
    .unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    assert_eq!(
        (reader.info().width as usize, reader.info().height as usize),
        (w, h)
    );
    let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut rgb).unwrap();
    // The title "test" is white text at the top left on the dark background ([28, 28, 32]):
    // its strip (rows 0..30, columns 0..60) holds bright glyph pixels, the strip's right end
    // (columns w - 30 .. w) none.
    let bright = |x0: usize, x1: usize| {
        (0..30)
            .flat_map(|y| (x0..x1).map(move |x| 3 * (y * w + x)))
            .filter(|&i| rgb[i] > 200 && rgb[i + 1] > 200 && rgb[i + 2] > 200)
            .count()
    };
    assert!(bright(0, 60) > 20, "title pixels {}", bright(0, 60));
    assert_eq!(bright(w - 30, w), 0);
    std::fs::remove_file(&path).ok();
}

/// Every shipped robot's floor becomes the terrain; each stands under PD on a stairs-down
/// platform 1.6 m up, and straddling a 0.20 m riser, without contact overflow or instability.
#[test]
fn shipped_robots_stand_on_the_terrain() {
    use gaitforge::control::PdController;
    use gaitforge::mj::Warning;
    use gaitforge::robot::{Robot, RobotConfig, robot_config_path};
    let g = grid(
        "curriculum.toml",
        &["levels=2", "columns=1", "proportions={stairs_down=1.0}"],
        0,
    );
    let tile = *g.tile(1, 0);
    assert!((tile.origin[2] - 1.6).abs() < 1e-6);
    for name in ["hexapod", "go1", "go2", "b2"] {
        let config_path = robot_config_path(name);
        let config = RobotConfig::from_path(&config_path).unwrap();
        let mjcf_path = config.resolve_mjcf(&config_path);
        let (model, _) = terrain_model_from_path(&mjcf_path, &g).unwrap();
        let robot = Robot::from_parts(config, config_path, mjcf_path, model).unwrap();
        let model = &robot.model;
        let pd = PdController::nominal(&robot);
        let target = robot.config.base_height_target;
        // (x, ground under the base): the platform centre, then the first riser of the tile
        // (0 m below it, 0.2 m above it) under the middle of the body.
        let riser_x = tile.corner[0] + 0.30;
        for (what, x, ground) in [
            ("platform", tile.origin[0], tile.origin[2]),
            ("riser", riser_x, 0.2),
        ] {
            let mut data = Data::new(model);
            robot.place_standing(&mut data, [x, tile.origin[1]], ground);
            let steps = (2.0 / model.timestep()).round() as usize;
            for _ in 0..steps {
                pd.apply(&robot, &robot.config.nominal_pose, &mut data);
                data.step(model).unwrap();
            }
            let base = robot.base_position(&data);
            let above = base[2] - g.height(base[0], base[1]);
            assert_eq!(
                data.warning_count(Warning::BadQacc),
                0,
                "{name} on the {what}: unstable"
            );
            assert_eq!(
                data.warning_count(Warning::ContactFull),
                0,
                "{name} on the {what}: contacts overflow"
            );
            assert_eq!(
                data.warning_count(Warning::ConstraintFull),
                0,
                "{name} on the {what}: constraints overflow"
            );
            if what == "platform" {
                assert!(
                    (above - target).abs() < 0.05 * target,
                    "{name}: base {above:.3} m above the platform, target {target}"
                );
            } else {
                assert!(
                    above > 0.5 * target,
                    "{name}: base only {above:.3} m above the terrain on the riser"
                );
            }
        }
    }
}
