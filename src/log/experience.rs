//! The experience dataset: the AMP states of a stage-1 rollout, which stage 2's discriminator
//! imitates. One MCAP file, readable by the `mcap` CLI and Foxglove:
//!
//! - **metadata record** `gaitforge.experience` (string map): `format_version` (`"1"`),
//!   `gaitforge_version`, `robot`, `dt` (policy step, s), `amp_dim`, `layout` (JSON array of
//!   the AMP slot names, `VecEnv::amp_layout.slot_names()`), `commands` (JSON array of
//!   `{"name", "velocity": [vx, vy, yaw_rate], "steps"}`, the command sequence), `policy`
//!   (where the actions came from), `frames` (message count), `resets` (episodes that ended
//!   during the recording; 0 for a clean dataset).
//! - **topic** `/experience`, message encoding `json`, schema `gaitforge.ExperienceFrame`
//!   (encoding `jsonschema`, [`EXPERIENCE_FRAME_SCHEMA`]): one message per policy step,
//!   `{"step": u64, "time": s, "command": [vx, vy, yaw_rate], "amp_state": [f32; amp_dim]}`,
//!   log time = `time` in ns. `amp_state` at step k is the state the policy acted from at
//!   time k dt; `command` is the command of that step (m/s in the yaw frame, rad/s).
//!
//! See also `docs/mcap.md`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::DatasetError;
use super::mcap_io::{JsonMcapWriter, read_mcap};

/// Version of the layout above; readers refuse any other.
pub const EXPERIENCE_FORMAT_VERSION: u32 = 1;
pub const EXPERIENCE_TOPIC: &str = "/experience";
pub const EXPERIENCE_SCHEMA_NAME: &str = "gaitforge.ExperienceFrame";
pub const EXPERIENCE_METADATA_NAME: &str = "gaitforge.experience";

/// JSON Schema of one `/experience` message.
pub const EXPERIENCE_FRAME_SCHEMA: &str = r#"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "gaitforge.ExperienceFrame",
  "description": "One policy step of a gaitforge experience dataset. Slot names of amp_state are in the file's gaitforge.experience metadata record (key layout).",
  "type": "object",
  "properties": {
    "step": {"type": "integer", "minimum": 0, "description": "Policy step index from 0"},
    "time": {"type": "number", "description": "Time since the first frame, s"},
    "command": {
      "type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3,
      "description": "Velocity command: vx, vy (m/s, yaw frame), yaw rate (rad/s)"
    },
    "amp_state": {
      "type": "array", "items": {"type": "number"},
      "description": "AMP state: q, qdot (joint order), base linear velocity (m/s, base frame), base angular velocity (rad/s, base frame)"
    }
  },
  "required": ["step", "time", "command", "amp_state"]
}"#;

/// One segment of the command sequence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommandSegment {
    pub name: String,
    /// vx, vy (m/s, yaw frame), yaw rate (rad/s).
    pub velocity: [f64; 3],
    /// Policy steps the segment lasts.
    pub steps: usize,
}

/// What an experience file says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperienceMeta {
    pub format_version: u32,
    pub gaitforge_version: String,
    pub robot: String,
    /// Policy step, s.
    pub dt: f64,
    /// AMP slot names, in `amp_state` order.
    pub layout: Vec<String>,
    /// The command sequence driven through.
    pub commands: Vec<CommandSegment>,
    /// Where the actions came from (a checkpoint path, "zero", ...).
    pub policy: String,
    /// Episodes that ended (falls, timeouts) during the recording.
    pub resets: u32,
}

impl ExperienceMeta {
    /// Metadata of this gaitforge version.
    pub fn new(
        robot: &str,
        layout: Vec<String>,
        dt: f64,
        commands: Vec<CommandSegment>,
        policy: &str,
    ) -> ExperienceMeta {
        ExperienceMeta {
            format_version: EXPERIENCE_FORMAT_VERSION,
            gaitforge_version: env!("CARGO_PKG_VERSION").into(),
            robot: robot.into(),
            dt,
            layout,
            commands,
            policy: policy.into(),
            resets: 0,
        }
    }
}

