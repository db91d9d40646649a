use std::path::{Path, PathBuf};

use super::actuation::{Actuation, Applied, apply};
use super::feet::{Foot, resolve_foot};
use super::{RobotConfig, RobotError};
use crate::mj::{ActuatorTrn, Data, JointKind, Model, ObjKind, Spec};

/// One actuated joint, resolved to model indices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSlot {
    pub id: usize,
    pub qpos_adr: usize,
    pub dof_adr: usize,
    /// Limits, rad, when the joint has them.
    pub range: Option<(f64, f64)>,
}

/// A robot config matched against its compiled model: every name resolved once to indices.
#[derive(Debug)]
pub struct Robot {
    pub config: RobotConfig,
    pub config_path: PathBuf,
    pub mjcf_path: PathBuf,
    pub model: Model,
    pub base_body: usize,
    /// qpos address of the base free joint (3 position + 4 quaternion values).
    pub root_qpos_adr: usize,
    /// dof address of the base free joint (3 linear + 3 angular values).
    pub root_dof_adr: usize,
    /// Actuated joints in action order.
    pub joints: Vec<JointSlot>,
    /// Actuator ids in action order.
    pub actuators: Vec<usize>,
    /// What the `actuation` key did to each actuator, action order.
    pub actuation: Vec<Applied>,
    /// Foot collision geom ids.
    pub feet: Vec<usize>,
    /// Bodies carrying the foot geoms.
    pub foot_bodies: Vec<usize>,
    /// Each foot as resolved: where its position and velocity are read, what its name
    /// matched, how its radius was found.
    pub foot_details: Vec<Foot>,
    pub penalized_bodies: Vec<usize>,
    pub termination_bodies: Vec<usize>,
    /// Gait groups as indices into `feet`.
    pub gait_groups: Vec<Vec<usize>>,
    /// Contact radius of each foot: sphere size plus contact margin, m.
    pub foot_radii: Vec<f64>,
    /// Base height at which the nominal pose's lowest foot just touches flat ground, m.
    pub spawn_height: f64,
}

impl Robot {
    /// Loads the TOML at `config_path` and its MJCF, then validates one against the other.
    pub fn load(config_path: impl AsRef<Path>) -> Result<Robot, RobotError> {
        let config_path = config_path.as_ref();
        let config = RobotConfig::from_path(config_path)?;
        let mjcf_path = config.resolve_mjcf(config_path);
        let model = flat_scene(&mjcf_path).map_err(|source| RobotError::Model {
            config: config_path.to_path_buf(),
            source,
        })?;
        Robot::from_parts(config, config_path.to_path_buf(), mjcf_path, model)
    }

    /// Matches an already compiled model (say, the robot plus a terrain) with a config.
    pub fn from_parts(
        config: RobotConfig,
        config_path: PathBuf,
        mjcf_path: PathBuf,
        model: Model,
    ) -> Result<Robot, RobotError> {
        let cx = Resolver {
            config_path: &config_path,
            mjcf_path: &mjcf_path,
            model: &model,
        };
        let n = config.joints.len();
        if !config.actuators.is_empty() {
            cx.same_len("actuators", config.actuators.len(), n)?;
        }
        cx.same_len("nominal_pose", config.nominal_pose.len(), n)?;
        cx.same_len("torque_limits", config.torque_limits.len(), n)?;
        if !config.foot_sites.is_empty() {
            cx.same_len("foot_sites", config.foot_sites.len(), config.feet.len())?;
        }
        if let Some(r) = config.foot_radius
            && !(r.is_finite() && r > 0.0)
        {
            return Err(cx.invalid("foot_radius", format!("must be positive, got {r}")));
        }
        if n == 0 {
            return Err(cx.invalid("joints", "lists no joints".into()));
        }
        if config.feet.is_empty() {
            return Err(cx.invalid("feet", "lists no feet".into()));
        }
        for (key, value) in [
            ("kp", config.kp),
            ("kd", config.kd),
            ("action_scale", config.action_scale),
            ("base_height_target", config.base_height_target),
            ("gait.frequency", config.gait.frequency),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(cx.invalid(key, format!("must be positive, got {value}")));
            }
        }
        if let Some(t) = config
            .torque_limits
            .iter()
            .find(|t| !(t.is_finite() && **t > 0.0))
        {
            return Err(cx.invalid("torque_limits", format!("must be positive, got {t}")));
        }
        if !(config.gait.duty > 0.0 && config.gait.duty < 1.0) {
            return Err(cx.invalid(
                "gait.duty",
                format!("must be in (0, 1), got {}", config.gait.duty),
            ));
        }

