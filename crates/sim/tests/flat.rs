//! The flat engine: its contacts hold, its docks are rigid, its calibration file
//! round-trips, and the shipped table still says what 3D does.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

use snakeswarm_sim::World;
use snakeswarm_sim::calibration::wheel_response;
use snakeswarm_sim::climb::climb;
use snakeswarm_sim::engine::{Engine, Flat, FlatCalibration, Rapier3d};
use snakeswarm_sim::scenario::{ControllerKind, EngineKind, Scenario, WallKind, WallSpec};

/// A crowd of 40 discs in a 1 m x 0.6 m box with a low and a high wall, driven
/// at random (new wheel speeds every second) for 60 s: no two discs ever overlap
/// by more than 1 mm, and none ever gets into a wall.
#[test]
fn flat_contacts_keep_discs_apart_and_out_of_walls() {
    let walls = vec![
        WallSpec {
            kind: WallKind::Low,
            x: 0.5,
            thickness: 0.05,
            height: 0.04,
            span: Some([0.0, 0.3]),
            gaps: vec![],
            gap_height: None,
        },
        WallSpec {
            kind: WallKind::High,
            x: 0.75,
            thickness: 0.05,
            height: 0.3,
            span: Some([0.3, 0.6]),
            gaps: vec![],
            gap_height: None,
        },
    ];
    let (s, arena) = common::floor(1.0, 0.6, walls);
    let r = s.robot.diameter / 2.0;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut starts = Vec::new();
    for k in 0..40 {
        // A grid west of the low wall and a denser one east of the high one.
        let (x, y) = if k < 24 {
            (0.06 + (k % 6) as f64 * 0.075, 0.05 + (k / 6) as f64 * 0.14)
        } else {
            (
                0.84 + (k % 2) as f64 * 0.08,
                0.05 + ((k - 24) / 2) as f64 * 0.072,
            )
        };
        starts.push((x, y, rng.random_range(-3.1..3.1)));
    }
    let mut flat = Flat::new(&s, &arena, &starts, FlatCalibration::built_in());
    let max = s.robot.max_speed;
    let n = starts.len();
    for step in 0..(60.0 / s.physics.control_step) as usize {
        if step % 31 == 0 {
            for i in 0..n {
                flat.set_wheel_speeds(i, rng.random_range(-max..max), rng.random_range(-max..max));
            }
        }
        flat.step();
        for i in 0..n {
            let a = flat.pose(i).position;
            for j in i + 1..n {
                let d = common::distance(a, flat.pose(j).position);
                assert!(
                    d >= 2.0 * r - 1e-3,
                    "step {step}: discs {i} and {j} {d:.4} m apart"
                );
            }
            for w in &arena.walls {
                let px = a[0].clamp(w.x_min, w.x_max);
                let py = a[1].clamp(w.y_min, w.y_max);
                let d = (a[0] - px).hypot(a[1] - py);
                assert!(
                    d >= r - 1e-3,
                    "step {step}: disc {i} is {d:.4} m from a wall"
                );
            }
        }
    }
}

/// Drives each of the `n` discs with the Snakebot gait at time `t`, as module
/// `id` of a chain of `size` for `(id, size) = module(k)`.
fn crawl(
    flat: &mut Flat,
    s: &Scenario,
    t: f64,
    n: usize,
    module: impl Fn(usize) -> (usize, usize),
) {
    for k in 0..n {
        let (id, size) = module(k);
        let mut a = snakeswarm_sim::robot::Actuation::default();
        snakeswarm_sim::robot::Gait::new(s.snakebot.clone(), id, size, 0.0, 0.0).actuate(
            t,
            flat.pose(k).heading,
            &mut a,
        );
        flat.set_wheel_speeds(k, a.left, a.right);
        flat.set_pitch(k, a.pitch);
    }
}