/// One policy step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperienceFrame {
    pub step: u64,
    /// s since the first frame.
    pub time: f64,
    /// vx, vy (m/s, yaw frame), yaw rate (rad/s).
    pub command: [f64; 3],
    /// `[layout.len()]`.
    pub amp_state: Vec<f32>,
}

/// A whole dataset in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Experience {
    pub meta: ExperienceMeta,
    pub frames: Vec<ExperienceFrame>,
}

impl Experience {
    /// AMP state size.
    pub fn dim(&self) -> usize {
        self.meta.layout.len()
    }

    /// The AMP states, `[frames, dim]` row-major.
    pub fn states(&self) -> Vec<f32> {
        self.frames
            .iter()
            .flat_map(|f| f.amp_state.iter().copied())
            .collect()
    }

    /// Why this dataset's layout differs from `expected` (an env's AMP slot names), if it does.
    pub fn layout_mismatch(&self, expected: &[&str]) -> Option<String> {
        let have = &self.meta.layout;
        if have.len() != expected.len() {
            return Some(format!(
                "the dataset has {} AMP slots, the env {}",
                have.len(),
                expected.len()
            ));
        }
        have.iter()
            .zip(expected)
            .position(|(a, b)| a != b)
            .map(|i| {
                format!(
                    "slot {i} is `{}` in the dataset, `{}` in the env",
                    have[i], expected[i]
                )
            })
    }
}

/// Writes the dataset to `path` atomically (temporary file, then rename).
pub fn write_experience(
    path: &Path,
    meta: &ExperienceMeta,
    frames: &[ExperienceFrame],
) -> Result<(), DatasetError> {
    for (i, f) in frames.iter().enumerate() {
        let bad = |reason: String| DatasetError::Message {
            path: path.to_path_buf(),
            topic: EXPERIENCE_TOPIC.into(),
            index: i,
            reason,
        };
        if f.amp_state.len() != meta.layout.len() {
            return Err(bad(format!(
                "amp_state has {} values, the layout {}",
                f.amp_state.len(),
                meta.layout.len()
            )));
        }
        if !f.amp_state.iter().all(|v| v.is_finite()) || !f.command.iter().all(|v| v.is_finite()) {
            return Err(bad("non-finite value".into()));
        }
    }
    let mut entries = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        entries.insert(k.to_string(), v);
    };
    put("format_version", meta.format_version.to_string());
    put("gaitforge_version", meta.gaitforge_version.clone());
    put("robot", meta.robot.clone());
    put("dt", format!("{}", meta.dt));
    put("amp_dim", meta.layout.len().to_string());
    put("layout", to_json(&meta.layout));
    put("commands", to_json(&meta.commands));
    put("policy", meta.policy.clone());
    put("frames", frames.len().to_string());
    put("resets", meta.resets.to_string());

    let mut w = JsonMcapWriter::create(path)?;
    w.metadata(EXPERIENCE_METADATA_NAME, entries)?;
    let channel = w.channel(
        EXPERIENCE_TOPIC,
        EXPERIENCE_SCHEMA_NAME,
        EXPERIENCE_FRAME_SCHEMA,
    )?;
    for f in frames {
        w.write(channel, seconds_to_ns(f.time), f)?;
    }
    w.finish()
}