        let base_body = cx.id("base_body", ObjKind::Body, &config.base_body)?;
        let root_joint = (0..model.njnt())
            .find(|&j| {
                model.jnt_bodyid()[j] as usize == base_body
                    && model.joint_kind(j) == JointKind::Free
            })
            .ok_or_else(|| {
                cx.invalid(
                    "base_body",
                    format!("body {:?} has no free joint", config.base_body),
                )
            })?;

        let mut joints = Vec::with_capacity(n);
        for (i, name) in config.joints.iter().enumerate() {
            let id = cx.id("joints", ObjKind::Joint, name)?;
            let kind = model.joint_kind(id);
            if !matches!(kind, JointKind::Hinge | JointKind::Slide) {
                return Err(
                    cx.invalid("joints", format!("joint {name:?} is {kind:?}, not a hinge"))
                );
            }
            let range = model.joint_range(id);
            if let Some((lo, hi)) = range {
                let q0 = config.nominal_pose[i];
                if q0 < lo || q0 > hi {
                    return Err(cx.invalid(
                        "nominal_pose",
                        format!("{q0} for joint {name:?} is outside its range [{lo}, {hi}]"),
                    ));
                }
            }
            joints.push(JointSlot {
                id,
                qpos_adr: model.jnt_qposadr()[id] as usize,
                dof_adr: model.jnt_dofadr()[id] as usize,
                range,
            });
        }

        let mut actuators = Vec::with_capacity(n);
        for (i, slot) in joints.iter().enumerate() {
            let joint = &config.joints[i];
            let id = match config.actuators.get(i) {
                Some(name) => {
                    let id = cx.id("actuators", ObjKind::Actuator, name)?;
                    let a = model.actuator(id);
                    if a.trn != ActuatorTrn::Joint || a.target != slot.id {
                        return Err(cx.invalid(
                            "actuators",
                            format!(
                                "actuator {name:?} does not drive joint {joint:?} (position {i} of `joints`)"
                            ),
                        ));
                    }
                    id
                }
                None => cx.joint_actuator(slot.id, joint)?,
            };
            actuators.push(id);
        }
        let mut model = model;
        let mut actuation = Vec::with_capacity(n);
        for (i, &id) in actuators.iter().enumerate() {
            let applied = apply(&mut model, id, config.actuation, config.torque_limits[i])
                .map_err(|reason| RobotError::Invalid {
                    config: config_path.clone(),
                    key: "actuation",
                    reason: format!(
                        "actuator {} of joint {:?} in {}: {reason}",
                        model
                            .name(ObjKind::Actuator, id)
                            .map_or_else(|| format!("number {id}"), |n| format!("{n:?}")),
                        config.joints[i],
                        mjcf_path.display()
                    ),
                })?;
            actuation.push(applied);
        }
        let cx = Resolver {
            config_path: &config_path,
            mjcf_path: &mjcf_path,
            model: &model,
        };

        let foot_sites = cx.ids("foot_sites", ObjKind::Site, &config.foot_sites)?;
        let mut foot_details = Vec::with_capacity(config.feet.len());
        for (i, name) in config.feet.iter().enumerate() {
            let foot = resolve_foot(&model, name, foot_sites.get(i).copied(), config.foot_radius)
                .map_err(|reason| RobotError::Invalid {
                config: config_path.clone(),
                key: "feet",
                reason: format!("{reason} ({})", mjcf_path.display()),
            })?;
            foot_details.push(foot);
        }
        let feet: Vec<usize> = foot_details.iter().map(|f| f.geom).collect();
        let foot_bodies = foot_details.iter().map(|f| f.body).collect();
        if let Some(dup) = (1..feet.len()).find(|&i| feet[..i].contains(&feet[i])) {
            return Err(cx.invalid(
                "feet",
                format!(
                    "{:?} resolves to the same collision geom as an earlier foot",
                    config.feet[dup]
                ),
            ));
        }
        let penalized_bodies = cx.ids(
            "penalized_contact_bodies",
            ObjKind::Body,
            &config.penalized_contact_bodies,
        )?;
        let termination_bodies = cx.ids(
            "termination_contact_bodies",
            ObjKind::Body,
            &config.termination_contact_bodies,
        )?;

