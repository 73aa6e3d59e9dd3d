//! `snakeswarm run`: one trial, a summary, and optionally snapshots.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;
use snakeswarm_sim::record::replay::Recorder;
use snakeswarm_sim::record::timeline::Timeline;
use snakeswarm_sim::robot::{self, Rule};
use snakeswarm_sim::scenario::EngineKind;
use snakeswarm_sim::{Outcome, Scenario, World};

use crate::output::{ensure_dir, load_scenario_on, progress_bar, write_atomic};

/// Arguments of `snakeswarm run`.
#[derive(Args)]
pub struct RunArgs {
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// The engine: 3d (rigid-body physics) or flat (discs, calibrated from 3D);
    /// default: the scenario's.
    #[arg(long)]
    engine: Option<EngineKind>,
    /// Seed of the trial (default: the scenario's).
    #[arg(long)]
    seed: Option<u64>,
    /// Simulated seconds to run (default: the scenario's trial length).
    #[arg(long)]
    seconds: Option<f64>,
    /// The robots' controller: hormone, swarm, assemble, or a genome file (.xml)
    /// whose evolved rule replaces Algorithm 1 (default: the scenario's).
    #[arg(long)]
    controller: Option<String>,
    /// Algorithm 1's NHEADMODULES, the robots that may initiate a Snakebot.
    #[arg(long)]
    heads: Option<usize>,
    /// Folder for summary.json and snapshots.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Simulated times, seconds, at which to write a snapshot PNG into --out,
    /// e.g. 10,78,260.
    #[arg(long, value_delimiter = ',')]
    snapshots: Vec<f64>,
    /// The x range, metres, that snapshots show, e.g. 0,8 (default: the whole arena).
    #[arg(long, value_delimiter = ',', value_name = "X0,X1")]
    view: Option<Vec<f64>>,
    /// Write the trial's replay to FILE, to watch with `snakeswarm view FILE`.
    #[arg(long, value_name = "FILE")]
    record: Option<PathBuf>,
    /// Print the summary as one JSON object on standard output, and nothing else.
    #[arg(long)]
    json: bool,
}

/// Puts the controller a `--controller` value names into `scenario`: a built-in
/// name, or a genome file whose evolved rule the hormone controller runs (returned).
pub fn set_controller(scenario: &mut Scenario, value: Option<&str>) -> Result<Option<Rule>> {
    match value {
        Some(value) => robot::set_controller(scenario, value).context("--controller"),
        None => Ok(None),
    }
}

/// The summary of one run: the deterministic outcome plus how long it took.
#[derive(Serialize)]
struct Summary {
    #[serde(flatten)]
    outcome: Outcome,
    wall_s: f64,
    realtime_factor: f64,
}

