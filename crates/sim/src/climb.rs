//! The climbing experiment: does a pre-assembled Snakebot of a given length cross
//! a low wall of a given height? Its table settles the corridor's low-wall height
//! (DESIGN §2: about 7 or more modules should cross, 5 or fewer should not).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::arena::Arena;
use crate::engine::{Bodies, Engine};
use crate::robot::pitch_target;
use crate::scenario::{Scenario, WallKind, WallSpec};
use crate::seed;

/// Where the chain's head starts, and how far before the wall's west face.
const HEAD_X: f64 = 2.0;
const GAP_TO_WALL: f64 = 1.0;
const WALL_THICKNESS: f64 = 0.05;

/// One climbing trial.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ClimbOutcome {
    /// Whether every module's centre ended east of the wall.
    pub crossed: bool,
    /// When the last module's centre passed the wall's east face, seconds.
    pub crossed_at_s: Option<f64>,
    /// The head's forward progress, metres.
    pub head_advance: f64,
    /// How far the chain's centre moved east on average over the trial, m/s.
    pub speed: f64,
    /// The deepest any module's shell reached into the wall at any step, metres:
    /// a chain swinging its modules onto the wall's edge is where fast contacts are
    /// missed (docs/checks.md).
    pub deepest_in_wall: f64,
}

/// How far the last module of a chain of `length` travels in [`climb`] before
/// its centre is past the wall's east face, metres.
pub fn distance_to_cross(base: &Scenario, length: usize) -> f64 {
    let d = base.robot.diameter;
    GAP_TO_WALL + d / 2.0 + WALL_THICKNESS + (length as f64 - 1.0) * d
}

/// A straight corridor 1 m wide with one low wall of `height` metres (none when
/// `height` is 0), for a chain of `length` modules starting 1 m before it.
pub fn climbing_scenario(base: &Scenario, length: usize, height: f64) -> Scenario {
    let mut s = base.clone();
    let wall_x = HEAD_X + s.robot.diameter / 2.0 + GAP_TO_WALL;
    s.arena.length = wall_x + 1.0 + length as f64 * s.robot.diameter;
    s.arena.walls = if height > 0.0 {
        vec![WallSpec {
            kind: WallKind::Low,
            x: wall_x + WALL_THICKNESS / 2.0,
            thickness: WALL_THICKNESS,
            height,
            span: None,
            gaps: vec![],
            gap_height: None,
        }]
    } else {
        vec![]
    };
    s.start.robots = length;
    s
}

/// Runs one chain of `length` modules against a wall of `height` metres for
/// `seconds`. The seed jitters the chain's start (a few millimetres and degrees)
/// and the phase of its gait, so that seeds sample the physics around one setup.
pub fn climb(base: &Scenario, length: usize, height: f64, seed: u64, seconds: f64) -> ClimbOutcome {
    let s = climbing_scenario(base, length, height);
    let arena = Arena::new(&s);
    let mut rng = ChaCha8Rng::seed_from_u64(seed::derive(seed, seed::stream::START));
    let d = s.robot.diameter;
    let y0 = s.arena.width / 2.0 + rng.random_range(-0.01..0.01);
    let starts: Vec<(f64, f64, f64)> = (0..length)
        .map(|k| (HEAD_X - k as f64 * d, y0, rng.random_range(-0.03..0.03)))
        .collect();
    let phase = rng.random_range(0.0..std::f64::consts::TAU);
    let mut physics = Bodies::new(&s, &arena, &starts, seed);
    for k in 1..length {
        physics.dock(k, k - 1);
    }
    let wall = arena.obstacles().first().copied();
    let wall_east = wall.map_or(f64::INFINITY, |w| w.x_max);
    let radius = d / 2.0;
    let dt = s.physics.control_step;
    let steps = (seconds / dt).round() as usize;
    let centre_x =
        |p: &Bodies| (0..length).map(|k| p.pose(k).position[0]).sum::<f64>() / length as f64;
    let (start_centre, start_head) = (centre_x(&physics), physics.pose(0).position[0]);
    let mut crossed_at_s = None;
    let mut deepest_in_wall = 0.0_f64;
    for step in 0..steps {
        let t = step as f64 * dt + phase / s.snakebot.frequency;
        for k in 0..length {
            physics.set_wheel_speeds(k, s.snakebot.wheel_speed, s.snakebot.wheel_speed);
            physics.set_pitch(k, pitch_target(&s.snakebot, k, length, t));
        }
        physics.step();
        if let Some(w) = &wall {
            for k in 0..length {
                deepest_in_wall =
                    deepest_in_wall.max(w.shell_depth(physics.pose(k).position, radius));
            }
        }
        let tail_x = (0..length)
            .map(|k| physics.pose(k).position[0])
            .fold(f64::INFINITY, f64::min);
        if crossed_at_s.is_none() && tail_x > wall_east {
            crossed_at_s = Some((step + 1) as f64 * dt);
        }
    }
    ClimbOutcome {
        crossed: crossed_at_s.is_some(),
        crossed_at_s,
        head_advance: physics.pose(0).position[0] - start_head,
        speed: (centre_x(&physics) - start_centre) / seconds,
        deepest_in_wall,
    }
}
