//! `snakeswarm calibrate`: the measurements behind the scenario's open numbers.

use std::sync::Arc;

use anyhow::{Result, bail};
use clap::Args;
use snakeswarm_sim::calibration::{Spread, pheromone_levels};

use crate::output::load_scenario;

/// Arguments of `snakeswarm calibrate`.
#[derive(Args)]
pub struct CalibrateArgs {
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// Trials to sample, seeds 1..=N.
    #[arg(long, default_value_t = 3)]
    seeds: u64,
    /// Simulated seconds per trial.
    #[arg(long, default_value_t = 300.0)]
    seconds: f64,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `snakeswarm calibrate`: the `lowestPH` robots sense on explored ground and
/// at the frontier, to set the pheromone parameters against the paper's 600.
pub fn calibrate(args: CalibrateArgs) -> Result<()> {
    let scenario = Arc::new(load_scenario(&args.scenario)?);
    if args.seeds == 0 || !(args.seconds.is_finite() && args.seconds > 0.0) {
        bail!("--seeds and --seconds must be positive");
    }
    let seeds: Vec<u64> = (1..=args.seeds).collect();
    let levels = pheromone_levels(&scenario, &seeds, args.seconds);
    if args.json {
        println!("{}", serde_json::to_string(&levels)?);
        return Ok(());
    }
    let row = |name: &str, s: &Spread| {
        println!(
            "  {name:<34} {:>8.0} {:>8.0} {:>8.0} {:>8}",
            s.p10, s.median, s.p90, s.samples
        );
    };
    println!(
        "lowestPH sensed by robots ({} seeds x {} s of {}):",
        args.seeds, args.seconds, scenario.name
    );
    println!(
        "  {:<34} {:>8} {:>8} {:>8} {:>8}",
        "ground", "p10", "median", "p90", "samples"
    );
    row(
        &format!(
            "explored (first visit >= {} s ago)",
            levels.explored_after_s
        ),
        &levels.explored,
    );
    row(
        &format!(
            "frontier (first visit <= {} s ago)",
            levels.frontier_within_s
        ),
        &levels.frontier,
    );
    println!("  the paper (§5): ~600 on explored ground, less where it is only partly explored");
    Ok(())
}
