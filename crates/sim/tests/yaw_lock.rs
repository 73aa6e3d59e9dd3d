//! The Snakebot's locked yaw (§3.2) in physics: a crawling chain stays straight
//! against walls, so it cannot make the two S-bends through the high walls'
//! offset gaps, which only single robots pass (§5).

mod common;

use snakeswarm_sim::arena::Arena;
use snakeswarm_sim::engine::{Engine, Rapier3d};
use snakeswarm_sim::robot::{Actuation, Gait};
use snakeswarm_sim::scenario::{Scenario, WallKind, WallSpec};

/// The yaw the lock may give, degrees (the fidelity issue's bar).
const MAX_YAW_DEG: f64 = 5.0;

/// What a crawling chain did: the largest yaw of any dock at any step, and the
/// easternmost x any module's centre reached.
struct Crawl {
    max_yaw_deg: f64,
    max_x: f64,
}

/// Crawls a chain of `n` modules, head at `(x, y)` facing `heading`, docked
/// straight behind it, under the Snakebot brain's gait and steering for
/// `seconds`.
fn crawl(
    s: &Scenario,
    arena: &Arena,
    n: usize,
    (x, y, heading): (f64, f64, f64),
    seconds: f64,
) -> Crawl {
    let d = s.robot.diameter;
    let starts: Vec<_> = (0..n)
        .map(|k| {
            let back = k as f64 * d;
            (x - back * heading.cos(), y - back * heading.sin(), heading)
        })
        .collect();
    let mut p = Rapier3d::new(s, arena, &starts);
    for k in 1..n {
        p.dock(k, k - 1);
    }
    let gaits: Vec<_> = (0..n)
        .map(|k| Gait::new(s.snakebot.clone(), k, n, 0.0, 0.0))
        .collect();
    let dt = s.physics.control_step;
    let mut crawl = Crawl {
        max_yaw_deg: 0.0,
        max_x: f64::NEG_INFINITY,
    };
    for step in 0..(seconds / dt).round() as usize {
        let t = step as f64 * dt;
        for (k, gait) in gaits.iter().enumerate() {
            let mut a = Actuation::default();
            gait.actuate(t, p.pose(k).heading, &mut a);
            p.set_wheel_speeds(k, a.left, a.right);
            p.set_pitch(k, a.pitch);
        }
        p.step();
        for k in 0..n {
            crawl.max_x = crawl.max_x.max(p.pose(k).position[0]);
            if let Some(yaw) = p.dock_yaw(k) {
                crawl.max_yaw_deg = crawl.max_yaw_deg.max(yaw.abs().to_degrees());
            }
        }
    }
    crawl
}

/// The corridor's high walls alone on a floor (moved 5 m west, so the floor and
/// the chains' start stay short), and the x of the first one's west face and of
/// the last one's east face.
fn high_walls() -> (Scenario, Arena, f64, f64) {
    let corridor = Scenario::corridor();
    let high: Vec<WallSpec> = corridor
        .arena
        .walls
        .iter()
        .filter(|w| w.kind == WallKind::High)
        .map(|w| WallSpec {
            x: w.x - 5.0,
            ..w.clone()
        })
        .collect();
    let last = high
        .iter()
        .map(|w| w.x + w.thickness / 2.0)
        .fold(0.0, f64::max);
    let (s, arena) = common::floor(last + 1.5, corridor.arena.width, high);
    let boxes = arena.obstacles();
    let west = boxes.iter().map(|b| b.x_min).fold(f64::INFINITY, f64::min);
    let east = boxes
        .iter()
        .map(|b| b.x_max)
        .fold(f64::NEG_INFINITY, f64::max);
    (s, arena, west, east)
}

/// Chain lengths driven at the high walls. With two walls, chains of 5 to 8
/// modules swung round in the channel between them and left by the second gap
/// (7 of 168 starts); the third wall's second bend stopped every one. With one
/// 32 ms physics step a control step, a 5-module chain meeting the first wall at
/// 0.3 rad turned a dock 7.9 degrees; with two 16 ms steps it keeps within the bar.
const STOPPED_LENGTHS: [usize; 5] = [5, 6, 8, 9, 15];

#[test]
fn snakebots_driven_at_the_high_walls_never_get_a_module_past_them() {
    let (s, arena, west, east) = high_walls();
    // Head 30 cm short of the first wall: in line with its gap (the closest a chain
    // comes to threading it), angled into it, beside it, and angled toward the
    // second gap; every chain's tail starts clear of the side walls.
    let starts = [
        (west - 0.3, 0.1, 0.0),
        (west - 0.3, 0.12, -0.15),
        (west - 0.3, 0.3, -0.2),
        (west - 0.3, 0.5, 0.0),
        (west - 0.3, 0.6, 0.3),
    ];
    for n in STOPPED_LENGTHS {
        for start in starts {
            let c = crawl(&s, &arena, n, start, 150.0);
            assert!(
                c.max_x < east,
                "{n} modules from {start:?}: a module reached x = {:.3}, past the last high \
                 wall at {east:.3}",
                c.max_x
            );
            assert!(
                c.max_x > west - 0.1,
                "{n} modules from {start:?}: the chain never reached the walls (x = {:.3})",
                c.max_x
            );
            assert!(
                c.max_yaw_deg <= MAX_YAW_DEG,
                "{n} modules from {start:?}: a dock turned {:.1} degrees",
                c.max_yaw_deg
            );
        }
    }
}

