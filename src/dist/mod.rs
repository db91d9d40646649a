//! Data-parallel training over several processes (docs/cluster.md): a communicator, the ranks
//! of a job, and the fixed-order reductions that keep a K-rank run bitwise equal to one
//! process with all the envs.

mod comm;
mod launch;
#[cfg(feature = "mpi")]
mod mpi_comm;
mod thread_group;

pub use comm::{Comm, CommStats, Solo, Traffic, all_gather, any, ordered_sum, share};
pub use launch::{Launch, connect, detect, detect_with, without_mpi_message};
#[cfg(feature = "mpi")]
pub use mpi_comm::MpiComm;
pub use thread_group::{ThreadRank, thread_group};
