//! Runs the learner benchmark: `cargo run --release --example bench_learner -- PRESET THREADS`
//! (the CLI verb `gaitforge bench learner --preset P --threads T` calls the same function).

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let preset = args.next().unwrap_or_else(|| "stage1".into());
    let threads: usize = args.next().map(|t| t.parse()).transpose()?.unwrap_or(2);
    let v = gaitforge::rl::bench::learner_bench(&preset, threads)?;
    println!("{v}");
    Ok(())
}
