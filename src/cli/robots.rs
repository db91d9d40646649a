//! `gaitforge robots`: list the built-in robots and validate their configs, check one (with a
//! standing test that judges), or draft a robot TOML from a published MJCF.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::args::ColliderArg;
use crate::env::DEFAULT_SIM_DT;
use crate::mj::Spec;
use crate::mj::{Data, ObjKind};
use crate::robot::{
    ActuatorClass, Applied, RadiusSource, Robot, builtin_robot_configs, draft_robot_toml,
    import_name,
};
use crate::terrain::{HeightGrid, TerrainConfig, terrain_model_from_spec};

#[derive(Debug, Args)]
pub struct RobotsArgs {
    /// Validate this robot TOML against its MJCF instead of listing the built-in robots, and
    /// report its actuators, feet, timestep and per-env memory.
    #[arg(long, value_name = "PATH.toml")]
    pub check: Option<PathBuf>,
    /// Also hold each robot's nominal pose on flat ground for this many seconds, report its
    /// base height and tilt, and fail when it falls (tilt > 30 degrees), sinks, or ends more
    /// than 10 % from `base_height_target`.
    #[arg(long, value_name = "SECONDS")]
    pub simulate: Option<f64>,
    /// With --check: size the per-env arena for this terrain preset (default: flat ground).
    #[arg(long, value_name = "PRESET.toml", requires = "check")]
    pub terrain: Option<PathBuf>,
    /// Draft a robot TOML from this MJCF (a robot file or a scene that includes one): joints,
    /// actuators, feet, keyframe, limits and gains read from the model, guesses marked.
    #[arg(long, value_name = "MODEL.xml", conflicts_with = "check")]
    pub import: Option<PathBuf>,
    /// With --import: where to write the draft (default: NAME.toml in the current folder).
    #[arg(long, value_name = "NAME.toml", requires = "import")]
    pub out: Option<PathBuf>,
    /// With --import: the robot's name (default: the file's stem, or its folder's name for a
    /// scene.xml).
    #[arg(long, requires = "import")]
    pub name: Option<String>,
    /// With --import: replace an existing file at --out.
    #[arg(long, requires = "import")]
    pub force: bool,
    // With --simulate: the terrain collider (default: each robot TOML's
    // `[terrain_contacts] collider`).
    #[command(flatten)]
    pub collider: ColliderArg,
}

