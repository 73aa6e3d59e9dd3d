//! Measurements that settle the numbers the paper leaves open.
//!
//! - [`pheromone_levels`] checks the pheromone tuning against §5: "600 ... is the
//!   commonly encountered minimum pheromone concentration surrounding a robot in
//!   an already explored area", and a smaller value means ground only partly
//!   explored.
//! - [`flat_calibration`] turns 3D climbing trials into the flat engine's table.

use std::sync::Arc;

use serde::Serialize;

use crate::climb::{ClimbOutcome, distance_to_cross};
use crate::engine::{ClimbRow, FlatCalibration};
use crate::scenario::ControllerKind;
use crate::{Scenario, World};

/// Percentiles of a set of `lowestPH` samples.
#[derive(Clone, Debug, Serialize)]
pub struct Spread {
    /// Number of samples.
    pub samples: usize,
    /// 10th percentile.
    pub p10: f64,
    /// Median.
    pub median: f64,
    /// 90th percentile.
    pub p90: f64,
}

impl Spread {
    fn of(mut v: Vec<f64>) -> Self {
        v.sort_by(f64::total_cmp);
        let at = |q: f64| {
            if v.is_empty() {
                f64::NAN
            } else {
                v[((v.len() - 1) as f64 * q).round() as usize]
            }
        };
        Self {
            samples: v.len(),
            p10: at(0.1),
            median: at(0.5),
            p90: at(0.9),
        }
    }
}

/// `lowestPH` as robots sense it on ground explored long ago and on ground they
/// are exploring now.
#[derive(Clone, Debug, Serialize)]
pub struct PheromoneLevels {
    /// Samples where the checkpoint nearest the robot was first visited at least
    /// `explored_after_s` before.
    pub explored: Spread,
    /// Samples where it was first visited within the last `frontier_within_s`.
    pub frontier: Spread,
    /// The age that counts as explored, seconds.
    pub explored_after_s: f64,
    /// The age that counts as the frontier, seconds.
    pub frontier_within_s: f64,
}

/// Runs `seeds` trials of `seconds` and samples every robot's `lowestPH` once a
/// simulated second, sorted by how long ago the ground under it was first reached.
pub fn pheromone_levels(scenario: &Arc<Scenario>, seeds: &[u64], seconds: f64) -> PheromoneLevels {
    let (explored_after_s, frontier_within_s) = (60.0, 5.0);
    let (mut explored, mut frontier) = (Vec::new(), Vec::new());
    for &seed in seeds {
        // The swarm alone: the tuning concerns the level swarming leaves behind.
        let mut world = World::with_controller(scenario.clone(), seed, ControllerKind::Swarm);
        let per_second = scenario.steps_for(1.0).max(1);
        while world.time() < seconds {
            world.step();
            if !world.steps().is_multiple_of(per_second) {
                continue;
            }
            let now = world.time();
            for r in world.robots() {
                let [x, y, _] = r.pose.position;
                let lowest = world.pheromone().sample(x, y).lowest() as f64;
                let nearest = world.arena().checkpoints.iter().enumerate().min_by(|a, b| {
                    let d = |c: &(f64, f64)| (c.0 - x).powi(2) + (c.1 - y).powi(2);
                    d(a.1).total_cmp(&d(b.1))
                });
                let Some(first) = nearest.and_then(|(k, _)| world.metrics().visited_at[k]) else {
                    continue;
                };
                let age = now - first;
                if age >= explored_after_s {
                    explored.push(lowest);
                } else if age <= frontier_within_s {
                    frontier.push(lowest);
                }
            }
        }
    }
    PheromoneLevels {
        explored: Spread::of(explored),
        frontier: Spread::of(frontier),
        explored_after_s,
        frontier_within_s,
    }
}

/// The flat engine's table from 3D trials of [`crate::climb::climb`]: `speeds`
/// holds each chain length's trials on flat floor, `climbs` each length and wall
/// height's (metres) trials against the wall. A length's speed is the median
/// over its trials. A cell's hold is the median time its crossing trials took,
/// less the time the chain needs to crawl that far at its speed; a cell where
/// most trials never crossed cannot be climbed.
pub fn flat_calibration(
    base: &Scenario,
    speeds: &[(usize, Vec<ClimbOutcome>)],
    climbs: &[(usize, f64, Vec<ClimbOutcome>)],
) -> FlatCalibration {
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let speed: Vec<(usize, f64)> = speeds
        .iter()
        .filter(|(_, trials)| !trials.is_empty())
        .map(|(modules, trials)| {
            let v = median(trials.iter().map(|t| t.speed).collect());
            // Four decimals (0.1 mm/s) and tenths of seconds keep the file readable.
            (*modules, (v.max(0.0) * 1e4).round() / 1e4)
        })
        .collect();
    let table = FlatCalibration {
        speed,
        climb: Vec::new(),
    };
    let climb = climbs
        .iter()
        .map(|(modules, height, trials)| {
            let times: Vec<f64> = trials.iter().filter_map(|t| t.crossed_at_s).collect();
            let v = table.speed(*modules);
            let hold_s = (2 * times.len() > trials.len() && v > 0.0).then(|| {
                let crawl = distance_to_cross(base, *modules) / v;
                ((median(times) - crawl).max(0.0) * 10.0).round() / 10.0
            });
            ClimbRow {
                modules: *modules,
                height: *height,
                hold_s,
            }
        })
        .collect();
    FlatCalibration { climb, ..table }
}
