//! The deterministic actor of a checkpoint as an ONNX graph: observation clip, the networks
//! with the checkpoint's own tensors, the mean action and the joint targets it asks for. The
//! layout of inputs and outputs is in `docs/deploy.md`.

use tract_onnx::pb;

use super::onnx_graph::{Attr, Dim, GraphBuilder};
use crate::nn::activation::LEAKY_RELU_SLOPE;
use crate::nn::{Activation, ParamStore};
use crate::rl::config::ObsSlice;

/// Graph input: the observation.
pub const OBS: &str = "obs";
/// Graph input: the LSTM hidden state `[layers, batch, hidden]` (students only).
pub const H_IN: &str = "h_in";
/// Graph input: the LSTM cell state `[layers, batch, hidden]` (students only).
pub const C_IN: &str = "c_in";
/// Graph output: the mean action, `[batch, joints]`.
pub const ACTIONS: &str = "actions";
/// Graph output: q0 + action_scale x clip(actions), rad, `[batch, joints]`.
pub const JOINT_TARGETS: &str = "joint_targets";
/// Graph output: the LSTM hidden state after this step (students only).
pub const H_OUT: &str = "h_out";
/// Graph output: the LSTM cell state after this step (students only).
pub const C_OUT: &str = "c_out";

const BATCH: Dim = Dim::Named("batch");

/// Which networks an actor has, as its parameter names and slices say. Slices are of the
/// graph's observation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActorShape {
    /// One MLP `actor.*` on the whole observation (stage 1).
    Mlp,
    /// The stage-2 teacher: `terrain_encoder.*` and `privileged_encoder.*` on their slices of
    /// the observation, then `actor.*` on [l_e, l_p, proprio].
    Teacher {
        terrain: ObsSlice,
        privileged: ObsSlice,
        proprio: ObsSlice,
    },
    /// The student: LSTM `memory.*` on `memory_input`, g_m `latent.*` on its last layer's
    /// hidden state, `actor.*` on [latent, proprio].
    Student {
        memory_input: ObsSlice,
        proprio: ObsSlice,
        layers: usize,
        hidden: usize,
    },
}

impl ActorShape {
    /// `mlp`, `teacher` or `student`, as in the file's `gaitforge.kind`.
    pub fn name(self) -> &'static str {
        match self {
            ActorShape::Mlp => "mlp",
            ActorShape::Teacher { .. } => "teacher",
            ActorShape::Student { .. } => "student",
        }
    }

    /// (layers, hidden) of a student's LSTM.
    pub fn lstm(self) -> Option<(usize, usize)> {
        match self {
            ActorShape::Student { layers, hidden, .. } => Some((layers, hidden)),
            _ => None,
        }
    }
}

/// Everything the graph computes besides the networks.
pub struct ActorGraphSpec<'a> {
    pub shape: ActorShape,
    /// The checkpoint's tensors, by their names.
    pub params: &'a ParamStore,
    /// Observation size (the graph's `obs` input).
    pub obs_dim: usize,
    /// Observations are clipped to +-this before the networks, as the env does.
    pub obs_clip: f32,
    pub hidden_activation: Activation,
    pub output_activation: Activation,
    /// Actions are clipped to +-this before they become joint targets.
    pub clip_actions: f32,
    pub action_scale: f32,
    pub nominal_pose: Vec<f32>,
}

