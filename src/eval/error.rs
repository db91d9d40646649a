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
    #[error(transparent)]
    Dataset(#[from] DatasetError),
}
