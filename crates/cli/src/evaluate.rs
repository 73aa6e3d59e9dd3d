//! `snakeswarm evaluate`: §5's robustness check. A genome is re-run on fresh
//! seeds, to see whether what it did in evolution holds.

use std::sync::Arc;

use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;
use snakeswarm_sim::robot::{GenomeRule, Rule};
use snakeswarm_sim::{Outcome, World};

use crate::output::{load_scenario, run_trials};

/// Arguments of `snakeswarm evaluate`.
#[derive(Args)]
pub struct EvaluateArgs {
    /// The genome file (XML) whose evolved rule replaces Algorithm 1.
    genome: std::path::PathBuf,
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// Seeds to run: `first_seed`, `first_seed + 1`, ...
    #[arg(long, default_value_t = 20)]
    seeds: u64,
    /// The first seed; the default keeps clear of the low seeds evolution uses.
    #[arg(long, default_value_t = 1_000_000)]
    first_seed: u64,
    /// Simulated seconds per trial (default: the scenario's trial length).
    #[arg(long)]
    seconds: Option<f64>,
    /// Trials at once (0: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Report {
    genome: String,
    seeds: u64,
    seeds_cleared: usize,
    median_fitness: f64,
    fitnesses: Vec<f64>,
    median_first_cleared_s: Option<f64>,
}

/// Runs `snakeswarm evaluate`.
pub fn evaluate(a: EvaluateArgs) -> Result<()> {
    let scenario = Arc::new(load_scenario(&a.scenario)?);
    let rule = Rule::Custom(Arc::new(GenomeRule::from_file(&a.genome)?));
    let seconds = a.seconds.unwrap_or(scenario.trial_seconds);
    if a.seeds == 0 || !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seeds and --seconds must be positive");
    }
    let seeds: Vec<u64> = (0..a.seeds).map(|k| a.first_seed + k).collect();
    let outcomes: Vec<Outcome> = run_trials(a.threads, &seeds, |&seed| {
        let mut w = World::with_rule(scenario.clone(), seed, rule.clone());
        w.run_until(seconds, |_| {});
        w.outcome()
    })?;
    let fitnesses: Vec<f64> = outcomes.iter().map(|o| o.fitness).collect();
    let report = Report {
        genome: a.genome.display().to_string(),
        seeds: a.seeds,
        seeds_cleared: outcomes.iter().filter(|o| o.robots_cleared > 0).count(),
        median_fitness: crate::experiment::median(fitnesses.clone()).unwrap_or(0.0),
        median_first_cleared_s: crate::experiment::median(
            outcomes.iter().filter_map(|o| o.first_cleared_s).collect(),
        ),
        fitnesses,
    };
    if a.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
        "{} on {} fresh seeds from {} ({} s each):",
        report.genome, a.seeds, a.first_seed, seconds
    );
    println!(
        "  seeds with a robot clearing all obstacles  {}/{}",
        report.seeds_cleared, report.seeds
    );
    let mut sorted = report.fitnesses.clone();
    sorted.sort_by(f64::total_cmp);
    println!(
        "  fitness (Eq. 2)  median {}, min {}, max {}",
        report.median_fitness,
        sorted[0],
        sorted[sorted.len() - 1]
    );
    if let Some(t) = report.median_first_cleared_s {
        println!("  first robot clear  median {t:.0} s over the seeds that cleared");
    }
    Ok(())
}
