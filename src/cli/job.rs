//! The process's place in a multi-rank job, as `train` and `distill` use it: the communicator,
//! one run folder for every rank, the line a stop signal prints, the traffic report.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::stop::set_stop_note;
use crate::dist::Comm;

pub(super) struct Job {
    pub comm: Arc<dyn Comm>,
}

impl Job {
    /// This process's communicator: MPI's world under mpirun/srun (an error without the `mpi`
    /// feature), otherwise a single process.
    pub fn connect() -> anyhow::Result<Job> {
        Ok(Job {
            comm: crate::dist::connect()?,
        })
    }

    /// Rank 0 prints and writes the run folder.
    pub fn is_root(&self) -> bool {
        self.comm.rank() == 0
    }

    pub fn ranks(&self) -> usize {
        self.comm.size()
    }

    /// Rank 0's `folder` on every rank (a fresh folder is numbered by what exists, which
    /// ranks may see at different moments).
    pub fn same_folder(&self, folder: PathBuf) -> PathBuf {
        if self.ranks() == 1 {
            return folder;
        }
        let text = folder.to_string_lossy().into_owned();
        let all = self.comm.all_gather_bytes(text.as_bytes());
        PathBuf::from(String::from_utf8_lossy(&all[0]).into_owned())
    }

    /// In a multi-rank job, what the first Ctrl-C or SIGTERM prints: the job is ending and the
    /// last checkpoint in `out_dir` is whole, with `verb --resume` to continue.
    pub fn arm_stop_note(&self, verb: &str, out_dir: &Path) {
        if self.ranks() == 1 {
            return;
        }
        set_stop_note(format!(
            "rank {} of {}: the job is ending (Ctrl-C, or the launcher stopping it after a \
             rank exited); every checkpoint in {} is written whole (temp file, then rename), so \
             the last one is intact: continue with `gaitforge {verb} --resume {}`",
            self.comm.rank(),
            self.ranks(),
            out_dir.display(),
            out_dir.display()
        ));
    }

    /// ", K ranks x T threads" for a start line; empty for one process.
    pub fn describe(&self, threads: usize) -> String {
        if self.ranks() == 1 {
            return String::new();
        }
        format!(", {} ranks x {threads} threads", self.ranks())
    }

    /// In a multi-rank job, each rank's line of what it moved through MPI.
    pub fn report_traffic(&self, iterations: usize) {
        if self.ranks() == 1 {
            return;
        }
        let traffic = self.comm.stats();
        let per = iterations.max(1) as f64;
        eprintln!(
            "rank {}: communication {:.1} MB in {:.2} s ({:.2} MB, {:.3} s per iteration)",
            self.comm.rank(),
            traffic.bytes as f64 / 1e6,
            traffic.seconds,
            traffic.bytes as f64 / 1e6 / per,
            traffic.seconds / per
        );
    }
}

/// 130 (as after SIGINT) for a run that a stop signal ended, success otherwise.
pub(super) fn exit_code(interrupted: bool) -> std::process::ExitCode {
    if interrupted {
        std::process::ExitCode::from(130)
    } else {
        std::process::ExitCode::SUCCESS
    }
}
