//! Neural-network building blocks on faer, f32, with hand-written backward passes.

pub mod activation;
pub mod adam;
pub mod clip;
pub mod fastmath;
pub mod gaussian;
pub mod gemm;
#[cfg(test)]
pub(crate) mod gradcheck;
pub mod init;
pub mod linear;
pub mod lstm;
pub mod mlp;
pub mod mlp_pair;
pub mod normalizer;
pub mod params;
pub mod shards;

pub use activation::Activation;
pub use adam::{Adam, AdamConfig};
pub use clip::clip_grad_norm;
pub use gaussian::DiagGaussian;
pub use linear::Linear;
pub use lstm::{Lstm, LstmTape};
pub use mlp::{Mlp, MlpTape};
pub use mlp_pair::{MlpPair, MlpPairTape, MlpShape};
pub use normalizer::Normalizer;
pub use params::{ParamStore, TensorId, TensorSpec};
pub use shards::Shards;
