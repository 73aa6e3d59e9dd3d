//! `snakeswarm check`: a physics sanity sweep. The mission runs on many seeds
//! while every robot is watched at every step for what rigid-body physics must
//! never do: poses that are not numbers, shells sunk into walls, robots outside
//! the arena, docks whose yaw lock gives way, and panics.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Result, bail};
use clap::Args;
use serde::{Deserialize, Serialize};
use snakeswarm_sim::arena::WallBox;
use snakeswarm_sim::scenario::EngineKind;
use snakeswarm_sim::{Scenario, World};

use crate::output::{KeptTrials, TrialKey, load_scenario_on, run_kept_trials, trial_identity};
use crate::run::set_controller;

/// Arguments of `snakeswarm check`.
#[derive(Args)]
pub struct CheckArgs {
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// The engine: 3d (rigid-body physics) or flat (discs, calibrated from 3D);
    /// default: the scenario's.
    #[arg(long)]
    engine: Option<EngineKind>,
    /// The robots' controller: hormone, swarm, assemble, or a genome file (.xml)
    /// (default: the scenario's).
    #[arg(long)]
    controller: Option<String>,
    /// Seeds to run.
    #[arg(long, default_value_t = 10)]
    seeds: u64,
    /// The first seed: the trials run seeds N..N+seeds-1.
    #[arg(long, default_value_t = 1)]
    first_seed: u64,
    /// Simulated seconds per trial (default: the scenario's trial length).
    #[arg(long)]
    seconds: Option<f64>,
    /// How far, metres, a shell may sink into a wall before it counts.
    #[arg(long, default_value_t = 0.01)]
    penetration: f64,
    /// The largest yaw, degrees, a docked pair may show (the fidelity issue's 5°).
    #[arg(long, default_value_t = 5.0)]
    yaw_limit_deg: f64,
    /// Trials at once (0: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Keep each finished trial's report in DIR, one JSON file each; run again with
    /// the same DIR, an interrupted check picks up where it stopped.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// What went wrong in one trial. Each count is of robots: a robot counts once per
/// trial however many steps it spends in the fault.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct Faults {
    /// Robots whose pose was ever not a finite number.
    nan_poses: usize,
    /// Robots whose shell was ever more than the tolerance inside a wall.
    wall_penetrations: usize,
    /// Robots that ever left the arena (the metrics' rule: 5 cm outside the floor).
    escaped: usize,
    /// Robots whose dock to the module ahead ever turned beyond the yaw limit.
    yaw_violations: usize,
    /// Whether the trial panicked (1) or ran to its end (0).
    panics: usize,
}

impl Faults {
    fn add(&mut self, o: &Faults) {
        self.nan_poses += o.nan_poses;
        self.wall_penetrations += o.wall_penetrations;
        self.escaped += o.escaped;
        self.yaw_violations += o.yaw_violations;
        self.panics += o.panics;
    }
}

/// One seed's faults and the worst it came to.
#[derive(Debug, Serialize, Deserialize)]
struct Trial {
    seed: u64,
    #[serde(flatten)]
    faults: Faults,
    /// The deepest a shell went into a wall, millimetres.
    deepest_penetration_mm: f64,
    /// The largest yaw between docked modules, degrees.
    max_dock_yaw_deg: f64,
    /// When and where each robot first showed each fault, to replay it.
    notes: Vec<String>,
}

#[derive(Serialize)]
struct Report {
    scenario: String,
    engine: EngineKind,
    controller: String,
    seeds: u64,
    first_seed: u64,
    seconds: f64,
    #[serde(flatten)]
    faults: Faults,
    deepest_penetration_mm: f64,
    max_dock_yaw_deg: f64,
    trials: Vec<Trial>,
}

