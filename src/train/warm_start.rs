//! Warm start (`init_from`): a stage-1 actor copied into a stage-2 actor so that, at the start,
//! the new actor computes what the old one did on the inputs they share (docs/learning.md,
//! "Warm start").
//!
//! - Layer k of the stage-1 actor (`actor.{2k}`) goes into the top-left block of layer k of the
//!   new actor (the low-level net when the new actor has encoders); the new actor's layers must
//!   be as many and at least as wide. Rows of extra units keep their fresh initialization; the
//!   next layer's columns that read them are zeroed, so they start out silent.
//! - First layer: each input slot of the new actor found by name in the stage-1 observation
//!   (proprioception, command) gets the stage-1 column; the encoder latents and slots the
//!   stage-1 actor never saw get zero columns. Stage-1 inputs the new actor lacks (the gait
//!   clock) are dropped: the copied actor acts as the stage-1 actor would with them at zero.
//! - Output layer: when the two runs' action scales differ, its weights and bias are scaled by
//!   old / new, so the joint targets stay the same (exactly before a tanh output, to first
//!   order through one).
//! - `log_std` is not copied: the run starts from `policy.init_noise_std`. Stage 1 ends with a
//!   narrow policy (std 0.19 for the shipped hexapod), too narrow to explore new terrain
//!   (docs/learning.md, "Warm start", has the run). The critic is not copied either: its
//!   inputs and its reward differ.

use std::path::Path;

use anyhow::Context;

use super::{load_policy_checkpoint, read_training_metadata};
use crate::env::VecEnv;
use crate::eval::checkpoint_file;
use crate::nn::ParamStore;
use crate::rl::ActorCritic;
use crate::robot::{RobotConfig, robot_config_path};

/// Copies the actor of the stage-1 checkpoint (or policy folder) at `source` into `ac`;
/// returns a line that says what was copied.
pub fn warm_start(source: &Path, env: &VecEnv, ac: &mut ActorCritic) -> anyhow::Result<String> {
    let file = checkpoint_file(source);
    let ctx = || format!("init_from: {}", file.display());
    let meta = read_training_metadata(&file).with_context(ctx)?;
    let robot = &env.robot().config.name;
    if &meta.robot != robot {
        anyhow::bail!(
            "init_from: {} is a policy of robot `{}`, this run trains `{robot}`",
            file.display(),
            meta.robot
        );
    }
    let mut old = ActorCritic::new(
        &meta.config.policy,
        meta.observation_layout.size,
        Some(meta.critic_layout.size),
        env.num_actions(),
    );
    load_policy_checkpoint(&file, &mut old).with_context(ctx)?;

    // Which column of the stage-1 observation feeds each input of the new first layer.
    let old_slots = meta.observation_layout.slot_names();
    let new_slots = env.actor_layout.slot_names();
    let (skip, inputs): (usize, Vec<&str>) = match ac.encoded_actor() {
        Some(e) => {
            let p = e.layout.proprio;
            (
                e.layout.terrain.latent + e.layout.privileged.latent,
                new_slots[p.offset..p.end()].to_vec(),
            )
        }
        None => (0, new_slots),
    };
    let mut sources: Vec<Option<usize>> = vec![None; skip];
    sources.extend(
        inputs
            .iter()
            .map(|name| old_slots.iter().position(|o| o == name)),
    );
    let mapped = sources.iter().filter(|s| s.is_some()).count();
    let dropped: Vec<&str> = old_slots
        .iter()
        .enumerate()
        .filter(|(k, _)| !sources.contains(&Some(*k)))
        .map(|(_, name)| *name)
        .collect();

    let layers = copy_layers(&old.params, &mut ac.params, &sources, &file)?;
    let mut line = format!(
        "warm start from {}: {layers} actor layers copied, {mapped} of {} first-layer inputs \
         mapped",
        file.display(),
        sources.len()
    );
    // The same joint targets under another action scale: the output layer times old / new.
    let robot_scale = RobotConfig::from_path(&robot_config_path(&meta.robot))
        .with_context(ctx)?
        .action_scale;
    let old_scale = meta.config.env.action_scale_for(robot_scale);
    let new_scale = env.robot().config.action_scale;
    if old_scale != new_scale {
        let ratio = (old_scale / new_scale) as f32;
        for part in ["weight", "bias"] {
            let name = format!("actor.{}.{part}", 2 * (layers - 1));
            let id = ac
                .params
                .find(&name)
                .map(|t| t.id)
                .with_context(|| format!("init_from: this actor has no tensor `{name}`"))?;
            for v in ac.params.get_mut(id) {
                *v *= ratio;
            }
        }
        line.push_str(&format!(
            "; output layer scaled by {ratio} (action scale {old_scale} there, {new_scale} here)"
        ));
    }
    if !dropped.is_empty() {
        line.push_str(&format!(
            "; {} stage-1 inputs this actor does not see were dropped ({} ...)",
            dropped.len(),
            dropped[0]
        ));
    }
    Ok(line)
}

