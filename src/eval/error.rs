use crate::log::DatasetError;

/// Why a policy could not be driven or its rollout not written.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The env observes another vector than the policy was trained on.
    #[error(
        "the policy was trained on another observation layout than this env produces: {reason} \
         (another robot, another observation config, or a terrain whose [scan] grid differs)"
    )]
    Layout { reason: String },
    /// A policy with memory cannot act for several envs in turn.
    #[error(
        "the policy keeps a memory between steps, so it cannot drive {envs} envs at once; \
         run it with one env"
    )]
    SharedMemory { envs: usize },
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    #[error(transparent)]
    Video(#[from] crate::video::VideoError),
}