/// A docked chain stays straight as it is driven into a wall at an angle, and a
/// chain too short to climb is held at a low wall while a long one gets over.
#[test]
fn flat_docks_are_rigid_and_low_walls_stop_short_chains() {
    let (mut s, arena) = common::floor(3.0, 1.0, vec![common::low_wall(1.5, 0.04)]);
    s.engine = EngineKind::Flat;
    for (n, heading, crosses) in [(5, 0.0_f64, false), (15, 0.0, true), (9, 0.4, true)] {
        let d = s.robot.diameter;
        let starts: Vec<_> = (0..n)
            .map(|k| {
                (
                    1.2 - k as f64 * d * heading.cos(),
                    0.5 - k as f64 * d * heading.sin(),
                    heading,
                )
            })
            .collect();
        let mut flat = Flat::new(&s, &arena, &starts, FlatCalibration::built_in());
        for k in 1..n {
            flat.dock(k, k - 1);
        }
        let dt = s.physics.control_step;
        for step in 0..(60.0 / dt) as usize {
            let t = step as f64 * dt;
            crawl(&mut flat, &s, t, n, |k| (k, n));
            flat.step();
            for k in 1..n {
                assert_eq!(flat.dock_yaw(k), Some(0.0));
                // In the floor plane: a module carried over a wall rides on its top.
                let ([x0, y0, _], [x1, y1, _]) = (flat.pose(k).position, flat.pose(k - 1).position);
                let gap = (x1 - x0).hypot(y1 - y0);
                assert!(
                    (gap - d).abs() < 1e-9,
                    "{n} modules: a dock stretched to {gap}"
                );
            }
        }
        let tail = (0..n)
            .map(|k| flat.pose(k).position[0])
            .fold(f64::INFINITY, f64::min);
        let past = tail > arena.walls.last().unwrap().x_max;
        assert_eq!(
            past, crosses,
            "{n} modules at {heading} rad: tail at x = {tail:.2}"
        );
    }
}

/// With `physics.flat_noise`, how long a Snakebot takes to get over a low wall
/// varies from trial to trial, the same for the same seed; without it, every
/// trial takes the calibrated time.
#[test]
fn flat_noise_varies_a_climb_by_the_seed() {
    let (mut s, arena) = common::floor(3.0, 1.0, vec![common::low_wall(1.5, 0.05)]);
    s.engine = EngineKind::Flat;
    let (n, d, dt) = (15, s.robot.diameter, s.physics.control_step);
    let over = |noise: Option<u64>| -> f64 {
        let starts: Vec<_> = (0..n).map(|k| (1.4 - k as f64 * d, 0.5, 0.0)).collect();
        let flat = Flat::new(&s, &arena, &starts, FlatCalibration::built_in());
        let mut flat = match noise {
            Some(seed) => flat.with_noise(0.5, seed),
            None => flat,
        };
        for k in 1..n {
            flat.dock(k, k - 1);
        }
        let wall = arena.walls.last().unwrap().x_max;
        for step in 0..(60.0 / dt) as usize {
            crawl(&mut flat, &s, step as f64 * dt, n, |k| (k, n));
            flat.step();
            if (0..n).all(|k| flat.pose(k).position[0] > wall) {
                return step as f64 * dt;
            }
        }
        panic!("15 modules never got over a 5 cm wall (noise seed {noise:?})");
    };
    let exact = over(None);
    let noisy: Vec<f64> = (1..=6).map(|seed| over(Some(seed))).collect();
    assert_eq!(over(Some(3)), noisy[2], "the same seed climbed differently");
    let (lo, hi) = noisy.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &t| {
        (lo.min(t), hi.max(t))
    });
    assert!(
        hi - lo > 1.0,
        "six seeds all got over within {:.2} s of each other: {noisy:?}",
        hi - lo
    );
    assert!(
        lo < exact && exact < hi,
        "the calibrated climb ({exact:.2} s) is not among the noisy ones: {noisy:?}"
    );
}

