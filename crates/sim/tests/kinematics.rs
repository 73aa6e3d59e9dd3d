//! The differential drive and the IR rays, in physics.

use snakeswarm_sim::arena::Arena;
use snakeswarm_sim::calibration::wheel_response;
use snakeswarm_sim::engine::{Engine, Rapier3d};
use snakeswarm_sim::scenario::{Scenario, WallKind, WallSpec, WheelModel};

mod common;

fn open_floor(walls: Vec<WallSpec>) -> (Scenario, Arena) {
    common::floor(8.0, 8.0, walls)
}

fn settle(p: &mut Rapier3d, seconds: f64, s: &Scenario) {
    common::run(p, s, seconds)
}

/// The open floor once for each way of modelling the wheels, which must drive alike.
fn both_wheel_models() -> [(Scenario, Arena); 2] {
    [WheelModel::Bodies, WheelModel::Contact].map(|wheels| {
        let (mut s, arena) = open_floor(vec![]);
        s.physics.wheels = wheels;
        (s, arena)
    })
}

#[test]
fn equal_wheel_speeds_drive_straight() {
    for (s, arena) in both_wheel_models() {
        for heading in [0.0_f64, 0.7, -2.0] {
            let mut p = Rapier3d::new(&s, &arena, &[(4.0, 4.0, heading)]);
            settle(&mut p, 0.5, &s);
            let start = p.pose(0);
            p.set_wheel_speeds(0, s.robot.max_speed, s.robot.max_speed);
            settle(&mut p, 20.0, &s);
            let end = p.pose(0);
            let (dx, dy) = (
                end.position[0] - start.position[0],
                end.position[1] - start.position[1],
            );
            let dist = dx.hypot(dy);
            let drift_deg = (dy.atan2(dx) - heading).to_degrees().abs();
            let turn_deg = (end.heading - start.heading).to_degrees().abs();
            assert!(dist > 0.8 * s.robot.max_speed * 20.0, "moved only {dist} m");
            assert!(
                drift_deg / dist < 1.0 && turn_deg / dist < 1.0,
                "drifts {drift_deg} deg over {dist} m"
            );
            assert!(end.tilt < 0.3, "stays upright");
        }
    }
}

#[test]
fn opposite_wheel_speeds_turn_on_the_spot() {
    for (s, arena) in both_wheel_models() {
        let dt = s.physics.control_step;
        let mut p = Rapier3d::new(&s, &arena, &[(4.0, 4.0, 0.0)]);
        settle(&mut p, 0.5, &s);
        let start = p.pose(0);
        let v = s.robot.max_speed;
        p.set_wheel_speeds(0, -v, v);
        let mut turned = 0.0;
        let mut last = start.heading;
        for _ in 0..(5.0 / dt) as usize {
            p.step();
            let h = p.pose(0).heading;
            turned += snakeswarm_sim::robot::wrap_angle(h - last);
            last = h;
        }
        let end = p.pose(0);
        let moved =
            (end.position[0] - start.position[0]).hypot(end.position[1] - start.position[1]);
        let expected = 2.0 * v / s.robot.wheel_track * 5.0;
        assert!(
            turned > 0.5 * expected,
            "left wheel back, right forward turns counter-clockwise"
        );
        assert!(moved < 0.02, "the centre stays put: moved {moved} m");
    }
}

#[test]
fn ir_rays_report_the_distance_to_a_wall() {
    let wall_x = 3.0;
    let wall = WallSpec {
        kind: WallKind::High,
        x: wall_x,
        thickness: 0.1,
        height: 0.3,
        span: None,
        gaps: vec![],
        gap_height: None,
    };
    let (s, arena) = open_floor(vec![wall]);
    let r = s.robot.diameter / 2.0;
    let face = wall_x - 0.05;
    for gap in [0.01, 0.03, 0.05] {
        let mut p = Rapier3d::new(&s, &arena, &[(face - r - gap, 4.0, 0.0)]);
        settle(&mut p, 0.3, &s);
        let pose = p.pose(0);
        let gap_now = face - r - pose.position[0];
        let mut ir = vec![None; s.robot.ir_angles_deg.len()];
        p.ir(0, &mut ir);
        for (d, angle) in ir.iter().zip(&s.robot.ir_angles_deg) {
            // A level ray from the shell's surface at `angle` meets the wall plane here.
            let a = (angle.to_radians() + pose.heading).cos();
            let expected = (face - pose.position[0]) / a - r;
            if expected > s.robot.ir_range {
                assert_eq!(*d, None, "ray at {angle} deg sees beyond its range");
                continue;
            }
            let d = d.expect("a wall within range is seen");
            assert!(
                (d - expected).abs() < 0.002,
                "ray at {angle} deg read {d}, expected {expected}"
            );
        }
        assert!(gap_now > 0.0, "the robot does not touch the wall");
    }
    // Out of range: nothing seen.
    let mut p = Rapier3d::new(&s, &arena, &[(face - r - 0.2, 4.0, 0.0)]);
    settle(&mut p, 0.1, &s);
    let mut ir = vec![None; s.robot.ir_angles_deg.len()];
    p.ir(0, &mut ir);
    assert!(ir.iter().all(Option::is_none), "{ir:?}");
}

/// The one-body robot's motors are calibrated (`physics.contact_*`) so that it
/// answers a wheel command as the three-body robot does: the lag with which its
/// speed settles, and the shares of the commanded speed and turn it settles to.
/// Uncalibrated, its lag was a seventh of the other's and it turned a tenth faster.
#[test]
fn the_one_body_robot_answers_its_wheels_as_the_three_body_robot_does() {
    let bodies = Scenario::corridor();
    let mut contact = bodies.clone();
    contact.physics.wheels = WheelModel::Contact;
    let (b, c) = (wheel_response(&bodies), wheel_response(&contact));
    assert!(
        (c.lag_s / b.lag_s - 1.0).abs() < 0.15,
        "lag {} s against {} s",
        c.lag_s,
        b.lag_s
    );
    assert!(
        (c.forward_scale - b.forward_scale).abs() < 0.03,
        "speed x{} against x{}",
        c.forward_scale,
        b.forward_scale
    );
    assert!(
        (c.turn_scale - b.turn_scale).abs() < 0.03,
        "turn x{} against x{}",
        c.turn_scale,
        b.turn_scale
    );
}
