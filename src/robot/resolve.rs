use std::path::{Path, PathBuf};

use super::{RobotConfig, RobotError};
use crate::mj::{Data, JointKind, Model, ObjKind};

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
    /// Foot geom ids.
    pub feet: Vec<usize>,
    /// Bodies carrying the foot geoms.
    pub foot_bodies: Vec<usize>,
    pub foot_sites: Vec<usize>,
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
        let model = Model::from_xml_path(&mjcf_path).map_err(|source| RobotError::Model {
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
        cx.same_len("actuators", config.actuators.len(), n)?;
        cx.same_len("nominal_pose", config.nominal_pose.len(), n)?;
        cx.same_len("torque_limits", config.torque_limits.len(), n)?;
        cx.same_len("foot_sites", config.foot_sites.len(), config.feet.len())?;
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
        for (i, name) in config.actuators.iter().enumerate() {
            let id = cx.id("actuators", ObjKind::Actuator, name)?;
            let driven = model.actuator_trnid()[2 * id] as usize;
            if driven != joints[i].id {
                return Err(cx.invalid(
                    "actuators",
                    format!(
                        "actuator {name:?} drives joint {:?}, but position {i} of `joints` is {:?}",
                        model.name(ObjKind::Joint, driven).unwrap_or("?"),
                        config.joints[i]
                    ),
                ));
            }
            actuators.push(id);
        }

        let feet = cx.ids("feet", ObjKind::Geom, &config.feet)?;
        let foot_bodies = feet
            .iter()
            .map(|&g| model.geom_bodyid()[g] as usize)
            .collect();
        let foot_sites = cx.ids("foot_sites", ObjKind::Site, &config.foot_sites)?;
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

        let foot_radii: Vec<f64> = feet
            .iter()
            .map(|&g| model.geom_size()[3 * g] + model.geom_margin()[g])
            .collect();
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
            feet,
            foot_bodies,
            foot_sites,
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
        data.reset(&self.model);
        let qpos = data.qpos_mut();
        let r = self.root_qpos_adr;
        qpos[r..r + 7].copy_from_slice(&[base[0], base[1], base[2], 1.0, 0.0, 0.0, 0.0]);
        for (slot, q0) in self.joints.iter().zip(&self.config.nominal_pose) {
            qpos[slot.qpos_adr] = *q0;
        }
        // A fatal MuJoCo error leaves the block marked for reset; its next step reports it.
        let _ = data.forward(&self.model);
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

    fn ids(
        &self,
        key: &'static str,
        kind: ObjKind,
        names: &[String],
    ) -> Result<Vec<usize>, RobotError> {
        names.iter().map(|n| self.id(key, kind, n)).collect()
    }
}
