//! `gaitforge export`: a checkpoint's deterministic actor as an ONNX file that runs outside
//! gaitforge, with what deployment code needs in its metadata (`docs/deploy.md`).

pub mod fidelity;
pub mod onnx_actor;
pub mod onnx_graph;
pub mod policy_graph;

use std::path::{Path, PathBuf};

use anyhow::Context;
use prost::Message;
use serde_json::json;
use tract_onnx::pb;

pub use fidelity::{FidelityReport, JointTargets, compare_on_rollout};
pub use onnx_actor::{OnnxActor, OnnxStep};
use policy_graph::ActorGraphSpec;
pub use policy_graph::ActorShape;

use crate::checkpoint::load_metadata;
use crate::env::{EnvConfig, ObsLayout};
use crate::eval::{CheckpointPolicy, checkpoint_file};
use crate::nn::{Activation, ParamStore};
use crate::rl::config::ObsSlice;
use crate::robot::{Robot, find_robot_config};
use crate::train::distill::{STUDENT_KIND, load_student_policy, read_student_metadata};

/// The prefix of every metadata key gaitforge writes into an ONNX file.
pub const META_PREFIX: &str = "gaitforge.";

/// A checkpoint's actor, loaded for export.
pub struct ExportableActor {
    /// Its networks, with slices relative to `obs_range.start`.
    pub shape: ActorShape,
    pub file: PathBuf,
    params: ParamStore,
    /// The slice of the env's actor observation the graph reads (all of it but for a student,
    /// which reads proprioception and the command only).
    pub obs_range: std::ops::Range<usize>,
    /// Names of the slots in `obs_range`.
    pub obs_slots: Vec<String>,
    hidden_activation: Activation,
    output_activation: Activation,
    pub env: EnvConfig,
    pub robot: Robot,
}

impl ExportableActor {
    /// Loads the actor of a checkpoint file or run folder and the robot it was trained on.
    pub fn load(path: &Path) -> anyhow::Result<ExportableActor> {
        let file = checkpoint_file(path);
        let meta = load_metadata(&file)?;
        if meta.kind == STUDENT_KIND {
            return Self::load_student(file);
        }
        let policy = CheckpointPolicy::load(&file)?;
        let cfg = policy.config();
        let robot = load_robot(&file, &cfg.robot, &cfg.env)?;
        let layout = policy.layout();
        let shape = match &cfg.policy.encoders {
            None => ActorShape::Mlp,
            Some(enc) => ActorShape::Teacher {
                terrain: enc.terrain.input,
                privileged: enc.privileged.input,
                proprio: enc.proprio,
            },
        };
        Ok(ExportableActor {
            shape,
            params: policy.actor_critic().params.clone(),
            obs_range: 0..layout.size,
            obs_slots: slot_names(layout, 0..layout.size),
            hidden_activation: cfg.policy.activation,
            output_activation: cfg.policy.actor_output_activation,
            env: cfg.env.clone(),
            robot,
            file,
        })
    }

    fn load_student(file: PathBuf) -> anyhow::Result<ExportableActor> {
        let state = read_student_metadata(&file)?;
        let robot = load_robot(&file, &state.robot, &state.env)?;
        let (student, state) = load_student_policy(&file, robot.dof())?;
        let s = student.config();
        let (mi, pr) = (s.memory_input, s.proprio);
        let range = mi.offset.min(pr.offset)..mi.end().max(pr.end());
        let start = range.start;
        let shift = |x: ObsSlice| ObsSlice {
            offset: x.offset - start,
            len: x.len,
        };
        Ok(ExportableActor {
            shape: ActorShape::Student {
                memory_input: shift(mi),
                proprio: shift(pr),
                layers: student.memory.num_layers(),
                hidden: student.memory.hidden(),
            },
            obs_slots: slot_names(&state.observation_layout, range.clone()),
            obs_range: range,
            hidden_activation: s.activation,
            output_activation: s.low_level_output_activation,
            params: student.params.clone(),
            env: state.env.clone(),
            robot,
            file,
        })
    }