/// Reads a dataset written by [`write_experience`], checking it thoroughly: MCAP integrity,
/// the metadata record and format version, every message's schema and shape, the frame count.
pub fn read_experience(path: &Path) -> Result<Experience, DatasetError> {
    let contents = read_mcap(path)?;
    let Some(md) = contents.metadata_named(EXPERIENCE_METADATA_NAME) else {
        let names: Vec<&str> = contents.metadata.iter().map(|(n, _)| n.as_str()).collect();
        return Err(DatasetError::Foreign {
            path: path.to_path_buf(),
            what: "experience dataset",
            reason: format!(
                "no `{EXPERIENCE_METADATA_NAME}` metadata record (metadata: [{}]; messages: {})",
                names.join(", "),
                contents.describe()
            ),
        });
    };
    let key_error = |key: &str, reason: String| DatasetError::Metadata {
        path: path.to_path_buf(),
        key: key.into(),
        reason,
    };
    let get = |key: &str| md.get(key).ok_or_else(|| key_error(key, "missing".into()));
    let version = get("format_version")?;
    if version.trim() != EXPERIENCE_FORMAT_VERSION.to_string() {
        return Err(DatasetError::Version {
            path: path.to_path_buf(),
            what: "experience dataset",
            found: version.clone(),
            expected: EXPERIENCE_FORMAT_VERSION,
        });
    }
    fn parse<T: std::str::FromStr>(s: &str) -> Result<T, String>
    where
        T::Err: std::fmt::Display,
    {
        s.trim().parse::<T>().map_err(|e| format!("{s:?}: {e}"))
    }
    let json = |key: &str| -> Result<serde_json::Value, DatasetError> {
        serde_json::from_str(get(key)?).map_err(|e| key_error(key, e.to_string()))
    };
    let layout: Vec<String> =
        serde_json::from_value(json("layout")?).map_err(|e| key_error("layout", e.to_string()))?;
    let commands: Vec<CommandSegment> = serde_json::from_value(json("commands")?)
        .map_err(|e| key_error("commands", e.to_string()))?;
    let dt: f64 = parse(get("dt")?).map_err(|e| key_error("dt", e))?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(key_error("dt", format!("must be positive, got {dt}")));
    }
    let expected_frames: usize = parse(get("frames")?).map_err(|e| key_error("frames", e))?;
    let amp_dim: usize = parse(get("amp_dim")?).map_err(|e| key_error("amp_dim", e))?;
    if amp_dim != layout.len() {
        return Err(DatasetError::Layout {
            path: path.to_path_buf(),
            reason: format!(
                "amp_dim is {amp_dim} but the layout names {} slots",
                layout.len()
            ),
        });
    }
    let meta = ExperienceMeta {
        format_version: EXPERIENCE_FORMAT_VERSION,
        gaitforge_version: get("gaitforge_version")?.clone(),
        robot: get("robot")?.clone(),
        dt,
        layout,
        commands,
        policy: md.get("policy").cloned().unwrap_or_default(),
        resets: parse(get("resets")?).map_err(|e| key_error("resets", e))?,
    };

    let mut frames = Vec::with_capacity(expected_frames);
    for m in contents
        .messages
        .iter()
        .filter(|m| m.topic == EXPERIENCE_TOPIC)
    {
        let index = frames.len();
        let bad = |reason: String| DatasetError::Message {
            path: path.to_path_buf(),
            topic: EXPERIENCE_TOPIC.into(),
            index,
            reason,
        };
        if m.schema_name.as_deref() != Some(EXPERIENCE_SCHEMA_NAME) || m.message_encoding != "json"
        {
            return Err(DatasetError::Foreign {
                path: path.to_path_buf(),
                what: "experience dataset",
                reason: format!(
                    "{EXPERIENCE_TOPIC} carries schema {:?} with encoding {:?}, expected \
                     {EXPERIENCE_SCHEMA_NAME:?} in \"json\"",
                    m.schema_name.as_deref().unwrap_or("none"),
                    m.message_encoding
                ),
            });
        }
        let frame: ExperienceFrame =
            serde_json::from_slice(&m.data).map_err(|e| bad(e.to_string()))?;
        if frame.amp_state.len() != meta.layout.len() {
            return Err(DatasetError::Layout {
                path: path.to_path_buf(),
                reason: format!(
                    "frame {index} has {} AMP values, the layout names {}",
                    frame.amp_state.len(),
                    meta.layout.len()
                ),
            });
        }
        if frame.step != index as u64 {
            return Err(bad(format!(
                "step {} out of order (expected {index})",
                frame.step
            )));
        }
        frames.push(frame);
    }
    if frames.len() != expected_frames {
        return Err(DatasetError::Incomplete {
            path: path.to_path_buf(),
            reason: format!(
                "the metadata promises {expected_frames} frames, {EXPERIENCE_TOPIC} holds {}",
                frames.len()
            ),
        });
    }
    Ok(Experience { meta, frames })
}

/// [`read_experience`], then checks that the dataset's AMP layout is `expected` (the env's
/// `amp_layout.slot_names()`), so stage 2 never imitates a differently ordered state.
pub fn read_experience_for(path: &Path, expected: &[&str]) -> Result<Experience, DatasetError> {
    let exp = read_experience(path)?;
    if let Some(reason) = exp.layout_mismatch(expected) {
        return Err(DatasetError::Layout {
            path: path.to_path_buf(),
            reason,
        });
    }
    Ok(exp)
}