/// A lintel over a high wall's gap lets a lone disc drive under it and stops a
/// crawling chain lined up with the same gap, from three lines across it; a chain
/// that docked under it is not carried through the wall.
#[test]
fn a_lintel_lets_a_lone_robot_under_and_stops_a_chain() {
    let wall = WallSpec {
        kind: WallKind::High,
        x: 1.5,
        thickness: 0.1,
        height: 0.3,
        span: None,
        gaps: vec![[0.4, 0.6]],
        gap_height: Some(0.1),
    };
    let [west, east] = [-1.0, 1.0].map(|side| wall.x + side * wall.thickness / 2.0);
    let (mut s, arena) = common::floor(3.0, 1.0, vec![wall]);
    s.engine = EngineKind::Flat;
    let dt = s.physics.control_step;
    let d = s.robot.diameter;
    for y in [0.47, 0.5, 0.53] {
        let mut lone = Flat::new(&s, &arena, &[(1.2, y, 0.0)], FlatCalibration::built_in());
        for _ in 0..(10.0 / dt) as usize {
            lone.set_wheel_speeds(0, s.robot.max_speed, s.robot.max_speed);
            lone.step();
        }
        let x = lone.pose(0).position[0];
        assert!(
            x > east + d,
            "a lone robot from y = {y} stopped at x = {x:.3}"
        );

        let n = 9;
        let starts: Vec<_> = (0..n).map(|k| (1.3 - k as f64 * d, y, 0.0)).collect();
        let mut chain = Flat::new(&s, &arena, &starts, FlatCalibration::built_in());
        for k in 1..n {
            chain.dock(k, k - 1);
        }
        for step in 0..(30.0 / dt) as usize {
            crawl(&mut chain, &s, step as f64 * dt, n, |k| (k, n));
            chain.step();
        }
        let head = chain.pose(0).position[0];
        assert!(
            head < west,
            "a chain from y = {y} got its head to x = {head:.3}, under the lintel"
        );
        assert!(
            head > west - d,
            "the chain never reached the wall (x = {head:.3})"
        );
    }

    // A robot waiting under the lintel and the one that docks to it stay where they
    // are: the lintel does not carry them out through its far face.
    let mut docked = Flat::new(
        &s,
        &arena,
        &[(1.52, 0.5, 0.0), (1.52 - d, 0.5, 0.0)],
        FlatCalibration::built_in(),
    );
    docked.dock(1, 0);
    for _ in 0..(1.0 / dt) as usize {
        docked.step();
    }
    let x = docked.pose(0).position[0];
    assert!(
        x < east,
        "the robot under the lintel was moved to x = {x:.3}"
    );
}

#[test]
fn the_flat_calibration_survives_a_write_and_a_read() {
    let table = FlatCalibration::built_in();
    let again = FlatCalibration::from_toml_str(&table.to_toml(), "written").unwrap();
    assert_eq!(again, table);
    let bad = FlatCalibration::from_toml_str(
        "wheel_lag_s = 0.3\nforward_scale = 1.0\nturn_scale = 1.0\nencoder_scale = 1.0\nencoder_lead_s = 0.0\nspeed = [[3, -1.0]]\nclimb = []\n",
        "bad.toml",
    );
    let message = bad.unwrap_err().to_string();
    assert!(
        message.contains("bad.toml") && message.contains("speed[0]"),
        "{message}"
    );
}

/// The shipped table against a short fresh 3D measurement of the cells the
/// corridor uses, over three seeds: a lone robot's wheel response, a 9- and a
/// 15-module chain's median speed on flat floor, and whether most of them cross
/// the 4 cm wall.
#[test]
fn the_shipped_flat_table_matches_a_fresh_3d_measurement() {
    let s = Scenario::corridor();
    let table = FlatCalibration::built_in();
    let wheels = wheel_response(&s);
    for (what, fresh, shipped, within) in [
        ("wheel_lag_s", wheels.lag_s, table.wheel_lag_s, 0.02),
        (
            "forward_scale",
            wheels.forward_scale,
            table.forward_scale,
            0.01,
        ),
        ("turn_scale", wheels.turn_scale, table.turn_scale, 0.01),
        (
            "encoder_scale",
            wheels.encoder_scale,
            table.encoder_scale,
            0.001,
        ),
        (
            "encoder_lead_s",
            wheels.encoder_lead_s,
            table.encoder_lead_s,
            0.005,
        ),
    ] {
        assert!(
            (fresh - shipped).abs() <= within,
            "{what}: {fresh} measured in 3D, {shipped} in the table"
        );
    }
    let height = common::first_low_wall(&s).height;
    let seeds = [1, 2, 3];
    for n in [9, 15] {
        let mut speeds: Vec<f64> = seeds
            .iter()
            .map(|&k| climb(&s, n, 0.0, k, 30.0).speed)
            .collect();
        speeds.sort_by(f64::total_cmp);
        let (speed, shipped) = (speeds[1], table.speed(n));
        assert!(
            (speed - shipped).abs() <= 0.2 * shipped,
            "{n} modules crawl at a median {speed:.3} m/s, the table says {shipped:.3}"
        );
        let crossed = seeds
            .iter()
            .filter(|&&k| climb(&s, n, height, k, 90.0).crossed)
            .count();
        assert_eq!(
            2 * crossed > seeds.len(),
            table.hold(n, height).is_some(),
            "{n} modules at {height} m: {crossed} of 3 seeds crossed in 3D, against the table"
        );
    }
}

