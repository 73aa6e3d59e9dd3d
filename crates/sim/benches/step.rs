//! `cargo bench -p snakeswarm-sim`: the cost of one control step of the default
//! corridor trial with the swarm controller, of a 15-module Snakebot crawling, and
//! of swarms at scale in an open arena sized for them (as `bench --robots N`), on
//! one thread.
//!
//! Plain timing rather than a statistics framework, to keep the build light; each
//! figure is the median of several batches after a warm-up, so a busy moment of
//! the machine does not decide it.

use std::sync::Arc;
use std::time::Instant;

use snakeswarm_sim::climb::climb;
use snakeswarm_sim::engine::EngineKind;
use snakeswarm_sim::scenario::ControllerKind;
use snakeswarm_sim::{Scenario, World};

/// Median of `batches` timings of `f`, in microseconds per call of `per`.
fn median_us(batches: usize, per: f64, mut f: impl FnMut()) -> (f64, f64, f64) {
    let mut us: Vec<f64> = (0..batches)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() / per * 1e6
        })
        .collect();
    us.sort_by(f64::total_cmp);
    (us[0], us[us.len() / 2], us[us.len() - 1])
}

fn report(what: &str, dt: f64, (min, median, max): (f64, f64, f64)) {
    let factor = dt * 1e6 / median;
    let digits = if factor < 10.0 { 2 } else { 0 };
    println!(
        "{what}: median {median:.1} µs per {:.0} ms control step (min {min:.1}, max {max:.1}) = {factor:.digits$}x real time",
        dt * 1e3,
    );
}

fn main() {
    let scenario = Arc::new(Scenario::corridor());
    let dt = scenario.physics.control_step;
    let mut world = World::with_controller(scenario.clone(), 1, ControllerKind::Swarm);
    // Warm up past the start, when robots are still spreading out.
    world.run_until(20.0, |_| {});
    let batch = 500;
    let swarm = median_us(15, batch as f64, || {
        for _ in 0..batch {
            world.step();
        }
    });
    report("swarm, 15 free robots", dt, swarm);

    let seconds = 20.0;
    let chain = median_us(5, seconds / dt, || {
        climb(&scenario, 15, 0.0, 1, seconds);
    });
    report("Snakebot, 15 docked modules crawling", dt, chain);

    for (engine, robots, batches, batch) in [
        (EngineKind::ThreeD, 1500, 3, 5),
        (EngineKind::Flat, 1000, 5, 50),
    ] {
        let mut s = scenario.open_arena(robots);
        s.engine = engine;
        s.controller = ControllerKind::Swarm;
        let mut world = World::new(Arc::new(s), 1);
        world.run_until(1.0, |_| {});
        let swarm = median_us(batches, batch as f64, || {
            for _ in 0..batch {
                world.step();
            }
        });
        report(
            &format!("swarm, {robots} robots, {} engine", engine.name()),
            dt,
            swarm,
        );
    }
}