/// The wider study behind the high walls' shape (docs/hormone.md): chains of 2
/// to 9 modules from 6 heights round the first gap at 4 headings each, leaving
/// out starts whose tail would be off the floor (168 in all), 400 s apiece, two
/// at a time. Open to the top, the gaps let 6 of the 168 past the second wall;
/// with their lintels none gets a module past it. About 2.5 minutes in release:
/// run with `-- --ignored`.
#[test]
#[ignore = "slow: 168 crawls of 400 s"]
fn no_chain_of_two_to_nine_modules_gets_past_the_second_high_wall_from_168_starts() {
    let (s, arena, west, _) = high_walls();
    let second = &s.arena.walls[1];
    let second = second.x + second.thickness / 2.0;
    let [y0, y1] = s.arena.walls[0].gaps[0];
    let centre = (y0 + y1) / 2.0;
    let mut starts = Vec::new();
    for n in 2..=9 {
        for dy in [-0.05, 0.0, 0.1, 0.2, 0.3, 0.45] {
            for heading in [-0.3_f64, -0.1, 0.1, 0.3] {
                let y = centre + dy;
                let tail_y = y - (n - 1) as f64 * s.robot.diameter * heading.sin();
                // The tail's centre at least a radius and a centimetre off the side walls.
                let margin = s.robot.diameter / 2.0 + 0.01;
                if (margin..=s.arena.width - margin).contains(&tail_y) {
                    starts.push((n, y, heading));
                }
            }
        }
    }
    assert_eq!(starts.len(), 168);
    let next = std::sync::Mutex::new(starts.into_iter());
    let through = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| {
                loop {
                    let start = next.lock().unwrap().next();
                    let Some((n, y, heading)) = start else { break };
                    let c = crawl(&s, &arena, n, (west - 0.3, y, heading), 400.0);
                    if c.max_x >= second {
                        through.lock().unwrap().push((n, y, heading));
                    }
                }
            });
        }
    });
    let through = through.into_inner().unwrap();
    assert!(
        through.is_empty(),
        "chains (modules, y, heading) that got past the second high wall: {through:?}"
    );
}

#[test]
fn the_yaw_between_docked_modules_stays_under_five_degrees_while_the_gait_runs_into_a_wall() {
    // A high wall straight across, met head-on and at angles, with 9 and 15 modules.
    let wall = WallSpec {
        kind: WallKind::High,
        x: 1.5,
        thickness: 0.05,
        height: 0.3,
        span: None,
        gaps: vec![],
        gap_height: None,
    };
    let (s, arena) = common::floor(2.5, 1.0, vec![wall]);
    for (n, heading, y) in [
        (9, 0.0, 0.5),
        (9, 0.3, 0.4),
        (15, -0.25, 0.6),
        (15, 0.0, 0.5),
    ] {
        let c = crawl(&s, &arena, n, (1.3, y, heading), 60.0);
        assert!(
            c.max_x > 1.35,
            "{n} modules at {heading} rad never reached the wall"
        );
        assert!(
            c.max_yaw_deg <= MAX_YAW_DEG,
            "{n} modules at {heading} rad: a dock turned {:.1} degrees",
            c.max_yaw_deg
        );
    }
}

/// Chains meeting a low wall obliquely, the case that broke the lock when a chain
/// took one 32 ms physics step per control step (5 to 7 degrees; docs/hormone.md).
/// Each chain starts whole on the floor, centred across it: an earlier version of
/// this test began some chains through the side wall, and blamed the lock for the
/// blow-up.
#[test]
fn the_yaw_stays_under_five_degrees_when_a_chain_meets_a_low_wall_obliquely() {
    let (s, arena) = common::floor(2.5, 1.0, vec![common::low_wall(1.5, 0.04)]);
    let d = s.robot.diameter;
    for n in [7, 9, 15] {
        for heading in [0.3, -0.5, 0.8] {
            let half_span = (n - 1) as f64 / 2.0 * d * f64::sin(heading);
            let y = s.arena.width / 2.0 + half_span;
            let tail_y = y - 2.0 * half_span;
            assert!(
                [y, tail_y].iter().all(|&v| v > d && v < s.arena.width - d),
                "{n} modules at {heading} rad would start in a side wall"
            );
            let c = crawl(&s, &arena, n, (1.3, y, heading), 90.0);
            assert!(
                c.max_yaw_deg <= MAX_YAW_DEG,
                "{n} modules at {heading} rad: a dock turned {:.1} degrees",
                c.max_yaw_deg
            );
        }
    }
}
