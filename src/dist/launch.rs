//! How this process was started: alone, or as one rank of a job that `mpirun`, `mpiexec` or
//! Slurm's `srun` launched (they announce it in the environment).

use std::sync::Arc;

use super::comm::{Comm, Solo};

/// A multi-process launch seen in the environment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Launch {
    pub rank: usize,
    pub size: usize,
    /// The variable that said so.
    pub variable: &'static str,
}

/// (size variable, rank variable) of Open MPI, MPICH/Intel MPI (Hydra, PMI) and Slurm.
const LAUNCHERS: [(&str, &str); 3] = [
    ("OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"),
    ("PMI_SIZE", "PMI_RANK"),
    ("SLURM_NTASKS", "SLURM_PROCID"),
];

/// The launch `var` describes, when one of the known launchers started this process.
pub fn detect_with(var: impl Fn(&str) -> Option<String>) -> Option<Launch> {
    LAUNCHERS.iter().find_map(|&(size, rank)| {
        let n: usize = var(size)?.trim().parse().ok()?;
        let r: usize = var(rank)?.trim().parse().ok()?;
        Some(Launch {
            rank: r,
            size: n,
            variable: size,
        })
    })
}

/// The launch of this process (from its environment).
pub fn detect() -> Option<Launch> {
    detect_with(|k| std::env::var(k).ok())
}

/// The communicator of this process: MPI's world when launched as one of several ranks,
/// otherwise a single process. Without the `mpi` feature a multi-rank launch is refused with
/// how to build one that has it.
pub fn connect() -> anyhow::Result<Arc<dyn Comm>> {
    match detect() {
        Some(launch) if launch.size > 1 => connect_ranks(&launch),
        _ => Ok(Arc::new(Solo)),
    }
}

#[cfg(feature = "mpi")]
fn connect_ranks(_launch: &Launch) -> anyhow::Result<Arc<dyn Comm>> {
    Ok(Arc::new(super::mpi_comm::MpiComm::init()?))
}

#[cfg(not(feature = "mpi"))]
fn connect_ranks(launch: &Launch) -> anyhow::Result<Arc<dyn Comm>> {
    Err(anyhow::anyhow!("{}", without_mpi_message(launch)))
}

/// What a multi-rank launch of a build without MPI is told.
pub fn without_mpi_message(launch: &Launch) -> String {
    format!(
        "started as rank {} of {} ({} is set), but this gaitforge was built without MPI: \
         build it with `cargo build --release --features mpi` (needs an MPI library and \
         libclang, e.g. `apt-get install libopenmpi-dev openmpi-bin libclang-dev`; \
         docs/cluster.md), or run it as one process",
        launch.rank, launch.size, launch.variable
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn launches_are_read_from_each_launchers_variables() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        assert_eq!(detect_with(env(&[])), None);
        assert_eq!(
            detect_with(env(&[
                ("OMPI_COMM_WORLD_SIZE", "3"),
                ("OMPI_COMM_WORLD_RANK", "2")
            ])),
            Some(Launch {
                rank: 2,
                size: 3,
                variable: "OMPI_COMM_WORLD_SIZE"
            })
        );
        let slurm = detect_with(env(&[("SLURM_NTASKS", "4"), ("SLURM_PROCID", "0")])).unwrap();
        assert_eq!((slurm.rank, slurm.size), (0, 4));
        // A size without a rank is not a launch.
        assert_eq!(detect_with(env(&[("PMI_SIZE", "2")])), None);
        let msg = without_mpi_message(&slurm);
        assert!(
            msg.contains("--features mpi") && msg.contains("rank 0 of 4"),
            "{msg}"
        );
    }
}
