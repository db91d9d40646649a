//! Ranks as threads of one process: the same collectives as MPI over shared memory, so the
//! data-parallel code paths run (and are tested) on any machine, MPI or not.

use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Barrier, Mutex};

use super::comm::{Comm, CommStats, Traffic};

struct Shared {
    barrier: Barrier,
    slots: Mutex<Vec<Vec<u8>>>,
}

/// One rank of a [`thread_group`].
pub struct ThreadRank {
    rank: usize,
    size: usize,
    shared: Arc<Shared>,
    to_next: Option<Mutex<Sender<Vec<u8>>>>,
    from_previous: Option<Mutex<Receiver<Vec<u8>>>>,
    traffic: Traffic,
}

/// `size` connected ranks; hand one to each thread.
pub fn thread_group(size: usize) -> Vec<ThreadRank> {
    assert!(size > 0, "a group needs at least one rank");
    let shared = Arc::new(Shared {
        barrier: Barrier::new(size),
        slots: Mutex::new(vec![Vec::new(); size]),
    });
    // Channel r carries rank r's messages to rank r + 1.
    let mut senders: Vec<Option<Sender<Vec<u8>>>> = Vec::with_capacity(size);
    let mut receivers: Vec<Option<Receiver<Vec<u8>>>> = vec![None];
    for _ in 1..size {
        let (tx, rx) = channel();
        senders.push(Some(tx));
        receivers.push(Some(rx));
    }
    senders.push(None);
    (0..size)
        .map(|rank| ThreadRank {
            rank,
            size,
            shared: Arc::clone(&shared),
            to_next: senders[rank].take().map(Mutex::new),
            from_previous: receivers[rank].take().map(Mutex::new),
            traffic: Traffic::default(),
        })
        .collect()
}

impl ThreadRank {
    fn lock_slots(&self) -> std::sync::MutexGuard<'_, Vec<Vec<u8>>> {
        self.shared.slots.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Comm for ThreadRank {
    fn rank(&self) -> usize {
        self.rank
    }
    fn size(&self) -> usize {
        self.size
    }
    fn all_gather_bytes(&self, local: &[u8]) -> Vec<Vec<u8>> {
        self.traffic.time(local.len() * self.size, || {
            self.lock_slots()[self.rank] = local.to_vec();
            self.shared.barrier.wait();
            let out = self.lock_slots().clone();
            // Nobody overwrites a slot before everyone has read it.
            self.shared.barrier.wait();
            out
        })
    }
    fn send_to_next(&self, data: &[u8]) {
        let tx = self
            .to_next
            .as_ref()
            .expect("the last rank has no next rank");
        self.traffic.time(data.len(), || {
            tx.lock()
                .unwrap_or_else(|e| e.into_inner())
                .send(data.to_vec())
                .expect("the next rank has left the group");
        })
    }
    fn receive_from_previous(&self, data: &mut [u8]) {
        let rx = self
            .from_previous
            .as_ref()
            .expect("rank 0 has no previous rank");
        self.traffic.time(data.len(), || {
            let got = rx
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .recv()
                .expect("the previous rank has left the group");
            assert_eq!(got.len(), data.len(), "message of another size");
            data.copy_from_slice(&got);
        })
    }
    fn broadcast_bytes(&self, root: usize, data: &mut [u8]) {
        self.traffic.time(data.len(), || {
            if self.rank == root {
                self.lock_slots()[root] = data.to_vec();
            }
            self.shared.barrier.wait();
            if self.rank != root {
                data.copy_from_slice(&self.lock_slots()[root]);
            }
            self.shared.barrier.wait();
        })
    }
    fn stats(&self) -> CommStats {
        self.traffic.get()
    }
}

#[cfg(test)]
mod tests {
    use super::super::comm::{all_gather, any, ordered_sum};
    use super::*;

    #[test]
    fn collectives_agree_across_threads() {
        let ranks = thread_group(3);
        let results: Vec<(Vec<u32>, bool, Vec<f32>)> = std::thread::scope(|s| {
            let handles: Vec<_> = ranks
                .iter()
                .map(|c| {
                    s.spawn(move || {
                        let r = c.rank() as u32;
                        let gathered = all_gather(c, &vec![r; r as usize + 1]);
                        let flagged = any(c, r == 2);
                        // Parts 1, 2, 4 (ranks 0, 1, 2) summed in rank order.
                        let mut out = vec![0f32; 2];
                        ordered_sum(c, &mut out, |o, first| {
                            let part = (1u32 << r) as f32;
                            if first {
                                o.fill(part);
                            } else {
                                o.iter_mut().for_each(|v| *v += part);
                            }
                        });
                        (gathered, flagged, out)
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (gathered, flagged, sum) in results {
            assert_eq!(gathered, vec![0, 1, 1, 2, 2, 2]);
            assert!(flagged);
            assert_eq!(sum, vec![7.0, 7.0]);
        }
    }
}
