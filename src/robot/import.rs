//! `robots --import`: a draft robot TOML from a published MJCF. Everything that can be read
//! from the model is read (joints and actuators, feet, keyframe, limits, servo gains); what
//! has to be guessed is marked `GUESS` in a comment, and the draft is checked by loading it
//! (docs/robots.md, "Bringing your own robot").

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::actuation::{ActuatorClass, classify, model_torque_limit};
use super::feet::{RadiusSource, resolve_foot};
use super::resolve::flat_scene;
use super::{Robot, RobotConfig, RobotError};
use crate::mj::{ActuatorTrn, Data, GeomKind, JointKind, Model, ObjKind};

/// Torque limit written when neither the actuator nor the joint limits force, N m.
const GUESS_TORQUE_LIMIT: f64 = 30.0;
/// PD gains written when the model has motors (no servo gains to read): Walk These Ways'.
const GUESS_KP: f64 = 20.0;
const GUESS_KD: f64 = 0.5;
/// kd written for a servo with no kv, as a fraction of kp.
const GUESS_KD_PER_KP: f64 = 0.025;
/// Seconds of the standing test that finds the settled base height.
const STAND_SECONDS: f64 = 2.0;
/// legged_gym's action scale, rad per unit action.
const GUESS_ACTION_SCALE: f64 = 0.25;

/// A draft robot TOML and what went into it.
#[derive(Debug, Clone)]
pub struct Draft {
    /// The TOML text, with comments.
    pub text: String,
    pub config: RobotConfig,
    /// One line per guess, for the terminal.
    pub guesses: Vec<String>,
}

/// Why a model cannot be imported.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error(transparent)]
    Mujoco(#[from] crate::mj::MjError),
    #[error("{}: {reason}", path.display())]
    Model { path: PathBuf, reason: String },
    #[error("{}: the draft does not load: {source}", path.display())]
    Draft {
        path: PathBuf,
        #[source]
        source: Box<RobotError>,
    },
}

struct Leg {
    foot: String,
    foot_body: usize,
    /// Nominal-pose foot position (world, base at the origin).
    pos: [f64; 3],
    /// Not a sphere or capsule: its geom's bounding sphere stands for it.
    bounding_radius: bool,
}

