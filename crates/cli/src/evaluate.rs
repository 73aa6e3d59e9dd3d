//! `snakeswarm evaluate`: §5's robustness check. A genome is re-run on fresh
//! seeds, to see whether what it did in evolution holds.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;
use snakeswarm_sim::robot::{GenomeRule, Rule};
use snakeswarm_sim::scenario::ControllerKind;
use snakeswarm_sim::scenario::EngineKind;
use snakeswarm_sim::{Outcome, World};

use crate::experiment::Figures;
use crate::output::{load_scenario_on, run_trials};

/// Arguments of `snakeswarm evaluate`.
#[derive(Args)]
pub struct EvaluateArgs {
    /// The genome file (XML) whose evolved rule replaces Algorithm 1.
    genome: std::path::PathBuf,
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// The engine: 3d (rigid-body physics) or flat (discs, calibrated from 3D);
    /// default: the scenario's.
    #[arg(long)]
    engine: Option<EngineKind>,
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
    /// Also run Algorithm 1 on the same seeds, for comparison.
    #[arg(long)]
    algorithm1: bool,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Write one replay per trial into DIR, to watch with `snakeswarm view`.
    #[arg(long, value_name = "DIR")]
    record_dir: Option<PathBuf>,
}

#[derive(Serialize)]
struct Report {
    genome: String,
    seeds: u64,
    #[serde(flatten)]
    evolved: Figures,
    #[serde(skip_serializing_if = "Option::is_none")]
    algorithm1: Option<Figures>,
}

/// Runs `snakeswarm evaluate`.
pub fn evaluate(a: EvaluateArgs) -> Result<()> {
    let scenario = Arc::new(load_scenario_on(&a.scenario, a.engine)?);
    let rule = Rule::Custom(Arc::new(GenomeRule::from_file(&a.genome)?));
    let seconds = a.seconds.unwrap_or(scenario.trial_seconds);
    if a.seeds == 0 || !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seeds and --seconds must be positive");
    }
    let seeds: Vec<u64> = (0..a.seeds).map(|k| a.first_seed + k).collect();
    let jobs: Vec<(bool, u64)> = [true]
        .into_iter()
        .chain(a.algorithm1.then_some(false))
        .flat_map(|evolved| seeds.iter().map(move |&s| (evolved, s)))
        .collect();
    if let Some(dir) = &a.record_dir {
        crate::output::ensure_dir(dir)?;
    }
    let outcomes = run_trials(a.threads, &jobs, |&(evolved, seed)| {
        let (w, who) = if evolved {
            let w = World::with_rule(scenario.clone(), seed, rule.clone());
            (w, "genome")
        } else {
            let w = World::with_controller(scenario.clone(), seed, ControllerKind::Hormone);
            (w, "algorithm1")
        };
        let record = a
            .record_dir
            .as_ref()
            .map(|dir| crate::view::replay_path(dir, &format!("{who}-seed-{seed}")));
        crate::view::run_trial(w, seconds, record.as_deref())
    })?
    .into_iter()
    .collect::<Result<Vec<Outcome>>>()?;
    let (evolved, baseline) = outcomes.split_at(seeds.len());
    let report = Report {
        genome: a.genome.display().to_string(),
        seeds: a.seeds,
        evolved: Figures::of(evolved),
        algorithm1: a.algorithm1.then(|| Figures::of(baseline)),
    };
    if a.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
        "{} on {} fresh seeds from {} ({} s each):",
        report.genome, a.seeds, a.first_seed, seconds
    );
    report.evolved.print("the genome's rule");
    if let Some(b) = &report.algorithm1 {
        b.print("Algorithm 1 on the same seeds");
    }
    Ok(())
}