/// A chain split on top of a low wall goes on only with a part long enough to
/// climb: a 15-module chain is cut after its tenth module once its head is over
/// the wall, and the 5 modules behind never get past it while the 10 in front do.
#[test]
fn a_chain_split_on_a_low_wall_leaves_the_short_part_behind() {
    let (mut s, arena) = common::floor(4.0, 1.0, vec![common::low_wall(1.5, 0.04)]);
    s.engine = EngineKind::Flat;
    let wall = *arena.walls.last().unwrap();
    let (n, cut) = (15, 10);
    let d = s.robot.diameter;
    let starts: Vec<_> = (0..n).map(|k| (1.4 - k as f64 * d, 0.5, 0.0)).collect();
    let mut flat = Flat::new(&s, &arena, &starts, FlatCalibration::built_in());
    for k in 1..n {
        flat.dock(k, k - 1);
    }
    let dt = s.physics.control_step;
    let mut split = false;
    for step in 0..(90.0 / dt) as usize {
        let t = step as f64 * dt;
        if !split && flat.pose(0).position[0] > wall.x_max + d / 2.0 {
            flat.set_front_connector(cut, false);
            split = true;
        }
        // Each part runs the gait as a chain of its own once cut.
        crawl(&mut flat, &s, t, n, |k| match (split, k < cut) {
            (false, _) => (k, n),
            (true, true) => (k, cut),
            (true, false) => (k - cut, n - cut),
        });
        flat.step();
    }
    assert!(split, "the head reached the far side of the wall");
    let x = |k: usize| flat.pose(k).position[0];
    for k in 0..cut {
        assert!(
            x(k) > wall.x_max,
            "module {k} of the front part should have crossed: x = {:.2}",
            x(k)
        );
    }
    for k in cut..n {
        assert!(
            x(k) < wall.x_min,
            "module {k} of the short part should have stayed west: x = {:.2}",
            x(k)
        );
    }
}

/// A lone robot's forward speed (m/s) and turn rate (rad/s) over 9.6 s of wheel
/// speeds `(left, right)`, after 1 s of settling and 2 s of speeding up.
fn drive_response(engine: &mut impl Engine, dt: f64, (left, right): (f64, f64)) -> (f64, f64) {
    for step in 0..90 {
        if step >= 30 {
            engine.set_wheel_speeds(0, left, right);
        }
        engine.step();
    }
    let (mut forward, mut turned) = (0.0, 0.0);
    let mut last = engine.pose(0);
    let steps = 300;
    for _ in 0..steps {
        engine.set_wheel_speeds(0, left, right);
        engine.step();
        let now = engine.pose(0);
        let (dx, dy) = (
            now.position[0] - last.position[0],
            now.position[1] - last.position[1],
        );
        forward += dx * last.heading.cos() + dy * last.heading.sin();
        turned += snakeswarm_sim::robot::wrap_angle(now.heading - last.heading);
        last = now;
    }
    let t = steps as f64 * dt;
    (forward / t, turned / t)
}

/// The flat engine moves a free robot by the kinematics of its wheels; 3D's
/// wheels slip a little in tight turns. From straight runs to turns on the spot,
/// at full and half speed, the two agree within 12% in speed and turn rate, so
/// the free robots' motion is not where the engines' docking times part.
#[test]
fn a_lone_robot_drives_alike_in_both_engines() {
    let (s, arena) = common::floor(8.0, 8.0, vec![]);
    let (dt, top, track) = (
        s.physics.control_step,
        s.robot.max_speed,
        s.robot.wheel_track,
    );
    for speed in [top, top / 2.0] {
        for ratio in [1.0, 0.5, 0.0, -0.5, -1.0] {
            let wheels = (speed * ratio, speed);
            let start = [(4.0, 4.0, 0.0)];
            let (v3, w3) = drive_response(&mut Rapier3d::new(&s, &arena, &start), dt, wheels);
            let mut flat = Flat::new(&s, &arena, &start, FlatCalibration::built_in());
            let (vf, wf) = drive_response(&mut flat, dt, wheels);
            let (v, w) = ((wheels.0 + wheels.1) / 2.0, (wheels.1 - wheels.0) / track);
            for (what, three_d, flat, kinematic) in [("speed", v3, vf, v), ("turn rate", w3, wf, w)]
            {
                let scale = kinematic.abs().max(0.01);
                assert!(
                    (three_d - flat).abs() < 0.12 * scale,
                    "wheels {wheels:?}: {what} {three_d:.4} in 3D, {flat:.4} flat"
                );
            }
        }
    }
}