pub fn run(args: RobotsArgs) -> anyhow::Result<ExitCode> {
    if let Some(model) = &args.import {
        return import(&args, model);
    }
    let paths = match &args.check {
        Some(path) => vec![path.clone()],
        None => builtin_robot_configs()?,
    };
    anyhow::ensure!(
        !paths.is_empty(),
        "no robot configs found in configs/robots/"
    );
    if let Some(s) = args.simulate {
        anyhow::ensure!(
            s.is_finite() && s > 0.0,
            "--simulate: {s} is not a positive number of seconds"
        );
    }
    let mut failed = 0;
    println!(
        "{:<10} {:>4} {:>8} {:>5}  {:<28} config",
        "robot", "dof", "mass_kg", "feet", "mjcf"
    );
    for path in &paths {
        let mut robot = match Robot::load(path) {
            Ok(robot) => robot,
            Err(err) => {
                failed += 1;
                println!("INVALID    {}", path.display());
                eprintln!("error: {err}");
                continue;
            }
        };
        println!(
            "{:<10} {:>4} {:>8.2} {:>5}  {:<28} {}",
            robot.config.name,
            robot.dof(),
            robot.model.total_mass(),
            robot.feet.len(),
            robot.config.mjcf.display(),
            path.display()
        );
        if args.check.is_some() {
            report(&robot, args.terrain.as_deref())
                .with_context(|| format!("{}: memory report", path.display()))?;
        }
        if let Some(seconds) = args.simulate {
            let mjcf_dt = robot.model.timestep();
            robot.set_timestep(DEFAULT_SIM_DT);
            robot
                .use_terrain_collider(args.collider.resolve(&robot))
                .with_context(|| format!("{}: terrain collider", path.display()))?;
            let stand = robot
                .hold_stand(seconds)
                .with_context(|| format!("{}: standing test", path.display()))?;
            println!(
                "           stood {seconds:.1} s at dt {DEFAULT_SIM_DT} s (MJCF {mjcf_dt} s): base height {:.3} m (target {:.3}, {:+.1} %), max roll/pitch {:.2} deg",
                stand.final_height,
                stand.target,
                100.0 * stand.height_error(),
                stand.max_tilt_deg
            );
            if let Err(reason) = stand.verdict() {
                failed += 1;
                println!("FAILED     {}: {reason}", path.display());
            }
        }
    }
    if failed > 0 {
        eprintln!("{failed} of {} robot config(s) failed", paths.len());
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

/// The `--check` details: actuation, feet, timestep and per-env memory.
fn report(robot: &Robot, terrain: Option<&Path>) -> anyhow::Result<()> {
    let m = &robot.model;
    let (mut kept, mut converted, mut servos) = (0, Vec::new(), 0);
    for a in &robot.actuation {
        match a {
            Applied::Kept => kept += 1,
            Applied::Converted(c) => converted.push(*c),
            Applied::Servo { .. } => servos += 1,
        }
    }
    let mut parts = Vec::new();
    if kept > 0 {
        parts.push(format!("{kept} torque motor(s) as written"));
    }
    let pos: Vec<(f64, f64)> = converted
        .iter()
        .filter_map(|c| match c {
            ActuatorClass::PositionServo { kp, kv } => Some((*kp, *kv)),
            ActuatorClass::Motor { .. } => None,
        })
        .collect();
    if !pos.is_empty() {
        parts.push(format!(
            "{} position servo(s) converted to torque motors (MJCF kp {}, kv {})",
            pos.len(),
            pos[0].0,
            pos[0].1
        ));
    }
    let scaled = converted.len() - pos.len();
    if scaled > 0 {
        parts.push(format!(
            "{scaled} motor(s) with a gain or gear other than 1 rebuilt as unit torque motors"
        ));
    }
    if servos > 0 {
        parts.push(format!(
            "{servos} position servo(s) driven with joint targets"
        ));
    }
    println!(
        "           actuation {:?}: {}",
        robot.config.actuation,
        parts.join("; ")
    );
    for (name, f) in robot.config.feet.iter().zip(&robot.foot_details) {
        let how = match f.radius_source {
            RadiusSource::Shape => format!("{} radius", m.geom_kind(f.geom).label()),
            RadiusSource::BoundingSphere => {
                format!("{} bounding sphere", m.geom_kind(f.geom).label())
            }
            RadiusSource::Config => "foot_radius".into(),
        };
        println!(
            "           foot {name:?}: {} -> geom {:?} on body {:?}, radius {:.4} m ({how})",
            f.named.label(),
            m.name(ObjKind::Geom, f.geom).unwrap_or("unnamed"),
            m.name(ObjKind::Body, f.body).unwrap_or("unnamed"),
            f.radius
        );
    }
    println!(
        "           timestep: MJCF {} s; training uses env.sim_dt ({DEFAULT_SIM_DT} s by default)",
        m.timestep()
    );
    let (geoms, meshes) = Spec::from_path(&robot.mjcf_path)?.strip_visual_geoms()?;
    if geoms + meshes > 0 {
        println!(
            "           visual only: {geoms} geom(s) and {meshes} mesh(es) left out of the simulated model"
        );
    }
    let grid = match terrain {
        None => None,
        Some(preset) => {
            let cfg = TerrainConfig::from_path(preset)?;
            Some(HeightGrid::generate(&cfg, cfg.seed)?)
        }
    };
    let model = match &grid {
        None => m.clone(),
        Some(grid) => terrain_model_from_spec(crate::robot::scene_spec(&robot.mjcf_path)?, grid)?.0,
    };
    let mut sized = Robot::from_parts(
        robot.config.clone(),
        robot.config_path.clone(),
        robot.mjcf_path.clone(),
        model,
    )?;
    sized.set_timestep(DEFAULT_SIM_DT);
    sized.use_terrain_collider(sized.config.terrain_contacts.collider)?;
    let arena = sized.size_arena(grid.as_ref())?;
    let data = Data::new(&sized.model);
    println!(
        "           arena on {}: {arena}; mjData {:.0} KiB per env, model {:.0} KiB (shared)",
        terrain.map_or("flat ground".into(), |p| p.display().to_string()),
        data.bytes() as f64 / 1024.0,
        sized.model.bytes() as f64 / 1024.0
    );
    Ok(())
}

fn import(args: &RobotsArgs, model: &Path) -> anyhow::Result<ExitCode> {
    let absolute = model
        .canonicalize()
        .with_context(|| format!("{}: cannot read the model", model.display()))?;
    let name = import_name(&absolute, args.name.as_deref());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{name}.toml")));
    anyhow::ensure!(
        args.force || !out.exists(),
        "{} exists: give --force to replace it, or another --out",
        out.display()
    );
    // The TOML names the model relative to its own folder when it can, so the pair can move.
    let out_dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let key = out_dir
        .canonicalize()
        .ok()
        .and_then(|dir| relative_path(&dir, &absolute))
        .unwrap_or_else(|| absolute.clone());
    let draft = draft_robot_toml(&absolute, &key, Some(&name))?;
    crate::atomic_write::write_atomic(&out, draft.text.as_bytes())
        .with_context(|| format!("writing {}", out.display()))?;
    println!(
        "wrote {} ({} joints, {} feet, gait {})",
        out.display(),
        draft.config.joints.len(),
        draft.config.feet.len(),
        draft.config.gait.name
    );
    for g in &draft.guesses {
        println!("  GUESS {g}");
    }
    println!(
        "next: gaitforge robots --check {} --simulate 5",
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `target` relative to folder `from` (both absolute), when they share a root.
fn relative_path(from: &Path, target: &Path) -> Option<PathBuf> {
    let from: Vec<_> = from.components().collect();
    let to: Vec<_> = target.components().collect();
    let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return None;
    }
    let mut out = PathBuf::new();
    for _ in common..from.len() {
        out.push("..");
    }
    for c in &to[common..] {
        out.push(c);
    }
    Some(out)
}
