//! `snakeswarm gp`: the genetic programming engine on its own, on standard
//! problems, to show it works before it evolves robot controllers.

use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use snakeswarm_gp::problems::{Problem, run_benchmark};

/// `snakeswarm gp` subcommands.
#[derive(Subcommand)]
pub enum GpCommand {
    /// Independent runs of a standard GP problem with the paper's Table 3 operators.
    Benchmark(BenchmarkArgs),
}

/// Arguments of `snakeswarm gp benchmark`.
#[derive(Args)]
pub struct BenchmarkArgs {
    /// quartic (Koza's x^4+x^3+x^2+x), ant (Santa Fe trail), mux6 or parity4.
    #[arg(long)]
    problem: Problem,
    /// Independent runs.
    #[arg(long, default_value_t = 30)]
    runs: usize,
    /// Seed from which each run's seed is derived.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Individuals per generation.
    #[arg(long, default_value_t = 200)]
    population: usize,
    /// Generations, the initial one included.
    #[arg(long, default_value_t = 40)]
    generations: usize,
    /// Runs at once (0: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs a `snakeswarm gp` subcommand.
pub fn gp(command: GpCommand) -> Result<()> {
    let GpCommand::Benchmark(a) = command;
    if a.runs == 0 || a.population < 2 || a.generations == 0 {
        bail!("--runs and --generations must be at least 1 and --population at least 2");
    }
    let report = run_benchmark(
        a.problem,
        a.runs,
        a.seed,
        a.population,
        a.generations,
        a.threads,
    )?;
    if a.json {
        let mut value = serde_json::to_value(&report)?;
        if let Some(map) = value.as_object_mut() {
            map.remove("per_run");
        }
        println!("{value}");
    } else {
        println!("{report}");
    }
    Ok(())
}