        let gait = &config.gait;
        cx.same_len("gait.offsets", gait.offsets.len(), gait.groups.len())?;
        let mut gait_groups = Vec::with_capacity(gait.groups.len());
        let mut seen = vec![false; config.feet.len()];
        for group in &gait.groups {
            let mut members = Vec::with_capacity(group.len());
            for foot in group {
                let index = config.feet.iter().position(|f| f == foot).ok_or_else(|| {
                    cx.invalid("gait.groups", format!("{foot:?} is not one of `feet`"))
                })?;
                if std::mem::replace(&mut seen[index], true) {
                    return Err(cx.invalid("gait.groups", format!("{foot:?} is in two groups")));
                }
                members.push(index);
            }
            gait_groups.push(members);
        }
        if let Some(missing) = seen.iter().position(|s| !s) {
            return Err(cx.invalid(
                "gait.groups",
                format!("foot {:?} is in no group", config.feet[missing]),
            ));
        }
        if let Some(o) = gait.offsets.iter().find(|o| !(0.0..1.0).contains(*o)) {
            return Err(cx.invalid("gait.offsets", format!("{o} is not in [0, 1)")));
        }

        let foot_radii: Vec<f64> = foot_details.iter().map(|f| f.radius).collect();
        let mut robot = Robot {
            root_qpos_adr: model.jnt_qposadr()[root_joint] as usize,
            root_dof_adr: model.jnt_dofadr()[root_joint] as usize,
            config,
            config_path,
            mjcf_path,
            model,
            base_body,
            joints,
            actuators,
            actuation,
            feet,
            foot_bodies,
            foot_details,
            penalized_bodies,
            termination_bodies,
            gait_groups,
            foot_radii,
            spawn_height: 0.0,
        };
        robot.spawn_height = robot.touchdown_height();
        Ok(robot)
    }

    /// Base height that puts the lowest foot of the nominal pose on z = 0 (feet rigid, level
    /// base), so a reset starts touching the ground instead of embedded in it.
    fn touchdown_height(&self) -> f64 {
        let mut data = Data::new(&self.model);
        self.place_at(&mut data, [0.0, 0.0, 0.0]);
        self.feet
            .iter()
            .zip(&self.foot_radii)
            .map(|(&g, r)| r - data.geom_xpos()[g][2])
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Number of actuated joints (the action dimension).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Puts the robot at the nominal pose, level and at rest, with its feet touching the
    /// ground at height `ground` (world z), and recomputes derived quantities.
    pub fn place_standing(&self, data: &mut Data, xy: [f64; 2], ground: f64) {
        self.place_at(data, [xy[0], xy[1], ground + self.spawn_height]);
    }

    /// Nominal pose with the base at `base` (world), level, at rest.
    pub fn place_at(&self, data: &mut Data, base: [f64; 3]) {
        self.place_at_in(&self.model, data, base);
    }

    /// [`Robot::place_at`] with a copy of the robot's model (a randomized or resized one):
    /// `data` must have been made for `model`.
    pub fn place_at_in(&self, model: &Model, data: &mut Data, base: [f64; 3]) {
        data.reset(model);
        let qpos = data.qpos_mut();
        let r = self.root_qpos_adr;
        qpos[r..r + 7].copy_from_slice(&[base[0], base[1], base[2], 1.0, 0.0, 0.0, 0.0]);
        for (slot, q0) in self.joints.iter().zip(&self.config.nominal_pose) {
            qpos[slot.qpos_adr] = *q0;
        }
        // A fatal MuJoCo error leaves the block marked for reset; its next step reports it.
        let _ = data.forward(model);
    }

    /// Foot `i`'s position (world), m, from the last forward pass.
    pub fn foot_position(&self, data: &Data, i: usize) -> [f64; 3] {
        let p = self.foot_details[i].point;
        match p.kind {
            ObjKind::Site => data.site_xpos()[p.id],
            _ => data.geom_xpos()[p.id],
        }
    }

    /// Foot `i`'s linear velocity (world), m/s.
    pub fn foot_velocity(&self, data: &Data, i: usize) -> [f64; 3] {
        let p = self.foot_details[i].point;
        let v = data.object_velocity(&self.model, p.kind, p.id, false);
        [v[3], v[4], v[5]]
    }

    /// Sets the simulation timestep; when it differs from the model's, returns the one-line
    /// notice to print.
    pub fn set_timestep(&mut self, dt: f64) -> Option<String> {
        let old = self.model.timestep();
        if old == dt {
            return None;
        }
        self.model.set_timestep(dt);
        Some(format!(
            "{}: timestep {old} s replaced by the config's {dt} s (env.sim_dt)",
            self.mjcf_path.display()
        ))
    }

    /// Whether the policy's targets go to the model's own servos instead of the PD law.
    pub fn drives_servos(&self) -> bool {
        self.config.actuation == Actuation::Servo
    }

    /// Base position (world), m.
    pub fn base_position(&self, data: &Data) -> [f64; 3] {
        let q = &data.qpos()[self.root_qpos_adr..self.root_qpos_adr + 3];
        [q[0], q[1], q[2]]
    }

    /// Base orientation quaternion (w, x, y, z).
    pub fn base_quat(&self, data: &Data) -> [f64; 4] {
        let q = &data.qpos()[self.root_qpos_adr + 3..self.root_qpos_adr + 7];
        [q[0], q[1], q[2], q[3]]
    }
}