/// Reads `mjcf` and drafts a robot TOML whose `mjcf` key is `mjcf_key` (the path as the
/// TOML should write it). `name` defaults to the file's stem (its folder's name for a
/// `scene.xml`).
pub fn draft_robot_toml(
    mjcf: &Path,
    mjcf_key: &Path,
    name: Option<&str>,
) -> Result<Draft, ImportError> {
    let model = flat_scene(mjcf)?;
    let fail = |reason: String| ImportError::Model {
        path: mjcf.to_path_buf(),
        reason,
    };
    let mut guesses = Vec::new();
    let name = import_name(mjcf, name);

    // The floating base: the body of the first free joint.
    let free = (0..model.njnt())
        .find(|&j| model.joint_kind(j) == JointKind::Free)
        .ok_or_else(|| fail("no free joint: gaitforge trains floating-base robots".into()))?;
    let base = model.jnt_bodyid()[free] as usize;
    let base_name = model
        .name(ObjKind::Body, base)
        .ok_or_else(|| fail("the free-jointed body has no name: name it".into()))?
        .to_string();

    // Driven joints, in actuator order.
    let mut joints = Vec::new();
    let mut actuators = Vec::new();
    for a in 0..model.nu() {
        let act = model.actuator(a);
        if act.trn != ActuatorTrn::Joint {
            continue;
        }
        let j = act.target;
        if !matches!(model.joint_kind(j), JointKind::Hinge | JointKind::Slide) {
            continue;
        }
        if joints.contains(&j) {
            return Err(fail(format!(
                "joint {:?} has more than one actuator; keep one",
                model.name(ObjKind::Joint, j).unwrap_or("?")
            )));
        }
        joints.push(j);
        actuators.push(a);
    }
    if joints.is_empty() {
        return Err(fail("no actuator drives a hinge or slide joint".into()));
    }
    let joint_names = joints
        .iter()
        .map(|&j| {
            model
                .name(ObjKind::Joint, j)
                .map(str::to_string)
                .ok_or_else(|| fail(format!("driven joint number {j} has no name: name it")))
        })
        .collect::<Result<Vec<_>, _>>()?;

    // Nominal pose: keyframe "home", else the first keyframe, else zeros moved into range.
    let key = model
        .id(ObjKind::Key, "home")
        .ok()
        .or((model.nkey() > 0).then_some(0));
    let nominal: Vec<f64> = match key {
        Some(k) => joints
            .iter()
            .map(|&j| model.key_qpos(k)[model.jnt_qposadr()[j] as usize])
            .collect(),
        None => {
            guesses.push(
                "nominal_pose: the model has no keyframe; zeros (moved into joint ranges)".into(),
            );
            joints
                .iter()
                .map(|&j| match model.joint_range(j) {
                    Some((lo, hi)) if !(lo..=hi).contains(&0.0) => 0.5 * (lo + hi),
                    _ => 0.0,
                })
                .collect()
        }
    };
    let key_label = key.map(|k| {
        model
            .name(ObjKind::Key, k)
            .map_or_else(|| format!("number {k}"), |n| format!("{n:?}"))
    });

    // Torque limits and gains.
    let mut torque_limits = Vec::new();
    let mut limit_guessed = Vec::new();
    let mut servo_gains = Vec::new();
    for (i, (&a, &j)) in actuators.iter().zip(&joints).enumerate() {
        let from_joint = model.jnt_actfrclimited()[j].then(|| {
            let r = &model.jnt_actfrcrange()[2 * j..2 * j + 2];
            r[0].abs().max(r[1].abs())
        });
        let limit = match (model_torque_limit(&model, a), from_joint) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
        torque_limits.push(limit.unwrap_or(GUESS_TORQUE_LIMIT));
        if limit.is_none() {
            limit_guessed.push(joint_names[i].clone());
        }
        match classify(&model.actuator(a)) {
            Ok(ActuatorClass::PositionServo { kp, kv }) => servo_gains.push((kp, kv)),
            Ok(ActuatorClass::Motor { .. }) => {}
            Err(reason) => {
                return Err(fail(format!(
                    "actuator {} of joint {:?}: {reason}",
                    model
                        .name(ObjKind::Actuator, a)
                        .map_or_else(|| format!("number {a}"), |n| format!("{n:?}")),
                    joint_names[i]
                )));
            }
        }
    }
    if !limit_guessed.is_empty() {
        guesses.push(format!(
            "torque_limits: no force range in the MJCF for {}; {GUESS_TORQUE_LIMIT} N m written",
            limit_guessed.join(", ")
        ));
    }
    let (kp, kd, gains_note) = if servo_gains.len() == joints.len() {
        let kp = mean(servo_gains.iter().map(|g| g.0));
        let kv = mean(servo_gains.iter().map(|g| g.1));
        let differ = servo_gains
            .iter()
            .any(|g| (g.0 - kp).abs() > 1e-9 * kp || (g.1 - kv).abs() > 1e-9 * kv.max(1.0));
        if differ {
            guesses
                .push("kp, kd: the servos' gains differ per joint; their mean is written".into());
        }
        if kv > 0.0 {
            (
                kp,
                kv,
                "from the MJCF's position servos (kp, kv)".to_string(),
            )
        } else {
            guesses.push(format!(
                "kd: the servos have no kv; {GUESS_KD_PER_KP} x kp written"
            ));
            (
                kp,
                GUESS_KD_PER_KP * kp,
                "kp from the MJCF's position servos; GUESS kd (they have no kv)".to_string(),
            )
        }
    } else {
        guesses.push(format!(
            "kp, kd: the model has torque motors, so no gains to read; {GUESS_KP} / {GUESS_KD} written"
        ));
        (
            GUESS_KP,
            GUESS_KD,
            "GUESS (motors carry no gains)".to_string(),
        )
    };

    // Legs: the distal bodies below the base whose chain holds at least two driven joints.
    let parent = model.body_parentid();
    let in_subtree = |mut b: usize| loop {
        if b == base {
            return true;
        }
        if b == 0 {
            return false;
        }
        b = parent[b] as usize;
    };
    let has_child = |b: usize| (1..model.nbody()).any(|c| parent[c] as usize == b);
    let driven_above = |mut b: usize| {
        let mut n = 0;
        while b != base && b != 0 {
            n += joints
                .iter()
                .filter(|&&j| model.jnt_bodyid()[j] as usize == b)
                .count();
            b = parent[b] as usize;
        }
        n
    };
    let mut data = Data::new(&model);
    {
        let q = data.qpos_mut();
        let r = model.jnt_qposadr()[free] as usize;
        q[r..r + 7].copy_from_slice(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        for (&j, q0) in joints.iter().zip(&nominal) {
            q[model.jnt_qposadr()[j] as usize] = *q0;
        }
    }
    data.forward(&model)?;
    let mut legs = Vec::new();
    for b in 1..model.nbody() {
        if b == base || !in_subtree(b) || has_child(b) || driven_above(b) < 2 {
            continue;
        }
        let foot = foot_name(&model, b).ok_or_else(|| {
            fail(format!(
                "leg body {:?} has no collision geom, site or name to make a foot of",
                model.name(ObjKind::Body, b).unwrap_or("?")
            ))
        })?;
        let f = resolve_foot(&model, &foot, None, None).map_err(fail)?;
        let pos = match f.point.kind {
            ObjKind::Site => data.site_xpos()[f.point.id],
            _ => data.geom_xpos()[f.point.id],
        };
        legs.push(Leg {
            foot,
            foot_body: f.body,
            pos,
            bounding_radius: f.radius_source == RadiusSource::BoundingSphere,
        });
    }
    if legs.len() < 2 {
        return Err(fail(format!(
            "found {} leg(s) (distal bodies with two or more driven joints above them); gaitforge needs at least two",
            legs.len()
        )));
    }
    let mesh_feet: Vec<&str> = legs
        .iter()
        .filter(|l| l.bounding_radius)
        .map(|l| l.foot.as_str())
        .collect();
    if !mesh_feet.is_empty() {
        guesses.push(format!(
            "feet {}: not spheres; their bounding spheres stand for them (set foot_radius to override)",
            mesh_feet.join(", ")
        ));
    }

    // Contact bodies: every leg body above a foot is penalized, the base ends the episode.
    let mut penalized = Vec::new();
    for leg in &legs {
        let mut b = parent[leg.foot_body] as usize;
        while b != base && b != 0 {
            if let Some(n) = model.name(ObjKind::Body, b)
                && !penalized.contains(&n.to_string())
            {
                penalized.push(n.to_string());
            }
            b = parent[b] as usize;
        }
    }

    let (gait_name, frequency, duty, groups, offsets, gait_note) = gait_for(&legs);
    if let Some(note) = &gait_note {
        guesses.push(note.clone());
    }
    guesses.push(format!(
        "action_scale: {GUESS_ACTION_SCALE} rad per unit action (legged_gym's)"
    ));

    let config = RobotConfig {
        name: name.clone(),
        mjcf: mjcf_key.to_path_buf(),
        base_body: base_name.clone(),
        joints: joint_names.clone(),
        actuators: Vec::new(),
        actuation: super::Actuation::Torque,
        feet: legs.iter().map(|l| l.foot.clone()).collect(),
        foot_sites: Vec::new(),
        foot_radius: None,
        nominal_pose: nominal.clone(),
        base_height_target: 1.0,
        kp,
        kd,
        torque_limits: torque_limits.clone(),
        action_scale: GUESS_ACTION_SCALE,
        penalized_contact_bodies: penalized.clone(),
        termination_contact_bodies: vec![base_name.clone()],
        gait: super::GaitConfig {
            name: gait_name.clone(),
            frequency,
            duty,
            groups: groups.clone(),
            offsets: offsets.clone(),
        },
        terrain_contacts: Default::default(),
    };
    // The draft is loaded once: that checks it, and gives the rigid-leg height (the nominal
    // pose's lowest foot on the ground).
    let load_draft = |config: RobotConfig| {
        Robot::from_parts(
            config,
            PathBuf::from(format!("{name}.toml (draft)")),
            mjcf.to_path_buf(),
            model.clone(),
        )
        .map_err(|source| ImportError::Draft {
            path: mjcf.to_path_buf(),
            source: Box::new(source),
        })
    };
    let probe = load_draft(config.clone())?;
    // Then the height it settles at: a standing test with the drafted gains, at the default
    // timestep, as `robots --simulate` runs it.
    let rigid = probe.spawn_height;
    let stands = |robot: &mut Robot| -> Result<(bool, super::StandResult), ImportError> {
        robot.set_timestep(crate::env::DEFAULT_SIM_DT);
        let stand = robot.hold_stand(STAND_SECONDS)?;
        let ok = stand.final_height.is_finite()
            && stand.max_tilt_deg <= super::MAX_TILT_DEG
            && stand.final_height > super::SINK_FRACTION * rigid;
        Ok((ok, stand))
    };
    let mut probe = probe;
    let (mut stood, mut stand) = stands(&mut probe)?;
    let mut actuation = super::Actuation::Torque;
    // The PD law is explicit: a servo's damping that MuJoCo integrates implicitly can make it
    // diverge at the training timestep. Then the model's own servos are the better draft.
    if !stood && servo_gains.len() == joints.len() {
        let mut servo = load_draft(RobotConfig {
            actuation: super::Actuation::Servo,
            ..config.clone()
        })?;
        let (servo_stood, servo_stand) = stands(&mut servo)?;
        if servo_stood {
            guesses.push(format!(
                "actuation: as torque motors under the PD law the robot did not stand at dt {} s ({}); its own servos are driven instead (actuation = \"servo\")",
                crate::env::DEFAULT_SIM_DT,
                stand.verdict().err().unwrap_or_default()
            ));
            (stood, stand, actuation) = (true, servo_stand, super::Actuation::Servo);
        }
    }
    let (height, height_note) = if stood {
        (
            stand.final_height,
            format!(
                "Settled base height: a {STAND_SECONDS} s standing test with the gains below ({} m with rigid legs).",
                format_number((rigid * 1000.0).round() / 1000.0)
            ),
        )
    } else {
        guesses.push(format!(
            "base_height_target: the robot did not stand with the drafted gains ({}); the rigid-leg height is written",
            stand.verdict().err().unwrap_or_default()
        ));
        (
            rigid,
            "GUESS: rigid-leg height (the robot did not stand in a standing test with these gains)."
                .to_string(),
        )
    };
    let height = (height * 1000.0).round() / 1000.0;
    let config = RobotConfig {
        base_height_target: height,
        actuation,
        ..config
    };

    let q = |s: &str| toml::Value::String(s.to_string()).to_string();
    let list = |items: &[String]| items.iter().map(|s| q(s)).collect::<Vec<_>>().join(", ");
    let nums = |v: &[f64]| {
        v.iter()
            .map(|x| format_number(*x))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# Robot config drafted by `gaitforge robots --import` from {}.",
        mjcf.display()
    );
    let _ = writeln!(
        t,
        "# Lines marked GUESS could not be read from the model: check them. Keys: docs/robots.md."
    );
    let _ = writeln!(
        t,
        "# The MJCF's timestep ({} s) is replaced at training by env.sim_dt (0.005 s by default).",
        format_number(model.timestep())
    );
    let _ = writeln!(t, "name = {}", q(&name));
    let _ = writeln!(t, "mjcf = {}", q(&mjcf_key.to_string_lossy()));
    let _ = writeln!(t, "base_body = {}", q(&base_name));
    let _ = writeln!(
        t,
        "# Driven joints in the MJCF's actuator order (the policy's action order)."
    );
    let _ = writeln!(t, "joints = [{}]", list(&joint_names));
    match actuation {
        super::Actuation::Torque => {
            let _ = writeln!(
                t,
                "# Position servos become torque motors so that gaitforge's PD law holds (\"servo\" drives them instead)."
            );
            let _ = writeln!(t, "actuation = \"torque\"");
        }
        super::Actuation::Servo => {
            let _ = writeln!(
                t,
                "# GUESS: as torque motors the robot diverged at the training timestep (the PD law is explicit,"
            );
            let _ = writeln!(
                t,
                "# MuJoCo integrates a servo's damping implicitly), so its own servos get the joint targets."
            );
            let _ = writeln!(t, "actuation = \"servo\"");
        }
    }
    let _ = writeln!(
        t,
        "# Feet: the distal bodies' collision spheres, sites or bodies, in body order."
    );
    let _ = writeln!(t, "feet = [{}]", list(&config.feet));
    if !mesh_feet.is_empty() {
        let _ = writeln!(
            t,
            "# GUESS: {} are not spheres; their geoms' bounding spheres give the contact radius (set foot_radius to override).",
            mesh_feet.join(", ")
        );
    }
    match &key_label {
        Some(k) => {
            let _ = writeln!(t, "# From keyframe {k}.");
        }
        None => {
            let _ = writeln!(t, "# GUESS: the model has no keyframe.");
        }
    }
    let _ = writeln!(t, "nominal_pose = [{}]", nums(&nominal));
    let _ = writeln!(t, "# {height_note}");
    let _ = writeln!(
        t,
        "base_height_target = {}",
        format_number(config.base_height_target)
    );
    let _ = writeln!(t, "# Gains {gains_note}.");
    let _ = writeln!(t, "kp = {}", format_number(kp));
    let _ = writeln!(t, "kd = {}", format_number(kd));
    if limit_guessed.is_empty() {
        let _ = writeln!(
            t,
            "# From the actuators' force ranges (and the joints' actuatorfrcrange)."
        );
    } else {
        let _ = writeln!(
            t,
            "# GUESS for {}: the MJCF limits no force there.",
            limit_guessed.join(", ")
        );
    }
    let _ = writeln!(t, "torque_limits = [{}]", nums(&torque_limits));
    let _ = writeln!(t, "# GUESS: legged_gym's action scale.");
    let _ = writeln!(t, "action_scale = {}", format_number(GUESS_ACTION_SCALE));
    let _ = writeln!(
        t,
        "# The leg bodies above the feet: ground contact costs reward; the base ends the episode."
    );
    let _ = writeln!(t, "penalized_contact_bodies = [{}]", list(&penalized));
    let _ = writeln!(t, "termination_contact_bodies = [{}]", q(&base_name));
    let _ = writeln!(t);
    let _ = writeln!(t, "[gait]");
    match &gait_note {
        Some(_) => {
            let _ = writeln!(
                t,
                "# GUESS: no standard gait for {} legs; one group per foot.",
                legs.len()
            );
        }
        None => {
            let _ = writeln!(
                t,
                "# Grouped by the feet's nominal positions (front/rear by x, left/right by y)."
            );
        }
    }
    let _ = writeln!(t, "name = {}", q(&gait_name));
    let _ = writeln!(t, "frequency = {}", format_number(frequency));
    let _ = writeln!(t, "duty = {}", format_number(duty));
    let groups_text: Vec<String> = groups.iter().map(|g| format!("[{}]", list(g))).collect();
    let _ = writeln!(t, "groups = [{}]", groups_text.join(", "));
    let _ = writeln!(t, "offsets = [{}]", nums(&offsets));
    let _ = writeln!(t);
    let _ = writeln!(t, "[terrain_contacts]");
    let _ = writeln!(
        t,
        "# Exact sphere/capsule/box contacts on terrain; other shapes keep MuJoCo's collider."
    );
    let _ = writeln!(t, "collider = \"exact\"");
    let _ = writeln!(
        t,
        "# No arena key: the MJCF's <size memory> if it sets one, else measured by a probe rollout."
    );

    // The text must say what `config` says.
    let reread: RobotConfig = toml::from_str(&t).map_err(|e| ImportError::Model {
        path: mjcf.to_path_buf(),
        reason: format!("internal error: the draft does not parse: {e}"),
    })?;
    debug_assert_eq!(reread.joints, config.joints);
    Ok(Draft {
        text: t,
        config: RobotConfig {
            terrain_contacts: reread.terrain_contacts,
            ..config
        },
        guesses,
    })
}

/// The foot of a leg's distal body: a named collision sphere, else its named site farthest
/// from the body origin, else the body's own name.
fn foot_name(model: &Model, body: usize) -> Option<String> {
    let pos = model.geom_pos();
    let reach = |p: &[f64]| p.iter().map(|x| x * x).sum::<f64>();
    let sphere = (0..model.ngeom())
        .filter(|&g| {
            model.geom_bodyid()[g] as usize == body
                && model.geom_collides(g)
                && model.geom_kind(g) == GeomKind::Sphere
                && model.name(ObjKind::Geom, g).is_some()
        })
        .max_by(|&a, &b| reach(&pos[3 * a..3 * a + 3]).total_cmp(&reach(&pos[3 * b..3 * b + 3])));
    if let Some(g) = sphere {
        return model.name(ObjKind::Geom, g).map(str::to_string);
    }
    let spos = model.site_pos();
    let site = (0..model.nsite())
        .filter(|&s| {
            model.site_bodyid()[s] as usize == body && model.name(ObjKind::Site, s).is_some()
        })
        .max_by(|&a, &b| reach(&spos[3 * a..3 * a + 3]).total_cmp(&reach(&spos[3 * b..3 * b + 3])));
    if let Some(s) = site {
        return model.name(ObjKind::Site, s).map(str::to_string);
    }
    model.name(ObjKind::Body, body).map(str::to_string)
}

type Gait = (String, f64, f64, Vec<Vec<String>>, Vec<f64>, Option<String>);

/// Trot for four legs, tripod for six (both 2 Hz, duty 0.55, as the shipped robots), else
/// one group per foot spread evenly over the cycle (marked a guess).
fn gait_for(legs: &[Leg]) -> Gait {
    let name = |i: usize| legs[i].foot.clone();
    // Front to back by x, then left (y > 0) before right.
    let mut order: Vec<usize> = (0..legs.len()).collect();
    order.sort_by(|&a, &b| legs[b].pos[0].total_cmp(&legs[a].pos[0]));
    let left = |i: usize| legs[i].pos[1] > 0.0;
    let pairs: Vec<(usize, usize)> = order
        .chunks(2)
        .filter_map(|c| match c {
            [a, b] if left(*a) != left(*b) => Some(if left(*a) { (*a, *b) } else { (*b, *a) }),
            _ => None,
        })
        .collect();
    match (legs.len(), pairs.as_slice()) {
        (4, [(fl, fr), (rl, rr)]) => (
            "trot".into(),
            2.0,
            0.55,
            vec![vec![name(*fl), name(*rr)], vec![name(*fr), name(*rl)]],
            vec![0.0, 0.5],
            None,
        ),
        (6, [(fl, fr), (ml, mr), (rl, rr)]) => (
            "tripod".into(),
            2.0,
            0.55,
            vec![
                vec![name(*fl), name(*mr), name(*rl)],
                vec![name(*fr), name(*ml), name(*rr)],
            ],
            vec![0.0, 0.5],
            None,
        ),
        (n, _) => (
            "walk".into(),
            1.0,
            0.75,
            (0..n).map(|i| vec![name(i)]).collect(),
            (0..n).map(|i| i as f64 / n as f64).collect(),
            Some(format!(
                "gait: no trot or tripod pattern for these {n} feet; one group per foot, offsets spread over the cycle"
            )),
        ),
    }
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// A number as TOML accepts it (always with a decimal point or exponent), shortest form.
fn format_number(x: f64) -> String {
    let text = format!("{x}");
    if text.contains(['.', 'e', 'E', 'n', 'i']) {
        text
    } else {
        format!("{text}.0")
    }
}

/// The robot's name in a draft: `name` when given, else the file's stem (its folder's name
/// for a `scene*.xml`), in letters, digits, `_` and `-`.
pub fn import_name(mjcf: &Path, name: Option<&str>) -> String {
    name.map_or_else(|| default_name(mjcf), str::to_string)
}

fn default_name(mjcf: &Path) -> String {
    let stem = mjcf
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "robot".into());
    let raw = if stem.starts_with("scene") {
        mjcf.canonicalize()
            .ok()
            .and_then(|p| {
                p.parent()?
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
            })
            .unwrap_or(stem)
    } else {
        stem
    };
    raw.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