/// A tensor's shape and values.
fn tensor<'a>(store: &'a ParamStore, name: &str) -> Option<(Vec<usize>, &'a [f32])> {
    store.find(name).map(|t| (t.shape.clone(), store.get(t.id)))
}

fn shape_error(file: &Path, name: &str, old: &[usize], new: &[usize], why: &str) -> anyhow::Error {
    anyhow::anyhow!(
        "init_from: {}: tensor `{name}` is {old:?} in the stage-1 policy and {new:?} in this \
         actor; {why}",
        file.display()
    )
}

/// Copies `actor.{2k}` layer by layer (see the module documentation); returns the layer count.
fn copy_layers(
    old: &ParamStore,
    new: &mut ParamStore,
    first_sources: &[Option<usize>],
    file: &Path,
) -> anyhow::Result<usize> {
    let mut k = 0;
    // Width of the previous stage-1 layer (the rows copied into the previous new layer).
    let mut prev_rows = 0;
    loop {
        let (w, b) = (
            format!("actor.{}.weight", 2 * k),
            format!("actor.{}.bias", 2 * k),
        );
        let (old_w, new_w) = (
            tensor(old, &w),
            new.find(&w).map(|t| (t.shape.clone(), t.id)),
        );
        let (Some((os, ov)), Some((ns, nid))) = (old_w, new_w) else {
            match (tensor(old, &w).is_some(), new.find(&w).is_some()) {
                (false, false) => return Ok(k),
                (old_has, _) => {
                    let (o, n) = if old_has {
                        ("has", "lacks")
                    } else {
                        ("lacks", "has")
                    };
                    anyhow::bail!(
                        "init_from: {}: the stage-1 actor {o} tensor `{w}` and this actor {n} it: \
                         the warm start needs as many actor layers",
                        file.display()
                    );
                }
            }
        };
        let (o_out, o_in, n_out, n_in) = (os[0], os[1], ns[0], ns[1]);
        // Inputs of later layers are the previous layer's units: as wide, and fed by it.
        if n_out < o_out || (k > 0 && (n_in < o_in || o_in != prev_rows)) {
            return Err(shape_error(
                file,
                &w,
                &os,
                &ns,
                "a layer is copied into one at least as wide",
            ));
        }
        let values = new.get_mut(nid);
        if k == 0 {
            if first_sources.len() != n_in {
                return Err(shape_error(
                    file,
                    &w,
                    &os,
                    &ns,
                    "the first layer's inputs do not match this actor's observation",
                ));
            }
            for r in 0..o_out {
                for (c, src) in first_sources.iter().enumerate() {
                    values[r * n_in + c] = src.map_or(0.0, |s| ov[r * o_in + s]);
                }
            }
        } else {
            for r in 0..n_out {
                for c in 0..n_in {
                    values[r * n_in + c] = if c >= o_in {
                        0.0
                    } else if r < o_out {
                        ov[r * o_in + c]
                    } else {
                        values[r * n_in + c]
                    };
                }
            }
        }
        let (_, obias) = tensor(old, &b)
            .with_context(|| format!("init_from: {}: no tensor `{b}`", file.display()))?;
        let obias = obias.to_vec();
        let nb = new
            .find(&b)
            .map(|t| t.id)
            .with_context(|| format!("init_from: this actor has no tensor `{b}`"))?;
        new.get_mut(nb)[..o_out].copy_from_slice(&obias);
        prev_rows = o_out;
        k += 1;
    }
}
