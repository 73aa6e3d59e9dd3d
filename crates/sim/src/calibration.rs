//! Measurements that settle the numbers the paper leaves open.
//!
//! - [`pheromone_levels`] checks the pheromone tuning against §5: "600 ... is the
//!   commonly encountered minimum pheromone concentration surrounding a robot in
//!   an already explored area", and a smaller value means ground only partly
//!   explored.
//! - [`flat_calibration`] turns 3D climbing trials into the flat engine's table,
//!   and [`wheel_response`] measures how a 3D robot's body and encoders follow
//!   its wheels.

use std::sync::Arc;

use serde::Serialize;

use crate::arena::Arena;
use crate::climb::{ClimbOutcome, climbing_scenario, distance_to_cross};
use crate::engine::{ClimbRow, Engine, FlatCalibration, Rapier3d};
use crate::robot::wrap_angle;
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

/// How a lone 3D robot's body and encoders follow its wheels, for the flat
/// engine's free discs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WheelResponse {
    /// Time constant, seconds, of the first-order lag with which the body's speed
    /// and turn rate follow a new wheel command.
    pub lag_s: f64,
    /// The body's settled speed over the wheels' rim speed, straight ahead.
    pub forward_scale: f64,
    /// The body's settled turn rate over what its wheels imply, on the spot.
    pub turn_scale: f64,
    /// Encoder distance over distance travelled, cruising straight: the wheels
    /// slip a little, so they turn more than the body moves.
    pub encoder_scale: f64,
    /// Seconds by which the encoders run ahead of the body while it speeds up
    /// (and fall behind while it slows): their forward reading exceeds the body's
    /// speed by this times its acceleration.
    pub encoder_lead_s: f64,
}

/// Measures a [`WheelResponse`] in 3D. From rest on open floor a robot's wheels
/// are set to full speed for 2 s, once both forward and once in opposite senses
/// (a turn on the spot).
/// - The lag: body speed and turn rate rise as `1 - exp(-t / lag)` of where they
///   settle (the last half second); it is the mean of `-t / ln(1 - fraction)` over
///   the steps between a fifth and four fifths of the way.
/// - The forward and turn scales: where speed and turn rate settle, over what the
///   wheels' rim speeds imply.
/// - The encoder scale: the encoders' forward distance over the body's, settled.
/// - The lead: what the encoders gained on the scaled body's distance over the
///   first second, over the speed the body gained.
pub fn wheel_response(base: &Scenario) -> WheelResponse {
    let mut s = climbing_scenario(base, 1, 0.0);
    s.arena.width = 2.0;
    let arena = Arena::new(&s);
    let (dt, v) = (s.physics.control_step, s.robot.max_speed);
    let steps = (2.0 / dt).round() as usize;
    let tail = (0.5 / dt).round() as usize;
    let mut lags = Vec::new();
    let mut scales = Vec::new();
    let (mut body, mut encoder) = (Vec::new(), Vec::new());
    for sense in [1.0, -1.0] {
        let mut robot = Rapier3d::new(&s, &arena, &[(1.0, 1.0, 0.0)]);
        // Let the shell settle on the floor first.
        for _ in 0..30 {
            robot.step();
        }
        let mut rates = Vec::new();
        for _ in 0..steps {
            let before = robot.pose(0);
            robot.set_wheel_speeds(0, v * sense, v);
            robot.step();
            let now = robot.pose(0);
            let (dx, dy) = (
                now.position[0] - before.position[0],
                now.position[1] - before.position[1],
            );
            if sense > 0.0 {
                let forward = (dx * before.heading.cos() + dy * before.heading.sin()) / dt;
                let (left, right) = robot.wheel_speeds(0);
                body.push(forward);
                encoder.push((left + right) / 2.0);
                rates.push(forward);
            } else {
                rates.push(wrap_angle(now.heading - before.heading) / dt);
            }
        }
        let settled = rates[steps - tail..].iter().sum::<f64>() / tail as f64;
        let implied = if sense > 0.0 {
            v
        } else {
            2.0 * v / s.robot.wheel_track
        };
        scales.push(settled / implied);
        for (k, rate) in rates.iter().enumerate() {
            let fraction = rate / settled;
            if (0.2..=0.8).contains(&fraction) {
                lags.push(-((k + 1) as f64 * dt) / (1.0 - fraction).ln());
            }
        }
    }
    let sum = |v: &[f64]| v.iter().sum::<f64>();
    let encoder_scale = sum(&encoder[steps - tail..]) / sum(&body[steps - tail..]);
    // What the encoders gained on the scaled body over the first second, per
    // unit of speed gained: a lead integrates to lead times the change in speed.
    let ramp = (1.0 / dt).round() as usize;
    let excess = (sum(&encoder[..ramp]) - encoder_scale * sum(&body[..ramp])) * dt;
    let gained = body[ramp - 1];
    // Three decimals (four for the encoders' fine slip) keep the file readable.
    let round = |x: f64| (x * 1000.0).round() / 1000.0;
    WheelResponse {
        lag_s: round(sum(&lags) / lags.len().max(1) as f64),
        forward_scale: round(scales[0]),
        turn_scale: round(scales[1]),
        encoder_scale: (encoder_scale * 1e4).round() / 1e4,
        encoder_lead_s: round(if gained > 0.0 { excess / gained } else { 0.0 }),
    }
}

/// The flat engine's table from a robot's [`wheel_response`] and 3D trials of
/// [`crate::climb::climb`]: `speeds` holds each chain length's trials on flat
/// floor, `climbs` each length and wall height's (metres) trials against the
/// wall. A length's speed is the median over its trials. A cell's hold is the
/// median time its crossing trials took, less the time the chain needs to crawl that far at its speed; a cell where
/// most trials never crossed cannot be climbed.
pub fn flat_calibration(
    base: &Scenario,
    wheels: WheelResponse,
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
        wheel_lag_s: wheels.lag_s,
        forward_scale: wheels.forward_scale,
        turn_scale: wheels.turn_scale,
        encoder_scale: wheels.encoder_scale,
        encoder_lead_s: wheels.encoder_lead_s,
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
