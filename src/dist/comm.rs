//! The communicator a data-parallel run talks through (docs/cluster.md, "How a run is split").
//!
//! Every operation is a collective in a fixed order: results never depend on which rank was
//! faster. Sums that reach the parameters go through [`ordered_sum`], a chain rank 0 -> 1 ->
//! ... that adds every rank's part in the order one process would, instead of a floating-point
//! allreduce whose association varies with the implementation.

use std::sync::Mutex;
use std::time::Instant;

/// What a rank has moved through its communicator.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CommStats {
    /// Bytes this rank sent plus bytes it received.
    pub bytes: u64,
    /// Seconds inside communicator calls, waiting for other ranks included.
    pub seconds: f64,
    /// Collective and point-to-point calls.
    pub calls: u64,
}

/// A group of ranks that run one training job together.
pub trait Comm: Send + Sync {
    /// This process's rank, 0-based.
    fn rank(&self) -> usize;
    /// Ranks in the group.
    fn size(&self) -> usize;
    /// Every rank's `local`, in rank order (ranks may pass different lengths).
    fn all_gather_bytes(&self, local: &[u8]) -> Vec<Vec<u8>>;
    /// Sends `data` to rank `rank() + 1`.
    fn send_to_next(&self, data: &[u8]);
    /// Receives exactly `data.len()` bytes from rank `rank() - 1`.
    fn receive_from_previous(&self, data: &mut [u8]);
    /// Overwrites `data` on every rank with rank `root`'s.
    fn broadcast_bytes(&self, root: usize, data: &mut [u8]);
    /// Traffic so far.
    fn stats(&self) -> CommStats;
}

/// Counts a rank's traffic; the communicators embed one.
#[derive(Debug, Default)]
pub struct Traffic(Mutex<CommStats>);

impl Traffic {
    /// Runs `f`, adding `bytes` and its time to the tally.
    pub fn time<T>(&self, bytes: usize, f: impl FnOnce() -> T) -> T {
        let started = Instant::now();
        let out = f();
        let mut s = self.0.lock().unwrap_or_else(|e| e.into_inner());
        s.bytes += bytes as u64;
        s.seconds += started.elapsed().as_secs_f64();
        s.calls += 1;
        out
    }

    pub fn get(&self) -> CommStats {
        *self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// One process, no peers: every collective returns its input.
#[derive(Debug, Default)]
pub struct Solo;

impl Comm for Solo {
    fn rank(&self) -> usize {
        0
    }
    fn size(&self) -> usize {
        1
    }
    fn all_gather_bytes(&self, local: &[u8]) -> Vec<Vec<u8>> {
        vec![local.to_vec()]
    }
    fn send_to_next(&self, _data: &[u8]) {
        unreachable!("a single process has no next rank")
    }
    fn receive_from_previous(&self, _data: &mut [u8]) {
        unreachable!("a single process has no previous rank")
    }
    fn broadcast_bytes(&self, _root: usize, _data: &mut [u8]) {}
    fn stats(&self) -> CommStats {
        CommStats::default()
    }
}

/// Every rank's `local` values, concatenated in rank order.
pub fn all_gather<T: bytemuck::Pod>(comm: &dyn Comm, local: &[T]) -> Vec<T> {
    if comm.size() == 1 {
        return local.to_vec();
    }
    let parts = comm.all_gather_bytes(bytemuck::cast_slice(local));
    let total: usize = parts.iter().map(Vec::len).sum();
    let mut out = vec![T::zeroed(); total / size_of::<T>()];
    let bytes: &mut [u8] = bytemuck::cast_slice_mut(&mut out);
    let mut at = 0;
    for part in &parts {
        bytes[at..at + part.len()].copy_from_slice(part);
        at += part.len();
    }
    out
}

/// Whether `flag` is set on any rank.
pub fn any(comm: &dyn Comm, flag: bool) -> bool {
    if comm.size() == 1 {
        return flag;
    }
    comm.all_gather_bytes(&[flag as u8])
        .iter()
        .any(|p| p.first() == Some(&1))
}

/// The sum over ranks in rank order, as one process would add the same parts: rank 0 calls
/// `add_own(out, true)` (set `out` to its first part, add the rest), every later rank receives
/// the running sum and calls `add_own(out, false)` (add its parts), and the last rank's result
/// is broadcast to all.
pub fn ordered_sum(comm: &dyn Comm, out: &mut [f32], add_own: impl FnOnce(&mut [f32], bool)) {
    let (rank, size) = (comm.rank(), comm.size());
    if rank == 0 {
        add_own(out, true);
    } else {
        comm.receive_from_previous(bytemuck::cast_slice_mut(out));
        add_own(out, false);
    }
    if size > 1 {
        if rank + 1 < size {
            comm.send_to_next(bytemuck::cast_slice(out));
        }
        comm.broadcast_bytes(size - 1, bytemuck::cast_slice_mut(out));
    }
}

/// The contiguous share `[start, end)` of `n` items that rank `rank` of `size` owns (sizes
/// differ by at most one; earlier ranks never hold more than later ones).
pub fn share(n: usize, size: usize, rank: usize) -> std::ops::Range<usize> {
    assert!(rank < size, "rank {rank} of {size}");
    (rank * n / size)..((rank + 1) * n / size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_cover_in_order() {
        for size in 1..5 {
            let all: Vec<usize> = (0..size).flat_map(|r| share(10, size, r)).collect();
            assert_eq!(all, (0..10).collect::<Vec<_>>());
        }
        assert_eq!(share(10, 3, 0), 0..3);
        assert_eq!(share(10, 3, 2), 6..10);
    }

    #[test]
    fn a_single_process_passes_values_through() {
        assert_eq!(all_gather(&Solo, &[1.5f32, 2.0]), vec![1.5, 2.0]);
        assert!(any(&Solo, true) && !any(&Solo, false));
        let mut out = [0f32; 2];
        ordered_sum(&Solo, &mut out, |o, first| {
            assert!(first);
            o.copy_from_slice(&[3.0, 4.0]);
        });
        assert_eq!(out, [3.0, 4.0]);
    }
}
