//! The MPI communicator (cargo feature `mpi`, rsmpi over the system's Open MPI or MPICH).
//!
//! Calls come from one thread at a time (the one that runs the training loop, a rayon worker),
//! so MPI is initialized at `MPI_THREAD_SERIALIZED`.

use mpi::datatype::PartitionMut;
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

use super::comm::{Comm, CommStats, Traffic};

/// `MPI_COMM_WORLD` of a job started by `mpirun`/`srun`; MPI is finalized when it drops.
pub struct MpiComm {
    rank: usize,
    size: usize,
    traffic: Traffic,
    _universe: Universe,
}

impl MpiComm {
    /// Initializes MPI; an error when it was initialized already or lacks serialized threads.
    pub fn init() -> anyhow::Result<MpiComm> {
        let (universe, threading) = mpi::initialize_with_threading(mpi::Threading::Serialized)
            .ok_or_else(|| anyhow::anyhow!("MPI was initialized already in this process"))?;
        if threading < mpi::Threading::Serialized {
            anyhow::bail!(
                "this MPI library grants thread level {threading:?}; gaitforge needs \
                 MPI_THREAD_SERIALIZED (calls come from a worker thread, one at a time)"
            );
        }
        let world = universe.world();
        Ok(MpiComm {
            rank: world.rank() as usize,
            size: world.size() as usize,
            traffic: Traffic::default(),
            _universe: universe,
        })
    }

    fn world() -> SimpleCommunicator {
        SimpleCommunicator::world()
    }
}

/// A message length as MPI's `int` count; messages of 2 GiB or more are refused plainly.
fn count(len: usize) -> i32 {
    i32::try_from(len).unwrap_or_else(|_| panic!("MPI message of {len} bytes exceeds 2 GiB"))
}

impl Comm for MpiComm {
    fn rank(&self) -> usize {
        self.rank
    }
    fn size(&self) -> usize {
        self.size
    }
    fn all_gather_bytes(&self, local: &[u8]) -> Vec<Vec<u8>> {
        let world = Self::world();
        let mut counts = vec![0i32; self.size];
        self.traffic.time(4 * self.size, || {
            world.all_gather_into(&count(local.len()), &mut counts[..])
        });
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        let displs: Vec<i32> = counts
            .iter()
            .scan(0i32, |at, &c| {
                let d = *at;
                *at += c;
                Some(d)
            })
            .collect();
        let mut all = vec![0u8; total];
        self.traffic.time(local.len() + total, || {
            let mut partition = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
            world.all_gather_varcount_into(local, &mut partition);
        });
        let mut out = Vec::with_capacity(self.size);
        let mut at = 0;
        for &c in &counts {
            out.push(all[at..at + c as usize].to_vec());
            at += c as usize;
        }
        out
    }
    fn send_to_next(&self, data: &[u8]) {
        let world = Self::world();
        count(data.len());
        self.traffic.time(data.len(), || {
            world.process_at_rank(self.rank as i32 + 1).send(data);
        })
    }
    fn receive_from_previous(&self, data: &mut [u8]) {
        let world = Self::world();
        count(data.len());
        self.traffic.time(data.len(), || {
            world
                .process_at_rank(self.rank as i32 - 1)
                .receive_into(data);
        })
    }
    fn broadcast_bytes(&self, root: usize, data: &mut [u8]) {
        let world = Self::world();
        count(data.len());
        self.traffic.time(data.len(), || {
            world.process_at_rank(root as i32).broadcast_into(data);
        })
    }
    fn stats(&self) -> CommStats {
        self.traffic.get()
    }
}
