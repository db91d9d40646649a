//! `gaitforge robots`: list the built-in robots and validate their configs, or check one.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::args::ColliderArg;
use crate::control::PdController;
use crate::mj::Data;
use crate::robot::{Robot, builtin_robot_configs};

#[derive(Debug, Args)]
pub struct RobotsArgs {
    /// Validate this robot TOML against its MJCF instead of listing the built-in robots.
    #[arg(long, value_name = "PATH.toml")]
    pub check: Option<PathBuf>,
    /// Also hold each robot's nominal pose under PD control on flat ground for this many
    /// seconds and report its base height and tilt.
    #[arg(long, value_name = "SECONDS")]
    pub simulate: Option<f64>,
    // With --simulate: the terrain collider (default: each robot TOML's
    // `[terrain_contacts] collider`).
    #[command(flatten)]
    pub collider: ColliderArg,
}

pub fn run(args: RobotsArgs) -> anyhow::Result<ExitCode> {
    let paths = match &args.check {
        Some(path) => vec![path.clone()],
        None => builtin_robot_configs()?,
    };
    anyhow::ensure!(
        !paths.is_empty(),
        "no robot configs found in configs/robots/"
    );
    let mut failed = 0;
    println!(
        "{:<10} {:>4} {:>8} {:>5}  {:<28} config",
        "robot", "dof", "mass_kg", "feet", "mjcf"
    );
    for path in &paths {
        match Robot::load(path) {
            Ok(mut robot) => {
                println!(
                    "{:<10} {:>4} {:>8.2} {:>5}  {:<28} {}",
                    robot.config.name,
                    robot.dof(),
                    robot.model.total_mass(),
                    robot.feet.len(),
                    robot.config.mjcf.display(),
                    path.display()
                );
                if let Some(seconds) = args.simulate {
                    robot
                        .use_terrain_collider(args.collider.resolve(&robot))
                        .with_context(|| format!("{}: terrain collider", path.display()))?;
                    let (height, tilt) = hold_stand(&robot, seconds)
                        .with_context(|| format!("{}: standing test", path.display()))?;
                    println!(
                        "           stood {seconds:.1} s: base height {height:.3} m (target {:.3}), max roll/pitch {tilt:.2} deg",
                        robot.config.base_height_target
                    );
                }
            }
            Err(err) => {
                failed += 1;
                println!("INVALID    {}", path.display());
                eprintln!("error: {err}");
            }
        }
    }
    if failed > 0 {
        eprintln!(
            "{failed} of {} robot config(s) failed validation",
            paths.len()
        );
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

/// Final base height and largest roll/pitch (degrees) while holding the nominal pose.
fn hold_stand(robot: &Robot, seconds: f64) -> Result<(f64, f64), crate::mj::MjError> {
    let model = &robot.model;
    let pd = PdController::nominal(robot);
    let mut data = Data::new(model);
    robot.place_standing(&mut data, [0.0, 0.0], 0.0);
    let steps = (seconds / model.timestep()).round() as usize;
    let mut tilt: f64 = 0.0;
    for _ in 0..steps {
        pd.apply(robot, &robot.config.nominal_pose, &mut data);
        data.step(model)?;
        let (roll, pitch) = crate::math::roll_pitch(robot.base_quat(&data));
        tilt = tilt.max(roll.abs().max(pitch.abs()).to_degrees());
    }
    Ok((robot.base_position(&data)[2], tilt))
}