impl ActorGraphSpec<'_> {
    /// The graph: inputs `obs` (and `h_in`, `c_in`), outputs `actions`, `joint_targets` (and
    /// `h_out`, `c_out`).
    pub fn build(&self) -> pb::GraphProto {
        let mut g = GraphBuilder::default();
        let n_act = self.nominal_pose.len();
        let raw = g.input(
            OBS,
            &[BATCH, Dim::Fixed(self.obs_dim)],
            "observation as gaitforge assembles it (docs/observations.md), one row per robot",
        );
        let lo = g.constant("obs_clip_min", &[], &[-self.obs_clip]);
        let hi = g.constant("obs_clip_max", &[], &[self.obs_clip]);
        let obs = g.node("Clip", &[&raw, &lo, &hi], &[], Some("obs_clipped"));
        let acts = self.hidden_activation;
        let mut state_out = None;
        // Each kind builds the low-level net's input; `actor.*` then acts on it.
        let params = self.params;
        let low_in = match self.shape {
            ActorShape::Mlp => obs,
            ActorShape::Teacher {
                terrain,
                privileged,
                proprio,
            } => {
                let ie = columns(&mut g, &obs, terrain, "terrain_input");
                let sp = columns(&mut g, &obs, privileged, "privileged_input");
                let op = columns(&mut g, &obs, proprio, "proprio_input");
                let linear = Activation::Identity;
                let le = mlp(&mut g, params, "terrain_encoder", &ie, acts, linear);
                let lp = mlp(&mut g, params, "privileged_encoder", &sp, acts, linear);
                concat(&mut g, &[&le, &lp, &op], 1, "low_level_input")
            }
            ActorShape::Student {
                memory_input,
                proprio,
                layers,
                hidden,
            } => {
                let state = [Dim::Fixed(layers), BATCH, Dim::Fixed(hidden)];
                let doc = "LSTM state [layers, batch, hidden]: zeros at the start of an \
                           episode, then the previous step's output";
                let h_in = g.input(H_IN, &state, doc);
                let c_in = g.input(C_IN, &state, doc);
                let x = columns(&mut g, &obs, memory_input, "memory_input");
                let (top, h_out, c_out) = lstm(&mut g, params, &x, &h_in, &c_in, layers, hidden);
                state_out = Some((h_out, c_out, state));
                let latent = mlp(&mut g, params, "latent", &top, acts, Activation::Identity);
                let op = columns(&mut g, &obs, proprio, "proprio_input");
                concat(&mut g, &[&latent, &op], 1, "low_level_input")
            }
        };
        let mean = mlp(
            &mut g,
            params,
            "actor",
            &low_in,
            acts,
            self.output_activation,
        );
        let act_dims = [BATCH, Dim::Fixed(n_act)];
        g.output(&mean, ACTIONS, &act_dims, "mean action, in action units");
        let lo = g.constant("action_clip_min", &[], &[-self.clip_actions]);
        let hi = g.constant("action_clip_max", &[], &[self.clip_actions]);
        let clipped = g.node("Clip", &[ACTIONS, &lo, &hi], &[], None);
        let scale = g.constant("action_scale", &[], &[self.action_scale]);
        let offset = g.node("Mul", &[&clipped, &scale], &[], None);
        let q0 = g.constant("nominal_pose", &[n_act], &self.nominal_pose);
        let targets = g.node("Add", &[&offset, &q0], &[], Some(JOINT_TARGETS));
        g.output(
            &targets,
            JOINT_TARGETS,
            &act_dims,
            "PD targets q0 + action_scale x clip(actions), rad, in joint order",
        );
        if let Some((h_out, c_out, state)) = state_out {
            let doc = "LSTM state after this step: feed it back as h_in / c_in";
            g.output(&h_out, H_OUT, &state, doc);
            g.output(&c_out, C_OUT, &state, doc);
        }
        g.build("gaitforge_actor", "gaitforge policy: deterministic actor")
    }
}

/// Columns `slice` of `[batch, n]` `x`.
fn columns(g: &mut GraphBuilder, x: &str, slice: ObsSlice, name: &str) -> String {
    let idx: Vec<i64> = (slice.offset..slice.end()).map(|i| i as i64).collect();
    let idx = g.constant_i64(&format!("{name}_columns"), &[idx.len()], &idx);
    g.node("Gather", &[x, &idx], &[Attr::Int("axis", 1)], Some(name))
}

fn concat(g: &mut GraphBuilder, parts: &[&str], axis: i64, name: &str) -> String {
    g.node("Concat", parts, &[Attr::Int("axis", axis)], Some(name))
}

/// A parameter's values and shape; panics on a name the network does not have (the caller
/// built `params` from the checkpoint's own config).
fn tensor<'p>(params: &'p ParamStore, name: &str) -> (&'p [f32], &'p [usize]) {
    let spec = params
        .find(name)
        .unwrap_or_else(|| panic!("onnx export: no tensor {name}"));
    (params.get(spec.id), &spec.shape)
}

/// The MLP `prefix.0`, `prefix.2`, ... on `[batch, in]` `x`: Gemm (y = x W^T + b) per layer,
/// `hidden` after all but the last, `output` after the last.
fn mlp(
    g: &mut GraphBuilder,
    params: &ParamStore,
    prefix: &str,
    x: &str,
    hidden: Activation,
    output: Activation,
) -> String {
    let layers = (0..)
        .step_by(2)
        .take_while(|k| params.find(&format!("{prefix}.{k}.weight")).is_some())
        .collect::<Vec<usize>>();
    assert!(!layers.is_empty(), "onnx export: no layers under {prefix}");
    let mut y = x.to_string();
    for (i, k) in layers.iter().enumerate() {
        let (w, w_shape) = tensor(params, &format!("{prefix}.{k}.weight"));
        let (b, b_shape) = tensor(params, &format!("{prefix}.{k}.bias"));
        let w = g.constant(&format!("{prefix}.{k}.weight"), w_shape, w);
        let b = g.constant(&format!("{prefix}.{k}.bias"), b_shape, b);
        let z = g.node(
            "Gemm",
            &[&y, &w, &b],
            &[Attr::Int("transB", 1)],
            Some(&format!("{prefix}.{k}")),
        );
        let act = if i + 1 == layers.len() {
            output
        } else {
            hidden
        };
        y = activation(g, &z, act);
    }
    y
}

