//! `snakeswarm climb`: the climbing table. For each chain length and wall height,
//! how many seeds a pre-assembled Snakebot crosses the wall in.

use std::sync::Arc;

use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;
use snakeswarm_sim::climb::climb;
use snakeswarm_sim::scenario::EngineKind;

use crate::output::{load_scenario_on, run_trials};

/// Arguments of `snakeswarm climb`.
#[derive(Args)]
pub struct ClimbArgs {
    /// A built-in scenario's name or a scenario file (robot, physics and gait are taken from it).
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// The engine: 3d (rigid-body physics) or flat (discs, calibrated from 3D);
    /// default: the scenario's.
    #[arg(long)]
    engine: Option<EngineKind>,
    /// Chain lengths, modules.
    #[arg(long, value_delimiter = ',', default_value = "1,3,5,7,9,11,15")]
    lengths: Vec<usize>,
    /// Wall heights, centimetres.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3,4,5,6,8")]
    heights: Vec<f64>,
    /// Seeds per cell, 1..=N.
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    /// Simulated seconds a chain has to cross.
    #[arg(long, default_value_t = 90.0)]
    seconds: f64,
    /// Trials at once (0: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print `{"cells": [{"length", "height_cm", "crossed", "seeds", ...}, ...]}`.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Cell {
    length: usize,
    height_cm: f64,
    crossed: usize,
    seeds: u64,
    /// Median time to cross among the seeds that crossed, seconds.
    median_cross_s: Option<f64>,
    /// Median speed of the chain's centre over the trial, m/s.
    median_speed_m_s: f64,
    /// The deepest any shell reached into the wall, over the cell's seeds, mm.
    deepest_in_wall_mm: f64,
}

/// Runs `snakeswarm climb`.
pub fn climb_table(args: ClimbArgs) -> Result<()> {
    let scenario = Arc::new(load_scenario_on(&args.scenario, args.engine)?);
    if args.lengths.is_empty() || args.lengths.contains(&0) {
        bail!("--lengths needs chain lengths of at least 1 module");
    }
    if args
        .heights
        .iter()
        .any(|h| !(h.is_finite() && *h >= 0.0 && *h < 100.0))
    {
        bail!("--heights are wall heights in centimetres, from 0 to under 100");
    }
    if args.seeds == 0 || !(args.seconds.is_finite() && args.seconds > 0.0) {
        bail!("--seeds and --seconds must be positive");
    }
    let trials: Vec<(usize, f64, u64)> = args
        .lengths
        .iter()
        .flat_map(|&l| {
            args.heights
                .iter()
                .flat_map(move |&h| (1..=args.seeds).map(move |s| (l, h, s)))
        })
        .collect();
    let outcomes = run_trials(args.threads, &trials, |&(l, h, s)| {
        climb(&scenario, l, h / 100.0, s, args.seconds)
    })?;
    let per_cell = args.seeds as usize;
    let cells: Vec<Cell> = trials
        .chunks(per_cell)
        .zip(outcomes.chunks(per_cell))
        .map(|(t, o)| {
            let mut times: Vec<f64> = o.iter().filter_map(|o| o.crossed_at_s).collect();
            times.sort_by(f64::total_cmp);
            let mut speeds: Vec<f64> = o.iter().map(|o| o.speed).collect();
            speeds.sort_by(f64::total_cmp);
            Cell {
                length: t[0].0,
                height_cm: t[0].1,
                crossed: times.len(),
                seeds: args.seeds,
                median_cross_s: (!times.is_empty()).then(|| times[times.len() / 2]),
                median_speed_m_s: speeds[speeds.len() / 2],
                deepest_in_wall_mm: o.iter().map(|o| o.deepest_in_wall).fold(0.0, f64::max)
                    * 1000.0,
            }
        })
        .collect();
    if args.json {
        println!("{}", serde_json::json!({ "cells": cells }));
        return Ok(());
    }
    println!(
        "Snakebots crossing a low wall within {} s ({} seeds per cell; crossed/seeds):",
        args.seconds, args.seeds
    );
    print!("{:>10}", "modules");
    for h in &args.heights {
        print!("{:>8}", format!("{h} cm"));
    }
    println!();
    for row in cells.chunks(args.heights.len()) {
        print!("{:>10}", row[0].length);
        for c in row {
            print!("{:>8}", format!("{}/{}", c.crossed, c.seeds));
        }
        println!();
    }
    if let Some(c) = cells
        .iter()
        .max_by(|a, b| a.deepest_in_wall_mm.total_cmp(&b.deepest_in_wall_mm))
    {
        println!(
            "deepest shell in a wall: {:.1} mm ({} modules, {} cm)",
            c.deepest_in_wall_mm, c.length, c.height_cm
        );
    }
    Ok(())
}
