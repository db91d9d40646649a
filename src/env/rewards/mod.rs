//! Reward terms: one named function each, on a constructed [`RewardInput`]; the env sums the
//! enabled ones with scale * dt and reports each term's per-episode sum by name.

mod input;
mod terms;

pub use input::RewardInput;
pub use terms::{
    LOGGED_ONLY_WHEN_ON, REWARD_TERMS, RewardTerm, pushes_into_a_face, tracking_lin_vel,
};