fn activation(g: &mut GraphBuilder, x: &str, act: Activation) -> String {
    match act {
        Activation::Identity => x.to_string(),
        Activation::Elu => g.node("Elu", &[x], &[Attr::Float("alpha", 1.0)], None),
        Activation::Tanh => g.node("Tanh", &[x], &[], None),
        Activation::LeakyRelu => g.node(
            "LeakyRelu",
            &[x],
            &[Attr::Float("alpha", LEAKY_RELU_SLOPE)],
            None,
        ),
    }
}

/// One step of the stacked LSTM `memory.*` (PyTorch's `nn.LSTM` tensors, gates i, f, g, o):
/// per layer c' = f c + i g, h' = o tanh(c'). Returns the top layer's h' `[batch, hidden]` and
/// the stacked states `[layers, batch, hidden]`.
fn lstm(
    g: &mut GraphBuilder,
    params: &ParamStore,
    x: &str,
    h_in: &str,
    c_in: &str,
    layers: usize,
    hidden: usize,
) -> (String, String, String) {
    let axis0 = g.constant_i64("lstm_state_axis", &[1], &[0]);
    let mut input = x.to_string();
    let (mut hs, mut cs) = (Vec::new(), Vec::new());
    for k in 0..layers {
        let layer = g.constant_i64(&format!("lstm_layer_{k}"), &[], &[k as i64]);
        let h = g.node("Gather", &[h_in, &layer], &[Attr::Int("axis", 0)], None);
        let c = g.node("Gather", &[c_in, &layer], &[Attr::Int("axis", 0)], None);
        let (w_ih, ih_shape) = tensor(params, &format!("memory.weight_ih_l{k}"));
        let (w_hh, _) = tensor(params, &format!("memory.weight_hh_l{k}"));
        let (b_ih, _) = tensor(params, &format!("memory.bias_ih_l{k}"));
        let (b_hh, _) = tensor(params, &format!("memory.bias_hh_l{k}"));
        let in_dim = ih_shape[1];
        let mut gates = Vec::new();
        for (q, name) in ["i", "f", "g", "o"].iter().enumerate() {
            let rows = q * hidden..(q + 1) * hidden;
            let w = &w_ih[rows.start * in_dim..rows.end * in_dim];
            let w = g.constant(&format!("memory.l{k}.{name}.w_ih"), &[hidden, in_dim], w);
            // MatMul's right operand is [in, out]: the recurrent weights go in transposed.
            let mut u_t = vec![0f32; hidden * hidden];
            for r in 0..hidden {
                for c in 0..hidden {
                    u_t[c * hidden + r] = w_hh[(rows.start + r) * hidden + c];
                }
            }
            let u = g.constant(
                &format!("memory.l{k}.{name}.w_hh_t"),
                &[hidden, hidden],
                &u_t,
            );
            let bias: Vec<f32> = rows.clone().map(|r| b_ih[r] + b_hh[r]).collect();
            let b = g.constant(&format!("memory.l{k}.{name}.bias"), &[hidden], &bias);
            let from_x = g.node("Gemm", &[&input, &w, &b], &[Attr::Int("transB", 1)], None);
            let from_h = g.node("MatMul", &[&h, &u], &[], None);
            let pre = g.node("Add", &[&from_x, &from_h], &[], None);
            let op = if *name == "g" { "Tanh" } else { "Sigmoid" };
            gates.push(g.node(op, &[&pre], &[], None));
        }
        let [i, f, gg, o] = [&gates[0], &gates[1], &gates[2], &gates[3]];
        let keep = g.node("Mul", &[f, &c], &[], None);
        let write = g.node("Mul", &[i, gg], &[], None);
        let c_new = g.node("Add", &[&keep, &write], &[], None);
        let squashed = g.node("Tanh", &[&c_new], &[], None);
        let h_new = g.node("Mul", &[o, &squashed], &[], None);
        hs.push(g.node("Unsqueeze", &[&h_new, &axis0], &[], None));
        cs.push(g.node("Unsqueeze", &[&c_new, &axis0], &[], None));
        input = h_new;
    }
    let hs: Vec<&str> = hs.iter().map(String::as_str).collect();
    let cs: Vec<&str> = cs.iter().map(String::as_str).collect();
    let h_out = concat(g, &hs, 0, "lstm_h_stacked");
    let c_out = concat(g, &cs, 0, "lstm_c_stacked");
    (input, h_out, c_out)
}