pub(crate) fn seconds_to_ns(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

fn to_json<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value).expect("metadata serializes to JSON")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::JsonMcapWriter;

    /// A fresh file path in this process's scratch folder (removed by the OS's tmp cleaning;
    /// names are unique per test).
    fn tmp(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("gaitforge-exp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        let _ = std::fs::remove_file(&path);
        path
    }

    fn sample() -> (ExperienceMeta, Vec<ExperienceFrame>) {
        let layout: Vec<String> = ["q[a]", "q[b]", "qdot[a]", "qdot[b]", "base_lin_vel_x"]
            .map(String::from)
            .to_vec();
        let commands = vec![
            CommandSegment {
                name: "forward".into(),
                velocity: [0.5, 0.0, 0.0],
                steps: 30,
            },
            CommandSegment {
                name: "turn_left".into(),
                velocity: [0.0, 0.0, 0.5],
                steps: 20,
            },
        ];
        let meta = ExperienceMeta::new("toy", layout, 0.02, commands, "test");
        let frames = (0..50u64)
            .map(|k| ExperienceFrame {
                step: k,
                time: k as f64 * 0.02,
                command: if k < 30 {
                    [0.5, 0.0, 0.0]
                } else {
                    [0.0, 0.0, 0.5]
                },
                amp_state: (0..5)
                    .map(|i| (k as f32 * 0.37 + i as f32).sin() * 1e-3f32.powi(i % 3))
                    .collect(),
            })
            .collect();
        (meta, frames)
    }

    #[test]
    fn schema_is_valid_json() {
        let v: serde_json::Value = serde_json::from_str(EXPERIENCE_FRAME_SCHEMA).unwrap();
        assert_eq!(v["title"], EXPERIENCE_SCHEMA_NAME);
    }

    #[test]
    fn round_trip_is_exact_and_no_temp_file_remains() {
        let path = tmp("round.mcap");
        let (meta, frames) = sample();
        write_experience(&path, &meta, &frames).unwrap();
        let back = read_experience(&path).unwrap();
        assert_eq!(back.meta, meta);
        assert_eq!(back.frames, frames, "f32 values survive JSON bit for bit");
        assert_eq!(back.dim(), 5);
        assert_eq!(back.states().len(), 250);
        let names: Vec<&str> = meta.layout.iter().map(String::as_str).collect();
        read_experience_for(&path, &names).unwrap();
        let dir = path.parent().unwrap();
        let stale = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(Result::ok)
            .any(|e| {
                e.file_name()
                    .to_string_lossy()
                    .starts_with(".round.mcap.tmp-")
            });
        assert!(!stale, "a temporary file remains in {}", dir.display());
    }

    #[test]
    fn every_truncation_is_an_error_naming_the_file() {
        let path = tmp("whole.mcap");
        let (meta, frames) = sample();
        write_experience(&path, &meta, &frames).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let cut = tmp("cut.mcap");
        // Every length below the full file, coarsely through the middle, finely at both ends.
        let lengths: Vec<usize> = (0..bytes.len())
            .filter(|&n| n < 48 || n + 48 > bytes.len() || n % 29 == 0)
            .collect();
        for n in lengths {
            std::fs::write(&cut, &bytes[..n]).unwrap();
            let err = read_experience(&cut).expect_err(&format!("{n} bytes read fine"));
            let msg = err.to_string();
            assert!(msg.contains("cut.mcap"), "{n} bytes: {msg}");
        }
        // A flipped byte inside the compressed chunk is caught too (CRC or decoding).
        let mut bad = bytes.clone();
        let mid = bad.len() / 2;
        bad[mid] ^= 0x55;
        std::fs::write(&cut, &bad).unwrap();
        assert!(read_experience(&cut).is_err());
    }

    #[test]
    fn foreign_files_are_refused() {
        // Not MCAP at all.
        let path = tmp("text.mcap");
        std::fs::write(&path, "hello").unwrap();
        let err = read_experience(&path).unwrap_err();
        assert!(matches!(err, DatasetError::NotMcap { .. }), "{err}");
        // An MCAP with another topic and schema.
        let path = tmp("foreign.mcap");
        let mut w = JsonMcapWriter::create(&path).unwrap();
        let ch = w
            .channel("/imu", "sensor.Imu", r#"{"type": "object"}"#)
            .unwrap();
        w.write(ch, 0, &serde_json::json!({"ax": 1.0})).unwrap();
        w.finish().unwrap();
        let err = read_experience(&path).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, DatasetError::Foreign { .. }), "{msg}");
        assert!(
            msg.contains("foreign.mcap") && msg.contains("/imu (sensor.Imu)"),
            "{msg}"
        );
        // Our metadata but a different schema on our topic.
        let path = tmp("hijacked.mcap");
        let (meta, frames) = sample();
        write_experience(&path, &meta, &frames).unwrap();
        let mut md = read_mcap(&path).unwrap().metadata[0].1.clone();
        md.insert("frames".into(), "1".into());
        let mut w = JsonMcapWriter::create(&path).unwrap();
        w.metadata(EXPERIENCE_METADATA_NAME, md).unwrap();
        let ch = w
            .channel(EXPERIENCE_TOPIC, "other.Frame", r#"{"type": "object"}"#)
            .unwrap();
        w.write(ch, 0, &frames[0]).unwrap();
        w.finish().unwrap();
        let err = read_experience(&path).unwrap_err();
        assert!(err.to_string().contains("other.Frame"), "{err}");
    }

    /// Rewrites a written dataset with one metadata entry changed.
    fn with_metadata(path: &Path, key: &str, value: &str) {
        let contents = read_mcap(path).unwrap();
        let mut md = contents
            .metadata_named(EXPERIENCE_METADATA_NAME)
            .unwrap()
            .clone();
        md.insert(key.into(), value.into());
        let mut w = JsonMcapWriter::create(path).unwrap();
        w.metadata(EXPERIENCE_METADATA_NAME, md).unwrap();
        let ch = w
            .channel(
                EXPERIENCE_TOPIC,
                EXPERIENCE_SCHEMA_NAME,
                EXPERIENCE_FRAME_SCHEMA,
            )
            .unwrap();
        for m in &contents.messages {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            w.write(ch, m.log_time, &v).unwrap();
        }
        w.finish().unwrap();
    }

    #[test]
    fn wrong_version_and_layout_mismatches_are_errors() {
        let (meta, frames) = sample();
        let path = tmp("version.mcap");
        write_experience(&path, &meta, &frames).unwrap();
        with_metadata(&path, "format_version", "99");
        let err = read_experience(&path).unwrap_err();
        assert!(matches!(err, DatasetError::Version { .. }), "{err}");
        assert!(err.to_string().contains("version 99"), "{err}");

        // The layout names fewer slots than every frame holds.
        let path = tmp("layout.mcap");
        write_experience(&path, &meta, &frames).unwrap();
        with_metadata(&path, "layout", r#"["q[a]", "q[b]", "qdot[a]", "qdot[b]"]"#);
        with_metadata(&path, "amp_dim", "4");
        let err = read_experience(&path).unwrap_err();
        assert!(matches!(err, DatasetError::Layout { .. }), "{err}");

        // A dataset of another robot's layout, checked against the env's.
        let path = tmp("other_robot.mcap");
        write_experience(&path, &meta, &frames).unwrap();
        let err =
            read_experience_for(&path, &["q[a]", "q[c]", "qdot[a]", "qdot[b]", "x"]).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("other_robot.mcap") && msg.contains("slot 1"),
            "{msg}"
        );
        let err = read_experience_for(&path, &["q[a]"]).unwrap_err();
        assert!(err.to_string().contains("5 AMP slots"), "{err}");

        // Fewer frames than promised.
        let path = tmp("short.mcap");
        write_experience(&path, &meta, &frames).unwrap();
        with_metadata(&path, "frames", "51");
        let err = read_experience(&path).unwrap_err();
        assert!(matches!(err, DatasetError::Incomplete { .. }), "{err}");

        // Writing a frame of the wrong size is refused before anything is written.
        let mut bad = frames.clone();
        bad[3].amp_state.pop();
        let path = tmp("never.mcap");
        assert!(write_experience(&path, &meta, &bad).is_err());
        assert!(!path.exists());
    }
}
