//! Adversarial motion priors: the discriminator, its exact gradient penalty, replay buffer,
//! experience dataset and style reward.

pub mod config;
pub mod discriminator;
pub mod expert;
pub mod replay;
pub mod reward;
pub mod update;

pub use config::AmpConfig;
pub use discriminator::{DiscSums, Discriminator};
pub use expert::{ExpertDataset, ExpertError};
pub use replay::ReplayBuffer;
pub use reward::style_reward;
pub use update::{Amp, AmpStats};