/// Runs `snakeswarm check`.
pub fn check(a: CheckArgs) -> Result<()> {
    let mut scenario = load_scenario_on(&a.scenario, a.engine)?;
    let rule = set_controller(&mut scenario, a.controller.as_deref())?;
    let seconds = a.seconds.unwrap_or(scenario.trial_seconds);
    if a.seeds == 0 || !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seeds and --seconds must be positive");
    }
    if !(a.penetration.is_finite() && a.penetration >= 0.0) {
        bail!("--penetration must be a distance of 0 m or more");
    }
    if !(a.yaw_limit_deg.is_finite() && a.yaw_limit_deg > 0.0) {
        bail!("--yaw-limit-deg must be a positive angle");
    }
    let scenario = Arc::new(scenario);
    let seeds: Vec<u64> = (0..a.seeds).map(|k| a.first_seed + k).collect();
    let limits = Limits {
        penetration: a.penetration,
        yaw: a.yaw_limit_deg.to_radians(),
    };
    let kept = a.out.as_deref().map(KeptTrials::open).transpose()?;
    // A genome's trials depend on the genome, not only on its file's name.
    let genome = match (&rule, &a.controller) {
        (Some(_), Some(path)) => std::fs::read_to_string(path).unwrap_or_default(),
        _ => String::new(),
    };
    let key = |&seed: &u64| TrialKey {
        label: format!("check-seed-{seed}"),
        identity: format!(
            "{}penetration = {:?}\nyaw = {:?}\n{genome}",
            trial_identity(&scenario, seed, seconds),
            limits.penetration,
            limits.yaw
        ),
    };
    let trials = run_kept_trials(a.threads, &seeds, kept.as_ref(), key, |&seed| {
        let mut watch = Watch::default();
        let ran = catch_unwind(AssertUnwindSafe(|| {
            let mut world = match &rule {
                Some(rule) => World::with_rule(scenario.clone(), seed, rule.clone()),
                None => World::new(scenario.clone(), seed),
            };
            watch.start(&world);
            let end = world.scenario().steps_for(seconds);
            while world.steps() < end {
                world.step();
                watch.look(&world, &limits);
            }
        }));
        Ok(watch.finish(seed, ran.is_err()))
    })?;
    let mut faults = Faults::default();
    for t in &trials {
        faults.add(&t.faults);
    }
    let report = Report {
        scenario: scenario.name.clone(),
        engine: scenario.engine,
        controller: a
            .controller
            .clone()
            .unwrap_or_else(|| scenario.controller.to_string()),
        seeds: a.seeds,
        first_seed: a.first_seed,
        seconds,
        faults,
        deepest_penetration_mm: trials
            .iter()
            .map(|t| t.deepest_penetration_mm)
            .fold(0.0, f64::max),
        max_dock_yaw_deg: trials
            .iter()
            .map(|t| t.max_dock_yaw_deg)
            .fold(0.0, f64::max),
        trials,
    };
    if a.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print_human(&report, &a);
    }
    Ok(())
}

fn print_human(r: &Report, a: &CheckArgs) {
    println!(
        "check: {} on {}, {} controller, seeds {}..={} x {} s",
        r.scenario,
        r.engine,
        r.controller,
        r.first_seed,
        r.first_seed + r.seeds - 1,
        r.seconds
    );
    let f = &r.faults;
    let rows = [
        ("poses not finite", f.nan_poses, String::new()),
        (
            "shells in walls",
            f.wall_penetrations,
            format!(
                "(over {} mm; deepest {:.1} mm)",
                a.penetration * 1000.0,
                r.deepest_penetration_mm
            ),
        ),
        ("left the arena", f.escaped, String::new()),
        (
            "docks beyond the yaw limit",
            f.yaw_violations,
            format!(
                "(over {}°; largest {:.1}°)",
                a.yaw_limit_deg, r.max_dock_yaw_deg
            ),
        ),
        ("trials that panicked", f.panics, String::new()),
    ];
    for (what, n, note) in rows {
        println!("  {what:<28} {n:>5} {note}");
    }
    let bad: Vec<String> = r
        .trials
        .iter()
        .filter(|t| {
            let f = &t.faults;
            f.nan_poses + f.wall_penetrations + f.escaped + f.yaw_violations + f.panics > 0
        })
        .map(|t| t.seed.to_string())
        .collect();
    if bad.is_empty() {
        println!("every seed clean");
    } else {
        println!("seeds with a fault: {}", bad.join(", "));
        for t in r.trials.iter().filter(|t| !t.notes.is_empty()) {
            for n in &t.notes {
                println!("  seed {}: {n}", t.seed);
            }
        }
    }
}

