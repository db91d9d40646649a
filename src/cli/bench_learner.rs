//! `gaitforge bench learner --preset P --threads T`: times one learner update and prints the
//! JSON record as the last line (see `rl::bench`).

use clap::Args as ClapArgs;

/// Arguments of `bench learner`.
#[derive(Debug, Clone, ClapArgs)]
pub struct Args {
    /// stage1 | stage2 | amp | student.
    #[arg(long, default_value = "stage1")]
    pub preset: String,
    /// Worker threads (a dedicated rayon pool).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
}

/// Runs the benchmark and prints its JSON record.
pub fn run(args: Args) -> anyhow::Result<()> {
    let v = crate::rl::bench::learner_bench(&args.preset, args.threads)?;
    println!("{v}");
    Ok(())
}
