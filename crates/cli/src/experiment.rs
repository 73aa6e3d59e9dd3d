//! `snakeswarm experiment`: the paper's experiments, many seeds at once.

use std::sync::Arc;

use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use serde::Serialize;
use snakeswarm_sim::scenario::ControllerKind;
use snakeswarm_sim::{Outcome, World};

use crate::output::{load_scenario, run_trials};

/// `snakeswarm experiment` subcommands.
#[derive(Subcommand)]
pub enum ExperimentCommand {
    /// §5's hand-coded experiment: Algorithm 1 with NHEADMODULES = 1, 2, 3, ...
    Heads(HeadsArgs),
}

/// Arguments of `snakeswarm experiment heads`.
#[derive(Args)]
pub struct HeadsArgs {
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// NHEADMODULES values to compare.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    heads: Vec<usize>,
    /// Seeds per value, 1..=N.
    #[arg(long, default_value_t = 10)]
    seeds: u64,
    /// Simulated seconds per trial (default: the scenario's trial length).
    #[arg(long)]
    seconds: Option<f64>,
    /// Trials at once (0: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print one JSON object with a `rows` list.
    #[arg(long)]
    json: bool,
}

/// One NHEADMODULES value's figures over its seeds.
#[derive(Serialize)]
struct Row {
    heads: usize,
    seeds: u64,
    seeds_cleared: usize,
    median_first_cleared_s: Option<f64>,
    median_robots_cleared: f64,
    median_between_walls_visited: f64,
    median_fitness: f64,
    median_first_snakebot_s: Option<f64>,
    median_max_snakebot_size: f64,
}

/// The median of `v`, `None` when it is empty.
pub fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some((v[n / 2 - 1] + v[n / 2]) / 2.0),
    }
}

/// Runs a `snakeswarm experiment` subcommand.
pub fn experiment(command: ExperimentCommand) -> Result<()> {
    let ExperimentCommand::Heads(a) = command;
    let mut base = load_scenario(&a.scenario)?;
    base.controller = ControllerKind::Hormone;
    let seconds = a.seconds.unwrap_or(base.trial_seconds);
    if a.heads.is_empty() || a.heads.contains(&0) {
        bail!("--heads takes NHEADMODULES values of at least 1, e.g. 1,2,3");
    }
    if a.seeds == 0 || !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seeds and --seconds must be positive");
    }
    let scenarios: Vec<Arc<_>> = a
        .heads
        .iter()
        .map(|&h| {
            let mut s = base.clone();
            s.hormone.head_modules = h;
            Arc::new(s)
        })
        .collect();
    let trials: Vec<(usize, u64)> = (0..a.heads.len())
        .flat_map(|k| (1..=a.seeds).map(move |seed| (k, seed)))
        .collect();
    let outcomes: Vec<Outcome> = run_trials(a.threads, &trials, |&(k, seed)| {
        let mut w = World::new(scenarios[k].clone(), seed);
        w.run_until(seconds, |_| {});
        w.outcome()
    })?;
    let rows: Vec<Row> = a
        .heads
        .iter()
        .zip(outcomes.chunks(a.seeds as usize))
        .map(|(&heads, o)| Row {
            heads,
            seeds: a.seeds,
            seeds_cleared: o.iter().filter(|o| o.robots_cleared > 0).count(),
            median_first_cleared_s: median(o.iter().filter_map(|o| o.first_cleared_s).collect()),
            median_robots_cleared: median(o.iter().map(|o| o.robots_cleared as f64).collect())
                .unwrap_or(0.0),
            median_between_walls_visited: median(
                o.iter()
                    .map(|o| o.between_walls_visited.unwrap_or(0) as f64)
                    .collect(),
            )
            .unwrap_or(0.0),
            median_fitness: median(o.iter().map(|o| o.fitness).collect()).unwrap_or(0.0),
            median_first_snakebot_s: median(o.iter().filter_map(|o| o.first_snakebot_s).collect()),
            median_max_snakebot_size: median(
                o.iter().map(|o| o.max_snakebot_size as f64).collect(),
            )
            .unwrap_or(0.0),
        })
        .collect();
    if a.json {
        println!(
            "{}",
            serde_json::json!({ "scenario": base.name, "seconds": seconds, "rows": rows })
        );
        return Ok(());
    }
    let opt = |v: Option<f64>| v.map_or(String::from("-"), |v| format!("{v:.0}"));
    println!(
        "Algorithm 1 on {} ({} seeds x {} s):",
        base.name, a.seeds, seconds
    );
    println!(
        "{:>6} {:>14} {:>16} {:>15} {:>14} {:>8} {:>16} {:>14}",
        "heads",
        "seeds cleared",
        "first clear, s",
        "robots cleared",
        "between walls",
        "fitness",
        "first Snakebot, s",
        "largest"
    );
    for r in &rows {
        println!(
            "{:>6} {:>14} {:>16} {:>15} {:>14} {:>8} {:>16} {:>14}",
            r.heads,
            format!("{}/{}", r.seeds_cleared, r.seeds),
            opt(r.median_first_cleared_s),
            r.median_robots_cleared,
            r.median_between_walls_visited,
            r.median_fitness,
            opt(r.median_first_snakebot_s),
            r.median_max_snakebot_size
        );
    }
    println!(
        "(medians over seeds; first clear and first Snakebot over the seeds where they happened)"
    );
    Ok(())
}
