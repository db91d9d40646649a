//! Data-parallel gradient computation with results that do not depend on the thread count.
//!
//! A minibatch is split into a fixed number of shards (contiguous sample ranges, see
//! [`shard_range`]). rayon workers take shards; each shard accumulates its own gradient buffer
//! and statistics (`S`), using scratch tapes (`W`) that belong to the worker thread (so memory
//! grows with threads, not shards). The shard gradients are then summed in shard order
//! ([`reduce_in_order`]), so the result is bitwise identical for 1, 2 or 16 threads.
//!
//! In a data-parallel run (docs/cluster.md) the shards are split over the ranks: each rank
//! runs its contiguous share, and [`Shards::reduce`] adds the shard gradients across ranks in
//! the same shard order, so K ranks give the bits of one process.

use std::ops::Range;
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use crate::dist::{Comm, Solo, all_gather, ordered_sum, share};

/// The contiguous range of shard `i` of `n` samples split `shards` ways (sizes differ by <= 1).
pub fn shard_range(n: usize, shards: usize, i: usize) -> Range<usize> {
    assert!(i < shards, "shard {i} of {shards}");
    (i * n / shards)..((i + 1) * n / shards)
}

/// Per-shard accumulators plus per-thread scratch.
pub struct Shards<S, W> {
    shards: Vec<S>,
    workers: Vec<Mutex<W>>,
    make_worker: Box<dyn Fn() -> W + Send + Sync>,
    comm: Arc<dyn Comm>,
    /// The shards this rank computes (all of them in one process).
    owned: Range<usize>,
}

/// Per-shard statistics that travel between ranks as a fixed number of f64s.
pub trait FlatSums: Default {
    const LEN: usize;
    fn write(&self, out: &mut Vec<f64>);
    fn read(values: &[f64]) -> Self;
}

impl<S: Send, W: Send> Shards<S, W> {
    /// `n` shards from `make_shard(i)`; scratch made on demand, one per rayon thread.
    pub fn new(
        n: usize,
        make_shard: impl Fn(usize) -> S,
        make_worker: impl Fn() -> W + Send + Sync + 'static,
    ) -> Self {
        assert!(n > 0, "shards: need at least one");
        Self {
            shards: (0..n).map(make_shard).collect(),
            workers: Vec::new(),
            make_worker: Box::new(make_worker),
            comm: Arc::new(Solo),
            owned: 0..n,
        }
    }

    /// Splits the shards over the ranks of `comm` (each rank runs its share). Needs at least
    /// as many shards as ranks.
    pub fn set_comm(&mut self, comm: Arc<dyn Comm>) {
        let n = self.shards.len();
        assert!(
            n >= comm.size(),
            "{n} gradient shards cannot be split over {} ranks",
            comm.size()
        );
        self.owned = share(n, comm.size(), comm.rank());
        self.comm = comm;
    }

    /// The shards this rank runs.
    pub fn owned(&self) -> Range<usize> {
        self.owned.clone()
    }

    /// `out[k] = sum_s part(s)[k]` over all shards of all ranks, in shard order.
    pub fn reduce(&self, part: impl Fn(&S) -> &[f32] + Sync, out: &mut [f32])
    where
        S: Sync,
    {
        let mine = &self.shards[self.owned.clone()];
        if self.comm.size() == 1 {
            return reduce_in_order(mine, part, out);
        }
        ordered_sum(&*self.comm, out, |out, first| {
            for (k, s) in mine.iter().enumerate() {
                let values = part(s);
                if first && k == 0 {
                    out.copy_from_slice(values);
                } else {
                    out.par_chunks_mut(4096)
                        .zip(values.par_chunks(4096))
                        .for_each(|(o, v)| o.iter_mut().zip(v).for_each(|(o, v)| *o += v));
                }
            }
        });
    }

    /// The statistics of every shard of every rank, in shard order.
    pub fn gather_sums<T: FlatSums>(&self, sums: impl Fn(&S) -> &T) -> Vec<T> {
        let mut flat = Vec::with_capacity(self.owned.len() * T::LEN);
        for s in &self.shards[self.owned.clone()] {
            sums(s).write(&mut flat);
        }
        all_gather(&*self.comm, &flat)
            .chunks(T::LEN)
            .map(T::read)
            .collect()
    }

    /// Number of shards.
    pub fn len(&self) -> usize {
        self.shards.len()
    }

    /// Always false (there is at least one shard).
    pub fn is_empty(&self) -> bool {
        self.shards.is_empty()
    }

    /// The shard accumulators.
    pub fn shards(&self) -> &[S] {
        &self.shards
    }

    /// The shard accumulators, mutable.
    pub fn shards_mut(&mut self) -> &mut [S] {
        &mut self.shards
    }

    /// Runs `f(shard_index, shard, scratch)` for every shard this rank owns on the current
    /// rayon pool.
    pub fn run(&mut self, f: impl Fn(usize, &mut S, &mut W) + Sync) {
        let threads = rayon::current_num_threads();
        while self.workers.len() < threads {
            self.workers.push(Mutex::new((self.make_worker)()));
        }
        let workers = &self.workers;
        let first = self.owned.start;
        self.shards[self.owned.clone()]
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, s)| {
                let w = rayon::current_thread_index().unwrap_or(0) % workers.len();
                let mut guard = workers[w].lock().unwrap_or_else(|e| e.into_inner());
                f(first + i, s, &mut guard);
            });
    }
}

/// `out[k] = sum_s parts(s)[k]`, summed in shard order (deterministic), parallel over k.
pub fn reduce_in_order<'a, S: Sync>(
    shards: &'a [S],
    part: impl Fn(&'a S) -> &'a [f32] + Sync,
    out: &mut [f32],
) {
    const BLOCK: usize = 4096;
    out.par_chunks_mut(BLOCK)
        .enumerate()
        .for_each(|(b, chunk)| {
            let r = b * BLOCK..b * BLOCK + chunk.len();
            chunk.copy_from_slice(&part(&shards[0])[r.clone()]);
            for s in &shards[1..] {
                for (o, &x) in chunk.iter_mut().zip(&part(s)[r.clone()]) {
                    *o += x;
                }
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_cover_and_reduction_is_thread_independent() {
        let n = 103;
        let mut all: Vec<usize> = Vec::new();
        for i in 0..7 {
            all.extend(shard_range(n, 7, i));
        }
        assert_eq!(all, (0..n).collect::<Vec<_>>());
        let run = |threads: usize| -> Vec<f32> {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut sh = Shards::new(5, |_| vec![0f32; 10], || vec![0f32; 3]);
                sh.run(|i, s, w| {
                    w[0] += 1.0;
                    for (k, v) in s.iter_mut().enumerate() {
                        *v = 1.0 / (1.0 + (i * 10 + k) as f32);
                    }
                });
                let mut out = vec![0f32; 10];
                reduce_in_order(sh.shards(), |s| s.as_slice(), &mut out);
                out
            })
        };
        assert_eq!(run(1), run(3));
    }
}
