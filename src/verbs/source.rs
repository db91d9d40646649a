use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::env::EnvConfig;
use crate::eval::{MarchPolicy, Policy, ZeroPolicy};
use crate::robot::{Robot, robot_config_path};

/// A policy ready to drive, with what it was trained for.
pub struct PolicySource {
    pub policy: Box<dyn Policy>,
    /// The robot TOML the policy drives.
    pub robot_config: PathBuf,
    /// The env config it was trained with: its observation layout and scales are the ones the
    /// policy expects. The verbs derive their single-env settings from it
    /// ([`crate::eval::evaluation_config`]).
    pub env: EnvConfig,
    /// A label for logs and file metadata (the checkpoint path, or the built-in's name).
    pub name: String,
}

/// Names `--policy` accepts besides a checkpoint.
pub const BUILTIN_POLICIES: [&str; 2] = ["zero", "march"];

/// A built-in fixed controller for `robot` (a name or a TOML path): `zero` stands still at
/// the nominal pose, `march` marches in place on the robot's gait clock (5 cm foot lift).
/// `None` for any other name (a checkpoint path, for the caller to load).
pub fn builtin_policy(name: &str, robot: &str) -> anyhow::Result<Option<PolicySource>> {
    if !BUILTIN_POLICIES.contains(&name) {
        return Ok(None);
    }
    let robot_config = robot_config_path(robot);
    let env = EnvConfig::default();
    let policy: Box<dyn Policy> = match name {
        "zero" => Box::new(ZeroPolicy),
        _ => {
            let r = Robot::load(&robot_config)
                .with_context(|| format!("built-in policy `{name}` for robot `{robot}`"))?;
            let dt = r.model.timestep() * env.decimation as f64;
            Box::new(
                MarchPolicy::new(&r, dt, 0.05)
                    .with_context(|| format!("posing robot `{robot}` for the march"))?,
            )
        }
    };
    Ok(Some(PolicySource {
        policy,
        robot_config,
        env,
        name: name.into(),
    }))
}

/// Parses `vx,vy,wz` (m/s, m/s, rad/s).
pub fn parse_command(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected vx,vy,wz (three numbers), got {s:?}"));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .map_err(|e| format!("{p:?} in {s:?}: {e}"))?;
        if !o.is_finite() {
            return Err(format!("{p:?} in {s:?} is not finite"));
        }
    }
    Ok(out)
}

/// A path as given if it exists, else the same path under the gaitforge source tree (so
/// `terrains/flat.toml` works from any folder), else as given.
pub fn resolve_path(p: &Path) -> PathBuf {
    if p.exists() || p.is_absolute() {
        return p.to_path_buf();
    }
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join(p);
    if shipped.exists() {
        shipped
    } else {
        p.to_path_buf()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_parse_with_signs_and_spaces() {
        assert_eq!(parse_command("0.5,0,0"), Ok([0.5, 0.0, 0.0]));
        assert_eq!(parse_command("-0.3, 0.1 ,-1"), Ok([-0.3, 0.1, -1.0]));
        assert!(parse_command("1,2").is_err());
        assert!(parse_command("a,0,0").is_err());
        assert!(parse_command("nan,0,0").is_err());
    }

    #[test]
    fn builtins_and_others() {
        assert!(
            builtin_policy("runs/x/ckpt.safetensors", "hexapod")
                .unwrap()
                .is_none()
        );
        let s = builtin_policy("march", "go1").unwrap().unwrap();
        assert_eq!(s.name, "march");
        assert!(s.robot_config.ends_with("go1.toml"));
    }
}