struct Limits {
    penetration: f64,
    /// Radians.
    yaw: f64,
}

/// Watches one trial, step after step.
#[derive(Default)]
struct Watch {
    radius: f64,
    walls: Vec<WallBox>,
    /// Per robot: which faults it has shown.
    nan: Vec<bool>,
    sunk: Vec<bool>,
    out: Vec<bool>,
    yawed: Vec<bool>,
    deepest: f64,
    max_yaw: f64,
    notes: Vec<String>,
}

impl Watch {
    fn start(&mut self, world: &World) {
        let s: &Scenario = world.scenario();
        let n = world.robots().len();
        self.radius = s.robot.diameter / 2.0;
        self.walls = world.arena().walls.clone();
        self.nan = vec![false; n];
        self.sunk = vec![false; n];
        self.out = vec![false; n];
        self.yawed = vec![false; n];
    }

    fn look(&mut self, world: &World, limits: &Limits) {
        let t = world.time();
        for (i, r) in world.robots().iter().enumerate() {
            let p = r.pose;
            let [x, y, z] = p.position;
            if !(p.position.iter().all(|v| v.is_finite()) && p.heading.is_finite()) {
                note(&mut self.nan[i], &mut self.notes, || {
                    format!("robot {i} at {t:.2} s: pose not finite")
                });
                continue;
            }
            // The metrics' own rule: more than a shell's width outside the floor.
            if world.metrics().escaped[i] {
                note(&mut self.out[i], &mut self.notes, || {
                    format!("robot {i} at {t:.2} s: out of the arena at ({x:.3}, {y:.3}, {z:.3})")
                });
            }
            for w in &self.walls {
                let depth = w.shell_depth([x, y, z], self.radius);
                self.deepest = self.deepest.max(depth);
                if depth > limits.penetration {
                    note(&mut self.sunk[i], &mut self.notes, || {
                        format!(
                            "robot {i} at {t:.2} s: {:.1} mm into the {:?} wall at x {:.2}-{:.2}, \
                             centre ({x:.3}, {y:.3}, {z:.3}), {}",
                            depth * 1000.0,
                            w.kind,
                            w.x_min,
                            w.x_max,
                            r.activity
                        )
                    });
                }
            }
            if let Some(yaw) = r.dock_yaw {
                self.max_yaw = self.max_yaw.max(yaw.abs());
                if yaw.abs() > limits.yaw {
                    note(&mut self.yawed[i], &mut self.notes, || {
                        format!(
                            "robot {i} at {t:.2} s: {:.1}° of yaw to robot {}, {}",
                            yaw.abs().to_degrees(),
                            r.docked_to.unwrap_or(i),
                            r.activity
                        )
                    });
                }
            }
        }
    }

    fn finish(self, seed: u64, panicked: bool) -> Trial {
        let count = |v: &[bool]| v.iter().filter(|&&b| b).count();
        Trial {
            seed,
            faults: Faults {
                nan_poses: count(&self.nan),
                wall_penetrations: count(&self.sunk),
                escaped: count(&self.out),
                yaw_violations: count(&self.yawed),
                panics: usize::from(panicked),
            },
            deepest_penetration_mm: self.deepest * 1000.0,
            max_dock_yaw_deg: self.max_yaw.to_degrees(),
            notes: self.notes,
        }
    }
}

/// Marks a robot's fault, noting the first time it shows.
fn note(seen: &mut bool, notes: &mut Vec<String>, what: impl FnOnce() -> String) {
    if !*seen {
        *seen = true;
        notes.push(what());
    }
}