/// From rest, a lone robot speeds up and counts its wheels' turns alike in both
/// engines: the distance it covers in its first 0.32 s and 1 s of full speed
/// ahead, and the heading it turns through in as long on the spot, agree within
/// 15% (3D's first steps lag a little more than a first-order lag does), and
/// what its encoders read over the distance it covered within 0.3%.
#[test]
fn a_lone_robot_speeds_up_and_reads_its_encoders_alike_in_both_engines() {
    let (s, arena) = common::floor(8.0, 8.0, vec![]);
    let (dt, v) = (s.physics.control_step, s.robot.max_speed);
    let start = [(4.0, 4.0, 0.0)];
    // Distance (or turn) after 10 and 31 steps of `wheels`, and encoder distance
    // over distance.
    let from_rest = |engine: &mut dyn Engine, (left, right): (f64, f64)| {
        for _ in 0..30 {
            engine.step();
        }
        let p0 = engine.pose(0);
        let (mut encoders, mut at) = (0.0, Vec::new());
        for step in 1..=31 {
            engine.set_wheel_speeds(0, left, right);
            engine.step();
            let (l, r) = engine.wheel_speeds(0);
            encoders += (l + r) / 2.0 * dt;
            let p = engine.pose(0);
            if step == 10 || step == 31 {
                let moved = if left == right {
                    p.position[0] - p0.position[0]
                } else {
                    snakeswarm_sim::robot::wrap_angle(p.heading - p0.heading)
                };
                at.push(moved);
            }
        }
        let moved = engine.pose(0).position[0] - p0.position[0];
        (at, encoders / moved)
    };
    for wheels in [(v, v), (-v, v)] {
        let (three_d, scale_3d) = from_rest(&mut Rapier3d::new(&s, &arena, &start), wheels);
        let mut flat = Flat::new(&s, &arena, &start, FlatCalibration::built_in());
        let (flat, scale_flat) = from_rest(&mut flat, wheels);
        for (k, (a, b)) in three_d.iter().zip(&flat).enumerate() {
            assert!(
                (a - b).abs() <= 0.15 * a.abs(),
                "wheels {wheels:?}, sample {k}: {a:.4} in 3D, {b:.4} flat"
            );
        }
        if wheels.0 == wheels.1 {
            assert!(
                (scale_3d - scale_flat).abs() <= 0.003,
                "encoders over distance: {scale_3d:.4} in 3D, {scale_flat:.4} flat"
            );
        }
    }
}

/// A robot started in the start area's north-west corner, its IR rays on both
/// walls, swarms out of it within 10 s in both engines, over 6 seeds (headings).
/// A flat engine whose wheels answered at once turned it to and fro on the spot
/// between the two walls for as long as it swarmed.
#[test]
fn a_robot_swarms_out_of_a_corner_in_both_engines() {
    for engine in [EngineKind::ThreeD, EngineKind::Flat] {
        let mut s = Scenario::corridor();
        s.engine = engine;
        s.start.robots = 1;
        let width = s.arena.width;
        s.start.x = [0.0, 0.15];
        s.start.y = [width - 0.1, width];
        let s = Arc::new(s);
        for seed in 1..=6 {
            let mut world = World::with_controller(s.clone(), seed, ControllerKind::Swarm);
            let [x0, y0, _] = world.robots()[0].pose.position;
            world.run_until(10.0, |_| {});
            let [x, y, _] = world.robots()[0].pose.position;
            let moved = (x - x0).hypot(y - y0);
            assert!(
                moved > 0.1,
                "{engine}, seed {seed}: {moved:.3} m from ({x0:.3}, {y0:.3}) after 10 s"
            );
        }
    }
}