/// Runs `snakeswarm run`.
pub fn run(args: RunArgs) -> Result<()> {
    let mut scenario = load_scenario_on(&args.scenario, args.engine)?;
    let rule = set_controller(&mut scenario, args.controller.as_deref())?;
    if let Some(h) = args.heads {
        if h == 0 {
            bail!("--heads must be at least 1");
        }
        scenario.hormone.head_modules = h;
    }
    let seconds = args.seconds.unwrap_or(scenario.trial_seconds);
    if !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seconds must be a positive number of simulated seconds, is {seconds}");
    }
    let mut snapshots = args.snapshots.clone();
    snapshots.sort_by(f64::total_cmp);
    if let Some(t) = snapshots
        .iter()
        .find(|t| !(t.is_finite() && **t >= 0.0 && **t <= seconds))
    {
        bail!("--snapshots: {t} s is not within the run's 0 to {seconds} s");
    }
    let view = crate::view::check_view(args.view.as_deref())?;
    if !snapshots.is_empty() && args.out.is_none() {
        bail!("--snapshots needs --out DIR to write the images into");
    }
    if let Some(dir) = &args.out {
        ensure_dir(dir)?;
    }
    let seed = args.seed.unwrap_or(scenario.seed);
    let scenario = Arc::new(scenario);
    let mut world = match rule {
        Some(rule) => World::with_rule(scenario, seed, rule),
        None => World::new(scenario, seed),
    };

    let bar = progress_bar(seconds.round() as u64, "sim s");
    let started = Instant::now();
    let mut pending = snapshots.iter().peekable();
    let mut write_due = |world: &World| -> Result<()> {
        while let Some(&&t) = pending.peek() {
            if world.time() + 1e-9 < t {
                break;
            }
            if let Some(dir) = &args.out {
                let mut scene = snakeswarm_sim::record::scene(world);
                if let Some(v) = view {
                    scene.view_x = v;
                }
                let png = snakeswarm_sim::record::snapshot::render_png(
                    &scene,
                    crate::view::SNAPSHOT_WIDTH,
                )?;
                write_atomic(&crate::view::snapshot_path(dir, t), &png)?;
            }
            pending.next();
        }
        Ok(())
    };
    write_due(&world)?;
    let end = world.scenario().steps_for(seconds);
    let per_second = world.scenario().steps_for(1.0).max(1);
    let mut timeline = args.out.as_ref().map(|_| Timeline::new());
    if let Some(t) = &mut timeline {
        t.record(&world);
    }
    let mut recorder = args.record.as_ref().map(|_| Recorder::new(&world));
    while world.steps() < end {
        world.step();
        if let Some(r) = &mut recorder {
            r.observe(&world);
        }
        write_due(&world)?;
        if world.steps().is_multiple_of(per_second) {
            bar.set_position(world.time().round() as u64);
            if let Some(t) = &mut timeline {
                t.record(&world);
            }
        }
    }
    bar.finish_and_clear();
    if let (Some(r), Some(path)) = (recorder, &args.record) {
        write_atomic(path, &r.finish(&world).to_bytes())?;
    }
    if let (Some(t), Some(dir)) = (timeline, &args.out) {
        write_atomic(&dir.join("timeline.csv"), t.to_csv().as_bytes())?;
    }
    let wall_s = started.elapsed().as_secs_f64();
    let outcome = world.outcome();
    let summary = Summary {
        realtime_factor: outcome.simulated_s / wall_s.max(1e-9),
        outcome,
        wall_s,
    };
    let json = serde_json::to_string_pretty(&summary)?;
    if let Some(dir) = &args.out {
        write_atomic(&dir.join("summary.json"), format!("{json}\n").as_bytes())?;
    }
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        print_human(&summary);
    }
    Ok(())
}

fn print_human(s: &Summary) {
    let o = &s.outcome;
    println!(
        "{} · seed {} · {} controller · {} robots",
        o.scenario, o.seed, o.controller, o.robots
    );
    println!(
        "  simulated        {:.1} s in {:.1} s wall ({:.0}x real time)",
        o.simulated_s, s.wall_s, s.realtime_factor
    );
    println!(
        "  checkpoints      {} of {} visited ({:.0}%)",
        o.checkpoints_visited,
        o.checkpoints_total,
        100.0 * o.checkpoints_visited as f64 / o.checkpoints_total.max(1) as f64
    );
    match o.first_cleared_s {
        Some(t) => println!(
            "  cleared          {} robots, the first after {:.1} s",
            o.robots_cleared, t
        ),
        None => println!("  cleared          no robot cleared all obstacles"),
    }
    println!("  easternmost      x = {:.2} m", o.max_x);
    if o.docking_events > 0 {
        let first = o.first_snakebot_s.map_or(String::from("none moved"), |t| {
            format!("the first moved after {t:.1} s")
        });
        println!(
            "  Snakebots        {} formed, at most {} at once, largest {} modules, {} docks; {first}",
            o.snakebots_formed, o.max_snakebots_at_once, o.max_snakebot_size, o.docking_events
        );
        if let Some(t) = o.reconfiguration_s {
            println!(
                "  reconfiguration  {t:.1} s from the first dock request to a moving Snakebot"
            );
        }
        println!(
            "  yaw lock         docked modules turned at most {:.1} deg; {} robots cleared while docked",
            o.max_dock_yaw_deg, o.robots_cleared_in_chain
        );
    }
    if o.state_time_s[1..].iter().any(|t| *t > 0.0) {
        let shares: Vec<String> = o
            .state_time_s
            .iter()
            .enumerate()
            .map(|(s, t)| format!("{s}: {:.0}", t))
            .collect();
        println!("  robot-seconds    in states {}", shares.join(", "));
        let moves: Vec<String> = o
            .transitions
            .iter()
            .map(|(k, n)| format!("{k} x{n}"))
            .collect();
        println!("  transitions      {}", moves.join(", "));
    }
    if let Some(n) = o.between_walls_visited {
        println!("  between walls    {n} checkpoints visited between the low walls");
    }
    println!("  fitness (Eq. 2)  {}", o.fitness);
    if o.robots_escaped > 0 {
        println!(
            "  warning          {} robots left the arena (a physics failure)",
            o.robots_escaped
        );
    }
}
