//! An exported ONNX policy run by tract, a Rust ONNX runtime: the check that `export` runs on
//! its own output, and what the export tests compare with gaitforge's own actions.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use tract_onnx::prelude::*;

use super::policy_graph::{ACTIONS, C_IN, H_IN, OBS};

/// An ONNX actor for one robot at a time (batch 1), with the LSTM state fed back when the
/// graph has one.
pub struct OnnxActor {
    plan: Arc<TypedRunnableModel>,
    /// Which slice of the env's actor observation the graph's `obs` is.
    obs: std::ops::Range<usize>,
    /// `[layers, 1, hidden]` states, layer-major, when the graph is recurrent.
    state: Option<(usize, usize)>,
    h: Vec<f32>,
    c: Vec<f32>,
    actions: usize,
    file: PathBuf,
}

impl OnnxActor {
    /// Loads `file`. `obs` is the slice of the env's actor observation the graph reads;
    /// `state`, (layers, hidden) for a graph with `h_in` / `c_in`.
    pub fn load(
        file: &Path,
        obs: std::ops::Range<usize>,
        state: Option<(usize, usize)>,
        actions: usize,
    ) -> anyhow::Result<OnnxActor> {
        let mut model = tract_onnx::onnx()
            .model_for_path(file)
            .with_context(|| format!("{}: reading the ONNX model", file.display()))?;
        let inputs: Vec<String> = model
            .input_outlets()?
            .iter()
            .map(|o| model.node(o.node).name.clone())
            .collect();
        let expected: Vec<&str> = match state {
            None => vec![OBS],
            Some(_) => vec![OBS, H_IN, C_IN],
        };
        anyhow::ensure!(
            inputs == expected,
            "{}: graph inputs {inputs:?}, expected {expected:?}",
            file.display()
        );
        model = model.with_input_fact(0, f32::fact([1, obs.len()]).into())?;
        if let Some((layers, hidden)) = state {
            for k in 1..3 {
                model = model.with_input_fact(k, f32::fact([layers, 1, hidden]).into())?;
            }
        }
        let plan = model
            .into_optimized()
            .and_then(|m| m.into_runnable())
            .with_context(|| format!("{}: preparing the ONNX model to run", file.display()))?;
        let len = state.map_or(0, |(l, h)| l * h);
        Ok(OnnxActor {
            plan,
            obs,
            state,
            h: vec![0.0; len],
            c: vec![0.0; len],
            actions,
            file: file.to_path_buf(),
        })
    }

    /// One step on the env's actor observation `actor_obs`: the graph's `actions` and
    /// `joint_targets`; a recurrent graph's state is carried to the next call.
    pub fn step(&mut self, actor_obs: &[f32]) -> anyhow::Result<OnnxStep> {
        let obs = &actor_obs[self.obs.clone()];
        let mut inputs: TVec<TValue> = tvec![Tensor::from_shape(&[1, obs.len()], obs)?.into()];
        if let Some((layers, hidden)) = self.state {
            inputs.push(Tensor::from_shape(&[layers, 1, hidden], &self.h)?.into());
            inputs.push(Tensor::from_shape(&[layers, 1, hidden], &self.c)?.into());
        }
        let out = self
            .plan
            .run(inputs)
            .with_context(|| format!("{}: running the ONNX model", self.file.display()))?;
        let values = |i: usize| -> anyhow::Result<Vec<f32>> {
            Ok(out[i]
                .to_plain_array_view::<f32>()?
                .iter()
                .copied()
                .collect())
        };
        // Outputs in graph order: actions, joint_targets, then h_out and c_out (students).
        let step = OnnxStep {
            actions: values(0)?,
            joint_targets: values(1)?,
        };
        anyhow::ensure!(
            step.actions.len() == self.actions && step.joint_targets.len() == self.actions,
            "{}: `{ACTIONS}` has {} values, the robot {} joints",
            self.file.display(),
            step.actions.len(),
            self.actions
        );
        if self.state.is_some() {
            self.h = values(2)?;
            self.c = values(3)?;
        }
        Ok(step)
    }

    /// Zeroes the LSTM state, as at the start of an episode.
    pub fn reset(&mut self) {
        self.h.fill(0.0);
        self.c.fill(0.0);
    }
}

/// What one step of an [`OnnxActor`] gave.
#[derive(Debug, Clone, PartialEq)]
pub struct OnnxStep {
    pub actions: Vec<f32>,
    pub joint_targets: Vec<f32>,
}
