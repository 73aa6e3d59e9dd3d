//! The flat engine's contacts, purpose-built, against rapier2d doing the same
//! job: N discs in the open arena `bench --robots N` uses, each driven at random
//! wheel speeds (new ones every second, the same stream for both), for a few
//! simulated seconds. Prints the cost of a step and the deepest overlap left.
//!
//! Both move free discs by differential-drive kinematics: rapier2d's bodies get
//! the velocities the wheels imply each step and its solver pushes them apart; the
//! flat engine moves them and then sweeps the overlaps out.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier2d::prelude::*;
use snakeswarm_sim::Scenario;
use snakeswarm_sim::arena::Arena;
use snakeswarm_sim::engine::{Engine, Flat, FlatCalibration};

fn starts(s: &Scenario, rng: &mut ChaCha8Rng) -> Vec<(f64, f64, f64)> {
    let st = &s.start;
    let per_row = ((st.x[1] - st.x[0]) / st.spacing).floor() as usize;
    (0..st.robots)
        .map(|k| {
            let x = st.x[0] + st.spacing * (0.5 + (k % per_row) as f64);
            let y = st.y[0] + st.spacing * (0.5 + (k / per_row) as f64);
            (x, y, rng.random_range(-3.1..3.1))
        })
        .collect()
}

fn wheels(n: usize, max: f64, rng: &mut ChaCha8Rng) -> Vec<(f64, f64)> {
    (0..n)
        .map(|_| (rng.random_range(-max..max), rng.random_range(-max..max)))
        .collect()
}

fn deepest(positions: &[(f64, f64)], r: f64) -> f64 {
    // Neighbours only: sort by x and look ahead while within a diameter.
    let mut p = positions.to_vec();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut worst = 0.0_f64;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            if p[j].0 - p[i].0 > 2.0 * r {
                break;
            }
            let d = (p[j].0 - p[i].0).hypot(p[j].1 - p[i].1);
            worst = worst.max(2.0 * r - d);
        }
    }
    worst
}

fn main() {
    let base = Scenario::corridor();
    for n in [15, 1000, 10000] {
        let s = base.open_arena(n);
        let arena = Arena::new(&s);
        let r = s.robot.diameter / 2.0;
        let track = s.robot.wheel_track;
        let dt = s.physics.control_step;
        let seconds = if n > 1000 { 4.0 } else { 20.0 };
        let steps = (seconds / dt) as usize;
        let per_second = (1.0 / dt).round() as usize;

        // The flat engine.
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let st = starts(&s, &mut rng);
        let mut flat = Flat::new(&s, &arena, &st, FlatCalibration::built_in());
        let mut worst_flat = 0.0_f64;
        let t = Instant::now();
        let mut w = Vec::new();
        for step in 0..steps {
            if step % per_second == 0 {
                w = wheels(n, s.robot.max_speed, &mut rng);
            }
            for (i, (l, rr)) in w.iter().enumerate() {
                flat.set_wheel_speeds(i, *l, *rr);
            }
            flat.step();
            if step % per_second == 0 {
                let p: Vec<_> = (0..n)
                    .map(|i| (flat.pose(i).position[0], flat.pose(i).position[1]))
                    .collect();
                worst_flat = worst_flat.max(deepest(&p, r));
            }
        }
        let flat_us = t.elapsed().as_secs_f64() / steps as f64 * 1e6;

        // rapier2d.
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let st = starts(&s, &mut rng);
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = dt as f32;
        world.integration_parameters.length_unit = s.physics.length_unit as f32;
        let ground = world.insert_body(RigidBodyBuilder::fixed());
        for b in &arena.walls {
            let (hx, hy) = ((b.x_max - b.x_min) / 2.0, (b.y_max - b.y_min) / 2.0);
            let c = ColliderBuilder::cuboid(hx as f32, hy as f32)
                .translation(Vector::new((b.x_min + hx) as f32, (b.y_min + hy) as f32));
            world.insert_collider(c, Some(ground));
        }
        let bodies: Vec<_> = st
            .iter()
            .map(|&(x, y, h)| {
                let body = world.insert_body(
                    RigidBodyBuilder::dynamic()
                        .translation(Vector::new(x as f32, y as f32))
                        .rotation(h as f32),
                );
                world.insert_collider(ColliderBuilder::ball(r as f32).mass(0.1), Some(body));
                body
            })
            .collect();
        let mut worst_rapier = 0.0_f64;
        let t = Instant::now();
        for step in 0..steps {
            if step % per_second == 0 {
                w = wheels(n, s.robot.max_speed, &mut rng);
            }
            for (body, (l, rr)) in bodies.iter().zip(&w) {
                let b = &mut world.bodies[*body];
                let heading = b.rotation().angle();
                let v = ((l + rr) / 2.0) as f32;
                b.set_linvel(Vector::new(v * heading.cos(), v * heading.sin()), true);
                b.set_angvel(((rr - l) / track) as f32, true);
            }
            world.step();
            if step % per_second == 0 {
                let p: Vec<_> = bodies
                    .iter()
                    .map(|b| {
                        let t = world.bodies[*b].translation();
                        (t.x as f64, t.y as f64)
                    })
                    .collect();
                worst_rapier = worst_rapier.max(deepest(&p, r));
            }
        }
        let rapier_us = t.elapsed().as_secs_f64() / steps as f64 * 1e6;
        println!(
            "{n:>6} discs: flat {flat_us:>9.1} µs/step (deepest overlap {:.2} mm), \
             rapier2d {rapier_us:>9.1} µs/step (deepest overlap {:.2} mm)",
            worst_flat * 1e3,
            worst_rapier * 1e3
        );
    }
}
