//! `gaitforge distill`: the blind LSTM student distilled from a stage-2 teacher by DAgger
//! (docs/learning.md, "Student"; checkpoint format: docs/checkpoint.md).

mod checkpoint;
mod config;
mod observation_delay;
mod run;

use std::ops::Range;

pub use checkpoint::{
    STUDENT_KIND, StudentCheckpoint, StudentCheckpointError, load_student_checkpoint,
    load_student_policy, read_student_metadata, save_student_checkpoint, save_student_weights,
};
pub use config::{DistillConfig, StartLevels, TeacherShare};
pub use observation_delay::ObservationDelay;
pub use run::{DistillOutcome, distill, distill_as};

use crate::rl::student::StudentConfig;
use crate::rl::{ActorCriticConfig, ObsSlice};

/// `student` with the parts that must be the teacher's taken from `teacher`: the low-level
/// net's input slice, widths and output activation, the latent size [l_e, l_p], and the
/// memory's input, the proprioceptive block at `proprio` of the teacher's observation.
pub fn student_config_for(
    student: &StudentConfig,
    teacher: &ActorCriticConfig,
    proprio: Range<usize>,
) -> anyhow::Result<StudentConfig> {
    let encoders = teacher.encoders.as_ref().ok_or_else(|| {
        anyhow::anyhow!("the teacher's actor has no encoders: it is not a stage-2 teacher")
    })?;
    Ok(StudentConfig {
        memory_input: ObsSlice {
            offset: proprio.start,
            len: proprio.len(),
        },
        proprio: encoders.proprio,
        latent_dim: encoders.terrain.latent + encoders.privileged.latent,
        low_level_hidden: teacher.actor_hidden.clone(),
        activation: teacher.activation,
        low_level_output_activation: teacher.actor_output_activation,
        ..student.clone()
    })
}
