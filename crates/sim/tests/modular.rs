//! The modular robot in physics: a single robot cannot climb a low wall, and the
//! `assemble` controller builds a Snakebot of the whole swarm that climbs both low
//! walls and is stopped by the high ones, and a climbing chain keeps its shells out of
//! the wall it climbs.

mod common;

use std::sync::Arc;

use snakeswarm_sim::Scenario;
use snakeswarm_sim::arena::{Arena, BoxKind};
use snakeswarm_sim::climb::climb;
use snakeswarm_sim::engine::{Engine, Rapier3d};
use snakeswarm_sim::scenario::ControllerKind;

#[test]
fn a_single_robot_driven_at_the_low_wall_never_crosses_it() {
    let low = common::first_low_wall(&Scenario::corridor());
    let (s, arena) = common::floor(low.x + 2.0, 1.0, vec![low.clone()]);
    for (y, heading) in [(0.5, 0.0), (0.3, 0.3), (0.7, -0.3), (0.5, 0.6), (0.2, 0.0)] {
        let mut p = Rapier3d::new(&s, &arena, &[(low.x - 0.4, y, heading)]);
        p.set_wheel_speeds(0, s.robot.max_speed, s.robot.max_speed);
        let mut max_x: f64 = 0.0;
        for _ in 0..(30.0 / s.physics.control_step) as usize {
            p.step();
            max_x = max_x.max(p.pose(0).position[0]);
        }
        assert!(
            max_x < low.x - low.thickness / 2.0,
            "from y {y}, heading {heading}: reached x = {max_x}"
        );
        assert!(
            max_x > low.x - low.thickness / 2.0 - 0.06,
            "it did drive into the wall: x = {max_x}"
        );
    }
}

#[test]
fn a_snakebot_swinging_its_modules_over_a_low_wall_never_sinks_one_into_it() {
    // Climbing, the gait swings each module down onto the wall's edge at up to
    // ~0.8 m/s. Without soft CCD rapier found that contact a step late, with the
    // shell already 10 mm inside (docs/checks.md); a shell held against a wall by the
    // chain presses in 3 mm or so.
    let corridor = Scenario::corridor();
    let height = common::first_low_wall(&corridor).height;
    for seed in 1..=5 {
        let o = climb(&corridor, 9, height, seed, 30.0);
        assert!(o.crossed, "seed {seed}: the chain of 9 did not get over");
        assert!(
            o.deepest_in_wall < 0.005,
            "seed {seed}: a shell went {:.1} mm into the wall",
            o.deepest_in_wall * 1000.0
        );
    }
}

/// The one-body robot's wheels (`wheels = "contact"`) cannot turn on their shell,
/// so a braked one held the floor harder than a braked wheel body, whose motor
/// gives: its chains of 9 crossed 6 cm walls that three-body chains of 15 cannot.
/// Its calibrated wheel friction keeps the three-body robot's limits: 9 modules
/// climb the corridor's low walls and not 6 cm.
#[test]
fn the_one_body_robots_chains_climb_what_three_body_chains_climb() {
    let mut contact = Scenario::corridor();
    contact.physics.wheels = snakeswarm_sim::scenario::WheelModel::Contact;
    let height = common::first_low_wall(&contact).height;
    for seed in 1..=3 {
        assert!(
            climb(&contact, 9, height, seed, 60.0).crossed,
            "seed {seed}: 9 modules did not climb {height} m"
        );
        assert!(
            !climb(&contact, 9, 0.06, seed, 60.0).crossed,
            "seed {seed}: 9 modules climbed 6 cm"
        );
    }
}

#[test]
fn the_assembled_snakebot_climbs_both_low_walls_and_stops_at_the_high_walls() {
    let scenario = Arc::new(Scenario::corridor());
    let worlds = common::trials(&scenario, ControllerKind::Assemble, &[1, 2, 3, 4, 5], 750.0);
    let outcomes: Vec<_> = worlds
        .iter()
        .map(|w| (w.outcome(), w.metrics().reached_x.clone()))
        .collect();
    let arena = Arena::new(&scenario);
    let last_low = arena
        .obstacles()
        .iter()
        .rfind(|w| w.kind == BoxKind::Low)
        .unwrap()
        .x_max;
    let first_high = arena
        .obstacles()
        .iter()
        .find(|w| w.kind == BoxKind::High)
        .unwrap()
        .x_min;
    let mut whole = 0;
    for (o, reached) in &outcomes {
        assert_eq!(
            o.robots_escaped, 0,
            "seed {}: a robot left the arena",
            o.seed
        );
        assert_eq!(
            o.robots_cleared, 0,
            "seed {}: a Snakebot passed the high walls",
            o.seed
        );
        if o.max_snakebot_size == 15 && reached.iter().all(|&x| x > last_low) {
            whole += 1;
            assert!(
                o.max_x > first_high - 0.3,
                "seed {}: the Snakebot stopped at x = {}, short of the high walls",
                o.seed,
                o.max_x
            );
        }
    }
    // The chain is physical: now and then the last docker wedges itself between
    // the chain and a wall and the tail never starts (1 seed in 6 when measured).
    let summary: Vec<_> = outcomes
        .iter()
        .map(|(o, _)| (o.seed, o.max_snakebot_size, o.max_x))
        .collect();
    assert!(
        whole >= 4,
        "only {whole} of 5 seeds carried all 15 robots over both low walls: {summary:?}"
    );
}
