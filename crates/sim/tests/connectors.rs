//! The magnetic connectors in physics: what docks, what does not, and how firmly.

mod common;

use snakeswarm_sim::engine::{Connector, Engine, Rapier3d};
use snakeswarm_sim::robot::pitch_target;

use common::{distance, floor, run};

/// Robot 0 faces `heading_a` at (2, 1); robot 1 stands `gap` metres behind 0's
/// rear connector, facing `heading_b`.
fn pair(gap: f64, heading_a: f64, heading_b: f64) -> (snakeswarm_sim::Scenario, Rapier3d) {
    let (s, arena) = floor(4.0, 2.0, vec![]);
    let d = s.robot.diameter + gap;
    let (dx, dy) = (heading_a.cos() * d, heading_a.sin() * d);
    let p = Rapier3d::new(
        &s,
        &arena,
        &[(2.0, 1.0, heading_a), (2.0 - dx, 1.0 - dy, heading_b)],
    );
    (s, p)
}

#[test]
fn a_front_connector_catches_only_a_close_aligned_rear_and_only_when_on() {
    // Close and aligned: caught when switched on, not before.
    let (s, mut p) = pair(0.004, 0.0, 0.0);
    run(&mut p, &s, 0.1);
    assert_eq!(p.set_front_connector(1, false), None);
    assert_eq!(
        p.front_partner(1),
        None,
        "an electromagnet that is off holds nothing"
    );
    assert_eq!(p.set_front_connector(1, true), Some(0));
    assert_eq!((p.front_partner(1), p.rear_partner(0)), (Some(0), Some(1)));
    // Front to rear only: robot 0's front faces away from robot 1.
    assert_eq!(p.set_front_connector(0, true), None);

    // Too far apart.
    let (s, mut p) = pair(0.03, 0.0, 0.0);
    run(&mut p, &s, 0.1);
    assert_eq!(p.set_front_connector(1, true), None);

    // Close, but facing 60 degrees apart.
    let (s, mut p) = pair(0.004, 0.0, 1.05);
    run(&mut p, &s, 0.1);
    assert_eq!(p.set_front_connector(1, true), None);

    // Nose to nose: two front connectors do not join.
    let (s, arena) = floor(4.0, 2.0, vec![]);
    let d = s.robot.diameter + 0.004;
    let mut p = Rapier3d::new(
        &s,
        &arena,
        &[(2.0, 1.0, std::f64::consts::PI), (2.0 - d, 1.0, 0.0)],
    );
    run(&mut p, &s, 0.1);
    assert_eq!(p.set_front_connector(1, true), None);
    assert_eq!(p.set_front_connector(0, true), None);
}

#[test]
fn switching_the_connector_off_separates_the_pair() {
    let (s, mut p) = pair(0.004, 0.0, 0.0);
    run(&mut p, &s, 0.1);
    assert_eq!(p.set_front_connector(1, true), Some(0));
    // Docked, the rear robot backing away drags the front one with it.
    p.set_wheel_speeds(1, -0.05, -0.05);
    run(&mut p, &s, 2.0);
    let held = distance(
        p.connector(1, Connector::Front),
        p.connector(0, Connector::Rear),
    );
    assert!(held < 0.005, "docked connectors {held} m apart");
    p.set_front_connector(1, false);
    assert_eq!((p.front_partner(1), p.rear_partner(0)), (None, None));
    run(&mut p, &s, 2.0);
    let apart = distance(
        p.connector(1, Connector::Front),
        p.connector(0, Connector::Rear),
    );
    assert!(apart > 0.05, "released, the robots part: {apart} m");
}

#[test]
fn a_joined_pair_stays_within_five_millimetres_of_its_anchor_under_the_gait() {
    for (heading, seed_offset) in [(0.0, 0.0), (0.8, 0.7), (-2.0, 1.9)] {
        let (s, mut p) = pair(0.002, heading, heading);
        run(&mut p, &s, 0.1);
        assert_eq!(p.set_front_connector(1, true), Some(0));
        let mut worst: f64 = 0.0;
        for step in 0..(20.0 / s.physics.control_step) as usize {
            let t = step as f64 * s.physics.control_step + seed_offset;
            p.set_pitch(1, pitch_target(&s.snakebot, 1, 2, t));
            p.step();
            if step > 10 {
                worst = worst.max(distance(
                    p.connector(1, Connector::Front),
                    p.connector(0, Connector::Rear),
                ));
            }
        }
        assert!(
            worst < 0.005,
            "heading {heading}: the joint opened by {worst} m"
        );
    }
}