    /// The ONNX model: graph, opset and metadata.
    pub fn to_onnx(&self) -> pb::ModelProto {
        let r = &self.robot.config;
        let spec = ActorGraphSpec {
            shape: self.shape,
            params: &self.params,
            obs_dim: self.obs_range.len(),
            obs_clip: self.env.obs.clip as f32,
            hidden_activation: self.hidden_activation,
            output_activation: self.output_activation,
            clip_actions: self.env.clip_actions as f32,
            action_scale: r.action_scale as f32,
            nominal_pose: r.nominal_pose.iter().map(|&v| v as f32).collect(),
        };
        pb::ModelProto {
            ir_version: onnx_graph::IR_VERSION,
            opset_import: vec![pb::OperatorSetIdProto {
                domain: String::new(),
                version: onnx_graph::OPSET,
            }],
            producer_name: "gaitforge".into(),
            producer_version: env!("CARGO_PKG_VERSION").into(),
            doc_string: format!(
                "gaitforge {} actor exported from {}",
                self.shape.name(),
                self.file.display()
            ),
            graph: Some(spec.build()),
            metadata_props: self
                .metadata()
                .into_iter()
                .map(|(key, value)| pb::StringStringEntryProto {
                    key: format!("{META_PREFIX}{key}"),
                    value,
                })
                .collect(),
            ..Default::default()
        }
    }

    /// Metadata keys (without [`META_PREFIX`]) and their values; lists and tables as JSON.
    pub fn metadata(&self) -> Vec<(String, String)> {
        let r = &self.robot.config;
        let policy_dt = self.env.sim_dt * self.env.decimation as f64;
        let mut m = vec![
            ("kind", self.shape.name().to_string()),
            ("source", self.file.display().to_string()),
            ("robot", r.name.clone()),
            ("observation_size", self.obs_range.len().to_string()),
            ("observation_slots", json!(self.obs_slots).to_string()),
            ("observation_scales", json!(self.env.obs).to_string()),
            ("observation_clip", self.env.obs.clip.to_string()),
            ("joints", json!(r.joints).to_string()),
            ("feet", json!(r.feet).to_string()),
            ("nominal_pose", json!(r.nominal_pose).to_string()),
            ("action_scale", r.action_scale.to_string()),
            ("clip_actions", self.env.clip_actions.to_string()),
            ("kp", r.kp.to_string()),
            ("kd", r.kd.to_string()),
            ("torque_limits", json!(r.torque_limits).to_string()),
            ("actuation", json!(r.actuation).to_string()),
            ("sim_dt", self.env.sim_dt.to_string()),
            ("decimation", self.env.decimation.to_string()),
            ("policy_dt", policy_dt.to_string()),
        ];
        if let Some((layers, hidden)) = self.shape.lstm() {
            m.push(("lstm_layers", layers.to_string()));
            m.push(("lstm_hidden", hidden.to_string()));
        }
        m.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
    }

    /// Writes the ONNX file atomically; returns its size in bytes.
    pub fn write_onnx(&self, out: &Path) -> anyhow::Result<usize> {
        let bytes = self.to_onnx().encode_to_vec();
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("creating the folder of {}", out.display()))?;
        }
        crate::atomic_write::write_atomic(out, &bytes)
            .with_context(|| format!("writing {}", out.display()))?;
        Ok(bytes.len())
    }

    /// The exported file run by tract, reading the same slice of the env's observation.
    pub fn runtime(&self, onnx: &Path) -> anyhow::Result<OnnxActor> {
        let lstm = self.shape.lstm();
        OnnxActor::load(onnx, self.obs_range.clone(), lstm, self.robot.dof())
    }
}

/// The robot a checkpoint drives, with the env's `action_scale` in force.
fn load_robot(file: &Path, robot: &str, env: &EnvConfig) -> anyhow::Result<Robot> {
    let path = find_robot_config(robot)
        .with_context(|| format!("{}: the robot it was trained on", file.display()))?;
    let mut r = Robot::load(&path)
        .with_context(|| format!("{}: the robot it was trained on", file.display()))?;
    r.config.action_scale = env.action_scale_for(r.config.action_scale);
    Ok(r)
}

fn slot_names(layout: &ObsLayout, range: std::ops::Range<usize>) -> Vec<String> {
    layout.slot_names()[range]
        .iter()
        .map(|s| s.to_string())
        .collect()
}
