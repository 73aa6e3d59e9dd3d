//! `cargo bench -p snakeswarm-sim`: the cost of one control step of the default
//! corridor trial with the swarm controller, on one thread.
//!
//! Plain timing rather than a statistics framework, to keep the build light; the
//! figure is the median of several batches after a warm-up, so a busy moment of
//! the machine does not decide it.

use std::sync::Arc;
use std::time::Instant;

use snakeswarm_sim::{Scenario, World};

fn main() {
    let scenario = Arc::new(Scenario::corridor());
    let mut world = World::new(scenario.clone(), 1);
    // Warm up past the start, when robots are still spreading out.
    world.run_until(20.0, |_| {});
    let batch = 500;
    let mut per_step_us: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..batch {
                world.step();
            }
            t.elapsed().as_secs_f64() / batch as f64 * 1e6
        })
        .collect();
    per_step_us.sort_by(f64::total_cmp);
    let median = per_step_us[per_step_us.len() / 2];
    let dt_us = scenario.physics.control_step * 1e6;
    println!(
        "world step (corridor, {} robots, swarm): median {median:.1} µs per {:.0} ms control step \
         (min {:.1}, max {:.1}) = {:.0}x real time",
        scenario.start.robots,
        dt_us / 1e3,
        per_step_us[0],
        per_step_us[per_step_us.len() - 1],
        dt_us / median
    );
}