struct Resolver<'a> {
    config_path: &'a Path,
    mjcf_path: &'a Path,
    model: &'a Model,
}

impl Resolver<'_> {
    fn invalid(&self, key: &'static str, reason: String) -> RobotError {
        RobotError::Invalid {
            config: self.config_path.to_path_buf(),
            key,
            reason,
        }
    }

    fn same_len(&self, key: &'static str, got: usize, want: usize) -> Result<(), RobotError> {
        if got == want {
            Ok(())
        } else {
            Err(self.invalid(key, format!("has {got} entries, expected {want}")))
        }
    }

    fn id(&self, key: &'static str, kind: ObjKind, name: &str) -> Result<usize, RobotError> {
        self.model
            .id(kind, name)
            .map_err(|_| RobotError::UnknownName {
                config: self.config_path.to_path_buf(),
                mjcf: self.mjcf_path.to_path_buf(),
                key,
                kind: kind.label(),
                name: name.to_string(),
            })
    }

    /// The one actuator whose transmission is `joint`.
    fn joint_actuator(&self, joint: usize, name: &str) -> Result<usize, RobotError> {
        let m = self.model;
        let driving: Vec<usize> = (0..m.nu())
            .filter(|&a| {
                let act = m.actuator(a);
                matches!(act.trn, ActuatorTrn::Joint) && act.target == joint
            })
            .collect();
        match driving.as_slice() {
            [one] => Ok(*one),
            [] => Err(self.invalid(
                "joints",
                format!(
                    "joint {name:?} has no actuator in {}: add one, or leave the joint out",
                    self.mjcf_path.display()
                ),
            )),
            several => Err(self.invalid(
                "actuators",
                format!(
                    "joint {name:?} has {} actuators ({}): list the one to drive in `actuators`",
                    several.len(),
                    several
                        .iter()
                        .map(|&a| m
                            .name(ObjKind::Actuator, a)
                            .unwrap_or("unnamed")
                            .to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    }

    fn ids(
        &self,
        key: &'static str,
        kind: ObjKind,
        names: &[String],
    ) -> Result<Vec<usize>, RobotError> {
        names.iter().map(|n| self.id(key, kind, n)).collect()
    }
}

/// Name of the plane added to a scene that has none.
pub const ADDED_FLOOR_NAME: &str = "floor";

/// Compiles the robot's MJCF for flat ground: as written when it has a floor plane, with a
/// plane at z = 0 added when it has none (a bare robot file would otherwise fall forever).
pub fn flat_scene(mjcf: &Path) -> Result<Model, crate::mj::MjError> {
    let mut spec = scene_spec(mjcf)?;
    if !spec.world_geoms()?.iter().any(|g| g.is_plane) {
        spec.add_floor_plane(ADDED_FLOOR_NAME)?;
    }
    spec.compile()
}

/// The robot's MJCF parsed for simulation: visual-only geoms (and the meshes only they use)
/// left out, since no env renders (docs/robots.md, "Memory").
pub fn scene_spec(mjcf: &Path) -> Result<Spec, crate::mj::MjError> {
    let mut spec = Spec::from_path(mjcf)?;
    spec.strip_visual_geoms()?;
    Ok(spec)
}
