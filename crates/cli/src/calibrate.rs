//! `snakeswarm calibrate`: the measurements behind the scenario's open numbers.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use snakeswarm_sim::calibration::{Spread, flat_calibration, pheromone_levels, wheel_response};
use snakeswarm_sim::climb::climb;
use snakeswarm_sim::scenario::EngineKind;

use crate::output::{load_scenario, run_trials, write_atomic};

/// What `snakeswarm calibrate` measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Target {
    /// The `lowestPH` robots sense, against the paper's 600.
    Pheromone,
    /// The flat engine's table, measured in 3D: a lone robot's wheel response,
    /// Snakebot speeds and climbing holds.
    Flat,
}

/// Arguments of `snakeswarm calibrate`.
#[derive(Args)]
pub struct CalibrateArgs {
    /// What to measure.
    #[arg(value_enum, default_value = "pheromone")]
    target: Target,
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// Trials to sample, seeds 1..=N (default: 3 for pheromone, 5 per cell for flat).
    #[arg(long)]
    seeds: Option<u64>,
    /// Simulated seconds per trial (default: 300 for pheromone, 90 per climb for flat).
    #[arg(long)]
    seconds: Option<f64>,
    /// flat: chain lengths, modules.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "2,3,4,5,6,7,8,9,10,11,12,13,14,15"
    )]
    lengths: Vec<usize>,
    /// flat: low-wall heights, centimetres.
    #[arg(long, value_delimiter = ',', default_value = "2,3,4,5,6,8")]
    heights: Vec<f64>,
    /// flat: where to write the table.
    #[arg(long, default_value = "calibration/flat.toml")]
    out: PathBuf,
    /// flat: trials at once (0: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `snakeswarm calibrate`.
pub fn calibrate(args: CalibrateArgs) -> Result<()> {
    match args.target {
        Target::Pheromone => pheromone(args),
        Target::Flat => flat(args),
    }
}

/// `calibrate flat`: 3D chains on flat floor for their speed (30 s each) and
/// against low walls for their holds, written as the flat engine's table.
fn flat(args: CalibrateArgs) -> Result<()> {
    let mut scenario = load_scenario(&args.scenario)?;
    // The table is what 3D does, whatever engine the scenario names.
    scenario.engine = EngineKind::ThreeD;
    let seeds = args.seeds.unwrap_or(5);
    let seconds = args.seconds.unwrap_or(90.0);
    if seeds == 0 || !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seeds and --seconds must be positive");
    }
    if args.lengths.is_empty() || args.lengths.contains(&0) {
        bail!("--lengths needs chain lengths of at least 1 module");
    }
    if args
        .heights
        .iter()
        .any(|h| !(h.is_finite() && *h > 0.0 && *h < 100.0))
    {
        bail!("--heights are wall heights in centimetres, above 0 and under 100");
    }
    let mut lengths = args.lengths.clone();
    lengths.sort_unstable();
    lengths.dedup();
    // Height 0 is flat floor: the speed trials.
    let cells: Vec<(usize, f64)> = lengths
        .iter()
        .flat_map(|&l| {
            std::iter::once(0.0)
                .chain(args.heights.iter().map(|h| h / 100.0))
                .map(move |h| (l, h))
        })
        .collect();
    let trials: Vec<(usize, f64, u64)> = cells
        .iter()
        .flat_map(|&(l, h)| (1..=seeds).map(move |s| (l, h, s)))
        .collect();
    let outcomes = run_trials(args.threads, &trials, |&(l, h, s)| {
        climb(&scenario, l, h, s, if h == 0.0 { 30.0 } else { seconds })
    })?;
    let per_cell = seeds as usize;
    let mut speeds = Vec::new();
    let mut climbs = Vec::new();
    for (&(l, h), o) in cells.iter().zip(outcomes.chunks(per_cell)) {
        if h == 0.0 {
            speeds.push((l, o.to_vec()));
        } else {
            climbs.push((l, h, o.to_vec()));
        }
    }
    let table = flat_calibration(&scenario, wheel_response(&scenario), &speeds, &climbs);
    let header = format!(
        "# The flat engine's table, measured in 3D by `snakeswarm calibrate flat` on the\n\
         # {} scenario ({} seeds a cell, {} s a climb). Rewrite it with that command\n\
         # after any change to the 3D robot, physics or gait.\n",
        scenario.name, seeds, seconds
    );
    write_atomic(&args.out, format!("{header}{}", table.to_toml()).as_bytes())?;
    if args.json {
        println!("{}", serde_json::to_string(&table)?);
        return Ok(());
    }
    println!("wrote {}", args.out.display());
    println!(
        "a lone robot: lag {} s, speed x{}, turn x{}, encoders x{}, encoder lead {} s",
        table.wheel_lag_s,
        table.forward_scale,
        table.turn_scale,
        table.encoder_scale,
        table.encoder_lead_s
    );
    println!(
        "{:>8} {:>8}  hold at the wall, s, per height",
        "modules", "m/s"
    );
    for &l in &lengths {
        print!("{l:>8} {:>8.3} ", table.speed(l));
        for row in table.climb.iter().filter(|r| r.modules == l) {
            let hold = row.hold_s.map_or("-".into(), |h| format!("{h:.0}"));
            print!(" {:>4} cm: {hold:>4}", row.height * 100.0);
        }
        println!();
    }
    Ok(())
}

/// `calibrate pheromone`: the `lowestPH` robots sense on explored ground and at
/// the frontier, to set the pheromone parameters against the paper's 600.
fn pheromone(args: CalibrateArgs) -> Result<()> {
    let scenario = Arc::new(load_scenario(&args.scenario)?);
    let (seeds, seconds) = (args.seeds.unwrap_or(3), args.seconds.unwrap_or(300.0));
    if seeds == 0 || !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seeds and --seconds must be positive");
    }
    let seeds: Vec<u64> = (1..=seeds).collect();
    let levels = pheromone_levels(&scenario, &seeds, seconds);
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
        seeds.len(),
        seconds,
        scenario.name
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
