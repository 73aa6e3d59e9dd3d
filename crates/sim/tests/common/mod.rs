//! Helpers the physics tests share.
#![allow(dead_code)]

use snakeswarm_sim::arena::Arena;
use snakeswarm_sim::engine::{Engine, Rapier3d};
use snakeswarm_sim::scenario::{Scenario, WallKind, WallSpec};

/// The corridor's robots and physics on an open floor of `length` x `width`
/// metres with `walls` across it.
pub fn floor(length: f64, width: f64, walls: Vec<WallSpec>) -> (Scenario, Arena) {
    let mut s = Scenario::corridor();
    s.arena.length = length;
    s.arena.width = width;
    s.arena.walls = walls;
    s.start.x = [0.0, 0.2];
    s.start.y = [0.0, 0.2];
    s.start.robots = 1;
    s.validate().unwrap();
    let arena = Arena::new(&s);
    (s, arena)
}

/// The scenario's first low wall, west to east.
pub fn first_low_wall(s: &Scenario) -> WallSpec {
    s.arena
        .walls
        .iter()
        .find(|w| w.kind == WallKind::Low)
        .expect("the scenario has a low wall")
        .clone()
}

/// A low wall 5 cm thick across the whole floor at `x`, `height` metres tall.
pub fn low_wall(x: f64, height: f64) -> WallSpec {
    WallSpec {
        kind: WallKind::Low,
        x,
        thickness: 0.05,
        height,
        span: None,
        gaps: vec![],
        gap_height: None,
    }
}

/// Steps `p` for `seconds` of simulated time.
pub fn run(p: &mut Rapier3d, s: &Scenario, seconds: f64) {
    for _ in 0..(seconds / s.physics.control_step).round() as usize {
        p.step();
    }
}

/// Distance between two points.
pub fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Runs one trial of `seconds` per seed with every robot on `controller`, two
/// trials at a time (this machine has two cores), and returns the worlds in seed
/// order.
pub fn trials(
    scenario: &std::sync::Arc<Scenario>,
    controller: snakeswarm_sim::scenario::ControllerKind,
    seeds: &[u64],
    seconds: f64,
) -> Vec<snakeswarm_sim::World> {
    worlds(seeds, seconds, |seed| {
        snakeswarm_sim::World::with_controller(scenario.clone(), seed, controller)
    })
}

/// Runs the world `build` makes for each seed for `seconds`, two at a time, and
/// returns them in seed order.
pub fn worlds(
    seeds: &[u64],
    seconds: f64,
    build: impl Fn(u64) -> snakeswarm_sim::World + Sync,
) -> Vec<snakeswarm_sim::World> {
    let mut worlds = Vec::new();
    for pair in seeds.chunks(2) {
        std::thread::scope(|s| {
            let runs: Vec<_> = pair
                .iter()
                .map(|&seed| {
                    let build = &build;
                    s.spawn(move || {
                        let mut w = build(seed);
                        w.run_until(seconds, |_| {});
                        w
                    })
                })
                .collect();
            worlds.extend(runs.into_iter().map(|h| h.join().unwrap()));
        });
    }
    worlds
}
