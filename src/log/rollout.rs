//! `play`'s rollout log: one MCAP file of JSON messages, one message per topic per policy
//! step, all at log time = sim time. Foxglove shows the base in its 3D panel (the
//! `foxglove.PoseInFrame` and `foxglove.FrameTransform` topics follow Foxglove's schemas) and
//! plots any field of the others. Topics:
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/base_pose` | `foxglove.PoseInFrame` | base position (m) and orientation in frame `world` |
//! | `/tf` | `foxglove.FrameTransform` | the same pose as the transform `world` -> `base` |
//! | `/joint_states` | `gaitforge.JointStates` | `name`, `position` (rad), `velocity` (rad/s), `effort` (N m) per joint |
//! | `/foot_contacts` | `gaitforge.FootContacts` | per foot: `name`, `contact`, `force` (N, world), `force_norm`, `position` (m, world) |
//! | `/velocity` | `gaitforge.VelocityTracking` | `command` and `measured` `{vx, vy, yaw_rate}` (yaw frame), base velocities (base frame), height, roll/pitch/yaw, `episode_step` |
//! | `/policy` | `gaitforge.PolicyStep` | `observation` the policy read and `action` it chose, logged at the time it acted (one message per step, none for the initial state) |
//!
//! A metadata record `gaitforge.rollout` (written last) holds `format_version`,
//! `gaitforge_version`, `robot`, `terrain`, `policy`, `dt`, `command`, `contact_threshold_n`,
//! `joints`, `feet` and `observation_slots` (JSON arrays), `frames` and `falls`. See also `docs/mcap.md`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::DatasetError;
use super::experience::seconds_to_ns;
use super::mcap_io::JsonMcapWriter;

pub const ROLLOUT_FORMAT_VERSION: u32 = 1;
pub const ROLLOUT_METADATA_NAME: &str = "gaitforge.rollout";
pub const TOPIC_BASE_POSE: &str = "/base_pose";
pub const TOPIC_TF: &str = "/tf";
pub const TOPIC_JOINT_STATES: &str = "/joint_states";
pub const TOPIC_FOOT_CONTACTS: &str = "/foot_contacts";
pub const TOPIC_VELOCITY: &str = "/velocity";
/// The policy's input and output at each step.
pub const TOPIC_POLICY: &str = "/policy";
/// The state topics of a rollout log, in the order they are written each frame (the initial
/// state, then after every step); [`TOPIC_POLICY`] is written once per step besides.
pub const ROLLOUT_TOPICS: [&str; 5] = [
    TOPIC_BASE_POSE,
    TOPIC_TF,
    TOPIC_JOINT_STATES,
    TOPIC_FOOT_CONTACTS,
    TOPIC_VELOCITY,
];

const TIME_SCHEMA: &str = r#"{"type": "object", "description": "Sim time", "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}, "required": ["sec", "nsec"]}"#;
const VEC3_SCHEMA: &str = r#"{"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}, "required": ["x", "y", "z"]}"#;
const QUAT_SCHEMA: &str = r#"{"type": "object", "description": "Unit quaternion", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}, "required": ["x", "y", "z", "w"]}"#;
const TWIST2_SCHEMA: &str = r#"{"type": "object", "description": "Planar velocity in the yaw frame", "properties": {"vx": {"type": "number", "description": "m/s"}, "vy": {"type": "number", "description": "m/s"}, "yaw_rate": {"type": "number", "description": "rad/s"}}, "required": ["vx", "vy", "yaw_rate"]}"#;

fn object_schema(title: &str, description: &str, properties: &[(&str, String)]) -> String {
    let props: Vec<String> = properties
        .iter()
        .map(|(k, v)| format!("\"{k}\": {v}"))
        .collect();
    let required: Vec<String> = properties.iter().map(|(k, _)| format!("\"{k}\"")).collect();
    format!(
        "{{\"$schema\": \"https://json-schema.org/draft/2020-12/schema\", \"title\": \"{title}\", \
         \"description\": \"{description}\", \"type\": \"object\", \"properties\": {{{}}}, \
         \"required\": [{}]}}",
        props.join(", "),
        required.join(", ")
    )
}

fn array_of(items: &str, description: &str) -> String {
    format!("{{\"type\": \"array\", \"description\": \"{description}\", \"items\": {items}}}")
}

fn described(kind: &str, description: &str) -> String {
    format!("{{\"type\": \"{kind}\", \"description\": \"{description}\"}}")
}

/// JSON Schema of `/base_pose` (Foxglove's `foxglove.PoseInFrame` fields).
pub fn pose_in_frame_schema() -> String {
    let pose = object_schema(
        "foxglove.Pose",
        "Position and orientation",
        &[
            ("position", VEC3_SCHEMA.into()),
            ("orientation", QUAT_SCHEMA.into()),
        ],
    );
    object_schema(
        "foxglove.PoseInFrame",
        "Base pose in the world frame",
        &[
            ("timestamp", TIME_SCHEMA.into()),
            ("frame_id", described("string", "Reference frame")),
            ("pose", pose),
        ],
    )
}

/// JSON Schema of `/tf` (Foxglove's `foxglove.FrameTransform` fields).
pub fn frame_transform_schema() -> String {
    object_schema(
        "foxglove.FrameTransform",
        "Transform from the world frame to the base frame",
        &[
            ("timestamp", TIME_SCHEMA.into()),
            ("parent_frame_id", described("string", "Parent frame")),
            ("child_frame_id", described("string", "Child frame")),
            ("translation", VEC3_SCHEMA.into()),
            ("rotation", QUAT_SCHEMA.into()),
        ],
    )
}

/// JSON Schema of `/joint_states`.
pub fn joint_states_schema() -> String {
    let num = r#"{"type": "number"}"#;
    object_schema(
        "gaitforge.JointStates",
        "Actuated joints in policy action order",
        &[
            ("timestamp", TIME_SCHEMA.into()),
            ("name", array_of(r#"{"type": "string"}"#, "Joint names")),
            ("position", array_of(num, "Joint angles, rad")),
            ("velocity", array_of(num, "Joint velocities, rad/s")),
            ("effort", array_of(num, "Applied torques, N m")),
        ],
    )
}

/// JSON Schema of `/foot_contacts`.
pub fn foot_contacts_schema() -> String {
    let foot = object_schema(
        "gaitforge.FootContact",
        "One foot",
        &[
            ("name", described("string", "Foot geom name")),
            (
                "contact",
                described("boolean", "Ground force above the contact threshold"),
            ),
            ("force", VEC3_SCHEMA.into()),
            (
                "force_norm",
                described("number", "Ground force magnitude, N"),
            ),
            ("position", VEC3_SCHEMA.into()),
        ],
    );
    object_schema(
        "gaitforge.FootContacts",
        "Ground contact of each foot (forces in N, positions in m, world frame)",
        &[
            ("timestamp", TIME_SCHEMA.into()),
            ("feet", array_of(&foot, "Feet in the robot config's order")),
        ],
    )
}

/// JSON Schema of `/velocity`.
pub fn velocity_schema() -> String {
    object_schema(
        "gaitforge.VelocityTracking",
        "Commanded and measured base velocity",
        &[
            ("timestamp", TIME_SCHEMA.into()),
            ("command", TWIST2_SCHEMA.into()),
            ("measured", TWIST2_SCHEMA.into()),
            ("base_lin_vel", VEC3_SCHEMA.into()),
            ("base_ang_vel", VEC3_SCHEMA.into()),
            (
                "base_height",
                described("number", "Base height above the world origin, m"),
            ),
            ("roll", described("number", "rad")),
            ("pitch", described("number", "rad")),
            ("yaw", described("number", "rad")),
            (
                "episode_step",
                described("integer", "Policy steps since the episode began"),
            ),
        ],
    )
}

/// JSON Schema of `/policy`.
pub fn policy_step_schema() -> String {
    let num = r#"{"type": "number"}"#;
    object_schema(
        "gaitforge.PolicyStep",
        "What the policy read and chose at one step",
        &[
            ("timestamp", TIME_SCHEMA.into()),
            (
                "observation",
                array_of(
                    num,
                    "Actor observation, slots as the metadata's observation_slots",
                ),
            ),
            (
                "action",
                array_of(
                    num,
                    "Actions in joint order, before the clip and the action scale",
                ),
            ),
        ],
    )
}

/// What a rollout log says about itself.
#[derive(Debug, Clone, PartialEq)]
pub struct RolloutMeta {
    pub robot: String,
    /// Terrain preset, or "flat".
    pub terrain: String,
    /// Where the actions came from.
    pub policy: String,
    /// Policy step, s.
    pub dt: f64,
    /// A description of the command(s) driven.
    pub command: String,
    pub contact_threshold_n: f64,
    pub joints: Vec<String>,
    pub feet: Vec<String>,
    /// Names of the actor observation's values (`/policy`'s `observation`).
    pub observation_slots: Vec<String>,
}

/// One policy step of a rollout.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RolloutFrame {
    /// Sim time since the start of the rollout, s.
    pub time: f64,
    pub episode_step: u32,
    /// Base position, world, m.
    pub base_pos: [f64; 3],
    /// Base orientation (w, x, y, z).
    pub base_quat: [f64; 4],
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    /// Joint angles, velocities, torques in action order.
    pub q: Vec<f64>,
    pub qdot: Vec<f64>,
    pub torque: Vec<f64>,
    /// Foot centres, world, m.
    pub foot_pos: Vec<[f64; 3]>,
    /// Ground force on each foot, world, N.
    pub foot_force: Vec<[f64; 3]>,
    pub contact: Vec<bool>,
    /// vx, vy (m/s, yaw frame), yaw rate (rad/s).
    pub command: [f64; 3],
    /// Measured vx, vy (m/s, yaw frame), yaw rate (rad/s, world z).
    pub measured: [f64; 3],
    /// Base velocities in the base frame.
    pub base_lin_vel: [f64; 3],
    pub base_ang_vel: [f64; 3],
}

#[derive(Serialize)]
struct Time {
    sec: u64,
    nsec: u32,
}

impl Time {
    fn of(t: f64) -> Time {
        let ns = seconds_to_ns(t);
        Time {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[derive(Serialize)]
struct Vec3 {
    x: f64,
    y: f64,
    z: f64,
}

impl From<[f64; 3]> for Vec3 {
    fn from(v: [f64; 3]) -> Vec3 {
        Vec3 {
            x: v[0],
            y: v[1],
            z: v[2],
        }
    }
}

#[derive(Serialize)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

impl Quat {
    fn wxyz(q: [f64; 4]) -> Quat {
        Quat {
            x: q[1],
            y: q[2],
            z: q[3],
            w: q[0],
        }
    }
}

#[derive(Serialize)]
struct Pose {
    position: Vec3,
    orientation: Quat,
}

#[derive(Serialize)]
struct PoseInFrame<'a> {
    timestamp: Time,
    frame_id: &'a str,
    pose: Pose,
}

#[derive(Serialize)]
struct FrameTransform<'a> {
    timestamp: Time,
    parent_frame_id: &'a str,
    child_frame_id: &'a str,
    translation: Vec3,
    rotation: Quat,
}

#[derive(Serialize)]
struct JointStates<'a> {
    timestamp: Time,
    name: &'a [String],
    position: &'a [f64],
    velocity: &'a [f64],
    effort: &'a [f64],
}

#[derive(Serialize)]
struct FootContact<'a> {
    name: &'a str,
    contact: bool,
    force: Vec3,
    force_norm: f64,
    position: Vec3,
}

#[derive(Serialize)]
struct FootContacts<'a> {
    timestamp: Time,
    feet: Vec<FootContact<'a>>,
}

#[derive(Serialize)]
struct Twist2 {
    vx: f64,
    vy: f64,
    yaw_rate: f64,
}

impl From<[f64; 3]> for Twist2 {
    fn from(v: [f64; 3]) -> Twist2 {
        Twist2 {
            vx: v[0],
            vy: v[1],
            yaw_rate: v[2],
        }
    }
}

#[derive(Serialize)]
struct PolicyStep<'a> {
    timestamp: Time,
    observation: &'a [f32],
    action: &'a [f32],
}

#[derive(Serialize)]
struct VelocityTracking {
    timestamp: Time,
    command: Twist2,
    measured: Twist2,
    base_lin_vel: Vec3,
    base_ang_vel: Vec3,
    base_height: f64,
    roll: f64,
    pitch: f64,
    yaw: f64,
    episode_step: u32,
}

/// Streams a rollout to an MCAP file (atomically: nothing appears at `path` before
/// [`RolloutWriter::finish`]).
pub struct RolloutWriter {
    w: JsonMcapWriter,
    meta: RolloutMeta,
    /// Channel ids in [`ROLLOUT_TOPICS`] order.
    channels: [u16; 5],
    policy_channel: u16,
    frames: usize,
}

impl RolloutWriter {
    pub fn create(path: &Path, meta: RolloutMeta) -> Result<RolloutWriter, DatasetError> {
        let mut w = JsonMcapWriter::create(path)?;
        let schemas = [
            ("foxglove.PoseInFrame", pose_in_frame_schema()),
            ("foxglove.FrameTransform", frame_transform_schema()),
            ("gaitforge.JointStates", joint_states_schema()),
            ("gaitforge.FootContacts", foot_contacts_schema()),
            ("gaitforge.VelocityTracking", velocity_schema()),
        ];
        let mut channels = [0u16; 5];
        for (k, (topic, (name, schema))) in ROLLOUT_TOPICS.iter().zip(&schemas).enumerate() {
            channels[k] = w.channel(topic, name, schema)?;
        }
        let policy_channel =
            w.channel(TOPIC_POLICY, "gaitforge.PolicyStep", &policy_step_schema())?;
        Ok(RolloutWriter {
            w,
            meta,
            channels,
            policy_channel,
            frames: 0,
        })
    }

    /// Writes one step on every topic. `frame`'s per-joint and per-foot vectors must match
    /// the metadata's joints and feet.
    pub fn write(&mut self, f: &RolloutFrame) -> Result<(), DatasetError> {
        assert_eq!(f.q.len(), self.meta.joints.len(), "one q per joint");
        assert_eq!(
            f.contact.len(),
            self.meta.feet.len(),
            "one contact per foot"
        );
        let ns = seconds_to_ns(f.time);
        let [pose, tf, joints, feet, vel] = self.channels;
        self.w.write(
            pose,
            ns,
            &PoseInFrame {
                timestamp: Time::of(f.time),
                frame_id: "world",
                pose: Pose {
                    position: f.base_pos.into(),
                    orientation: Quat::wxyz(f.base_quat),
                },
            },
        )?;
        self.w.write(
            tf,
            ns,
            &FrameTransform {
                timestamp: Time::of(f.time),
                parent_frame_id: "world",
                child_frame_id: "base",
                translation: f.base_pos.into(),
                rotation: Quat::wxyz(f.base_quat),
            },
        )?;
        self.w.write(
            joints,
            ns,
            &JointStates {
                timestamp: Time::of(f.time),
                name: &self.meta.joints,
                position: &f.q,
                velocity: &f.qdot,
                effort: &f.torque,
            },
        )?;
        let contacts = FootContacts {
            timestamp: Time::of(f.time),
            feet: self
                .meta
                .feet
                .iter()
                .enumerate()
                .map(|(i, name)| {
                    let force = f.foot_force[i];
                    FootContact {
                        name,
                        contact: f.contact[i],
                        force: force.into(),
                        force_norm: force.iter().map(|c| c * c).sum::<f64>().sqrt(),
                        position: f.foot_pos[i].into(),
                    }
                })
                .collect(),
        };
        self.w.write(feet, ns, &contacts)?;
        self.w.write(
            vel,
            ns,
            &VelocityTracking {
                timestamp: Time::of(f.time),
                command: f.command.into(),
                measured: f.measured.into(),
                base_lin_vel: f.base_lin_vel.into(),
                base_ang_vel: f.base_ang_vel.into(),
                base_height: f.base_pos[2],
                roll: f.roll,
                pitch: f.pitch,
                yaw: f.yaw,
                episode_step: f.episode_step,
            },
        )?;
        self.frames += 1;
        Ok(())
    }

    /// Writes what the policy read and chose when it acted at `time` (s).
    pub fn write_policy_step(
        &mut self,
        time: f64,
        observation: &[f32],
        action: &[f32],
    ) -> Result<(), DatasetError> {
        assert_eq!(
            observation.len(),
            self.meta.observation_slots.len(),
            "one value per observation slot"
        );
        self.w.write(
            self.policy_channel,
            seconds_to_ns(time),
            &PolicyStep {
                timestamp: Time::of(time),
                observation,
                action,
            },
        )
    }

    /// Steps written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Writes the metadata record (with the final `falls` count) and moves the file into place.
    pub fn finish(mut self, falls: u32) -> Result<(), DatasetError> {
        let m = &self.meta;
        let mut entries = BTreeMap::new();
        let json = |v: &[String]| serde_json::to_string(v).expect("names serialize");
        for (k, v) in [
            ("format_version", ROLLOUT_FORMAT_VERSION.to_string()),
            ("gaitforge_version", env!("CARGO_PKG_VERSION").to_string()),
            ("robot", m.robot.clone()),
            ("terrain", m.terrain.clone()),
            ("policy", m.policy.clone()),
            ("dt", format!("{}", m.dt)),
            ("command", m.command.clone()),
            ("contact_threshold_n", format!("{}", m.contact_threshold_n)),
            ("joints", json(&m.joints)),
            ("feet", json(&m.feet)),
            ("observation_slots", json(&m.observation_slots)),
            ("frames", self.frames.to_string()),
            ("falls", falls.to_string()),
        ] {
            entries.insert(k.to_string(), v);
        }
        self.w.metadata(ROLLOUT_METADATA_NAME, entries)?;
        self.w.finish()
    }
}
