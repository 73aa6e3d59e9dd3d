//! `snakeswarm bench`: how fast the default trial runs on this machine.

use std::sync::Arc;
use std::time::Instant;

use anyhow::{Result, bail};
use clap::Args;
use snakeswarm_sim::World;
use snakeswarm_sim::scenario::ControllerKind;
use snakeswarm_sim::scenario::EngineKind;

use crate::output::load_scenario_on;

/// Arguments of `snakeswarm bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// The engine: 3d (rigid-body physics) or flat (discs, calibrated from 3D);
    /// default: the scenario's.
    #[arg(long)]
    engine: Option<EngineKind>,
    /// The robots' controller (default: the scenario's).
    #[arg(long)]
    controller: Option<ControllerKind>,
    /// Robots: the scenario's robots, physics and controller in an open square
    /// arena sized for this many (default: the scenario as it is).
    #[arg(long)]
    robots: Option<usize>,
    /// Simulated seconds per trial.
    #[arg(long, default_value_t = 200.0)]
    seconds: f64,
    /// Trials, each with its own seed; the figure is their total.
    #[arg(long, default_value_t = 3)]
    trials: u64,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `snakeswarm bench`: whole trials on one thread, timed end to end.
pub fn bench(args: BenchArgs) -> Result<()> {
    let mut scenario = load_scenario_on(&args.scenario, args.engine)?;
    if let Some(c) = args.controller {
        scenario.controller = c;
    }
    if !(args.seconds.is_finite() && args.seconds > 0.0) || args.trials == 0 {
        bail!("--seconds and --trials must be positive");
    }
    if let Some(n) = args.robots {
        if n == 0 {
            bail!("--robots must be at least 1");
        }
        scenario = scenario.open_arena(n);
        scenario.validate()?;
    }
    let scenario = Arc::new(scenario);
    let (mut simulated, mut wall, mut steps) = (0.0, 0.0, 0u64);
    for trial in 0..args.trials {
        let started = Instant::now();
        let mut world = World::new(scenario.clone(), scenario.seed + trial);
        world.run_until(args.seconds, |_| {});
        wall += started.elapsed().as_secs_f64();
        simulated += world.time();
        steps += world.steps();
    }
    let factor = simulated / wall;
    let step_us = wall / steps as f64 * 1e6;
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "scenario": scenario.name, "engine": scenario.engine, "controller": scenario.controller.to_string(),
                "robots": scenario.start.robots, "simulated_s": simulated, "wall_s": wall,
                "realtime_factor": factor, "control_step_us": step_us, "threads": 1,
            })
        );
    } else {
        println!(
            "{} · {} engine · {} controller · {} robots · {} trials of {} s",
            scenario.name,
            scenario.engine,
            scenario.controller,
            scenario.start.robots,
            args.trials,
            args.seconds
        );
        println!(
            "  {factor:.0}x real time ({simulated:.0} simulated s in {wall:.1} s wall, one thread)"
        );
        println!(
            "  {step_us:.0} µs per control step of {} ms",
            scenario.physics.control_step * 1e3
        );
    }
    Ok(())
}
