//! The reconfiguration protocol (§3.3) and the assemble controller, without
//! physics: unicycle robots integrated from their wheel speeds, exact odometry, IR
//! rays cast against the other robots' shells and the walls, a real radio, and
//! docks made kinematically when a front connector meets a free rear one.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use snakeswarm_sim::pheromone::Sample;
use snakeswarm_sim::radio::Radio;
use snakeswarm_sim::robot::docking::{Docking, DockingEvent, DockingParams, Phase};
use snakeswarm_sim::robot::{
    Actuation, AssembleBrain, Brain, Ir, Message, Perception, Received, State, wrap_angle,
};
use snakeswarm_sim::scenario::Scenario;

const RADIUS: f64 = 0.035;
const TRACK: f64 = 0.05;

#[derive(Clone, Debug)]
struct Bot {
    pos: [f64; 2],
    heading: f64,
    start: [f64; 2],
    wheels: (f64, f64),
    front_on: bool,
    /// The robot this one's front holds.
    front: Option<usize>,
    /// The robot holding this one's rear.
    rear: Option<usize>,
    /// A muted robot's brain no longer runs: it is silent and still.
    muted: bool,
}

struct Harness {
    scenario: Scenario,
    bots: Vec<Bot>,
    brains: Vec<AssembleBrain>,
    radio: Radio,
    inboxes: Vec<Vec<Received>>,
    steps: u64,
    /// The floor: x from 0 to `size[0]`, y from 0 to `size[1]`.
    size: [f64; 2],
    /// Every message sent, with its sender and the time.
    log: Vec<(f64, usize, Message)>,
}

impl Harness {
    /// Robots at `poses` (x, y, heading); robot `initiator` initiates.
    fn new(poses: &[(f64, f64, f64)], initiator: usize, seed: u64) -> Self {
        // The robots are placed where the test wants them: no lead-out east first.
        let mut scenario = Scenario::corridor();
        scenario.docking.lead_out = 0.0;
        let bots = poses
            .iter()
            .map(|&(x, y, h)| Bot {
                pos: [x, y],
                heading: h,
                start: [x, y],
                wheels: (0.0, 0.0),
                front_on: false,
                front: None,
                rear: None,
                muted: false,
            })
            .collect();
        let brains = (0..poses.len())
            .map(|i| AssembleBrain::new(&scenario, i, i == initiator, seed * 100 + i as u64))
            .collect();
        Self {
            radio: Radio::new(&scenario.radio, seed),
            inboxes: vec![Vec::new(); poses.len()],
            scenario,
            bots,
            brains,
            steps: 0,
            size: [3.0, 1.5],
            log: Vec::new(),
        }
    }

    fn dt(&self) -> f64 {
        self.scenario.physics.control_step
    }

    fn time(&self) -> f64 {
        self.steps as f64 * self.dt()
    }

    fn step(&mut self) {
        let time = self.time();
        let positions: Vec<[f64; 3]> = self
            .bots
            .iter()
            .map(|b| [b.pos[0], b.pos[1], RADIUS])
            .collect();
        self.radio.deliver(&positions, &mut self.inboxes);
        for i in 0..self.bots.len() {
            if self.bots[i].muted {
                self.bots[i].wheels = (0.0, 0.0);
                continue;
            }
            let ir = self.ir(i);
            let b = &self.bots[i];
            let p = Perception {
                me: i,
                time,
                ir: Ir::seen(&ir),
                heading: b.heading,
                pheromone: Sample::default(),
                odometry: [b.pos[0] - b.start[0], b.pos[1] - b.start[1]],
                front_docked: b.front.is_some(),
                rear_docked: b.rear.is_some(),
                inbox: &self.inboxes[i],
            };
            let a: Actuation = self.brains[i].step(&p);
            self.log
                .extend(a.messages.iter().map(|m| (time, i, m.message)));
            self.radio.send(i, &a.messages);
            self.bots[i].wheels = (a.left, a.right);
            self.bots[i].front_on = a.front_connector;
        }
        self.move_bots();
        self.connect();
        self.steps += 1;
    }

    /// Free robots follow their wheels; docked ones stay put (the chain's wheels
    /// are braked in this scenario). A move into a shell or a wall is undone.
    fn move_bots(&mut self) {
        let dt = self.dt();
        for i in 0..self.bots.len() {
            let b = &self.bots[i];
            if b.front.is_some() || b.rear.is_some() {
                continue;
            }
            let (l, r) = b.wheels;
            let (v, w) = ((l + r) / 2.0, (r - l) / TRACK);
            let heading = wrap_angle(b.heading + w * dt);
            let mid = b.heading + w * dt / 2.0;
            let pos = [b.pos[0] + v * dt * mid.cos(), b.pos[1] + v * dt * mid.sin()];
            let inside = pos[0] >= RADIUS
                && pos[1] >= RADIUS
                && pos[0] <= self.size[0] - RADIUS
                && pos[1] <= self.size[1] - RADIUS;
            let clear = self.bots.iter().enumerate().all(|(j, o)| {
                j == i
                    || dist(o.pos, pos) >= 2.0 * RADIUS - 1e-9
                    || dist(o.pos, pos) > dist(o.pos, b.pos)
            });
            let b = &mut self.bots[i];
            b.heading = heading;
            if inside && clear {
                b.pos = pos;
            }
        }
    }

    fn connect(&mut self) {
        let capture = self.scenario.docking.capture_distance;
        let angle = self.scenario.docking.capture_angle_deg.to_radians();
        for i in 0..self.bots.len() {
            if !self.bots[i].front_on {
                if let Some(j) = self.bots[i].front.take() {
                    self.bots[j].rear = None;
                }
                continue;
            }
            if self.bots[i].front.is_some() {
                continue;
            }
            let front = offset(&self.bots[i], RADIUS);
            let partner = (0..self.bots.len()).find(|&j| {
                let o = &self.bots[j];
                j != i
                    && o.rear.is_none()
                    && dist(front, offset(o, -RADIUS)) < capture
                    && wrap_angle(o.heading - self.bots[i].heading).abs() < angle
            });
            if let Some(j) = partner {
                self.bots[i].front = Some(j);
                self.bots[j].rear = Some(i);
            }
        }
    }

    /// IR distances from the shell, against other shells and the walls.
    fn ir(&self, i: usize) -> Vec<Option<f64>> {
        let b = &self.bots[i];
        let range = self.scenario.robot.ir_range;
        self.scenario
            .robot
            .ir_angles_deg
            .iter()
            .map(|deg| {
                let a = b.heading + deg.to_radians();
                let d = [a.cos(), a.sin()];
                let o = [b.pos[0] + RADIUS * d[0], b.pos[1] + RADIUS * d[1]];
                let mut best = f64::INFINITY;
                for (j, other) in self.bots.iter().enumerate() {
                    if j != i {
                        best = best.min(ray_circle(o, d, other.pos, RADIUS));
                    }
                }
                for (k, limit) in [(0, 0.0), (0, self.size[0]), (1, 0.0), (1, self.size[1])] {
                    if d[k].abs() > 1e-12 {
                        let t = (limit - o[k]) / d[k];
                        if t >= 0.0 {
                            best = best.min(t);
                        }
                    }
                }
                (best <= range).then_some(best)
            })
            .collect()
    }

    fn run_until(&mut self, seconds: f64, mut done: impl FnMut(&Self) -> bool) -> bool {
        while self.time() < seconds {
            self.step();
            if done(self) {
                return true;
            }
        }
        false
    }

    fn all_moving(&self) -> bool {
        self.brains
            .iter()
            .zip(&self.bots)
            .all(|(b, bot)| bot.muted || b.state() == State::Snakebot)
    }
}

/// What robot `me` perceives at `time` standing still, facing east, undocked and
/// seeing nothing, with `inbox` heard.
fn standing(me: usize, time: f64, inbox: &[Received]) -> Perception<'_> {
    Perception {
        me,
        time,
        ir: Ir::seen(&[None; 4]),
        heading: 0.0,
        pheromone: Sample::default(),
        odometry: [0.0; 2],
        front_docked: false,
        rear_docked: false,
        inbox,
    }
}

fn offset(b: &Bot, along: f64) -> [f64; 2] {
    [
        b.pos[0] + along * b.heading.cos(),
        b.pos[1] + along * b.heading.sin(),
    ]
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Distance along a unit ray from `o` to a circle, infinite when it misses.
fn ray_circle(o: [f64; 2], d: [f64; 2], c: [f64; 2], r: f64) -> f64 {
    let oc = [o[0] - c[0], o[1] - c[1]];
    let b = oc[0] * d[0] + oc[1] * d[1];
    let q = oc[0] * oc[0] + oc[1] * oc[1] - r * r;
    let disc = b * b - q;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    let t = -b - disc.sqrt();
    if t >= 0.0 { t } else { f64::INFINITY }
}

/// Checks a finished chain: IDs 0..n from the head, every module moving on one
/// synchronised timer, and the physical order matching the IDs.
fn assert_chain(h: &Harness, members: &[usize]) {
    let head = members
        .iter()
        .copied()
        .find(|&i| h.brains[i].module_id() == Some(0))
        .expect("a head");
    let mut ids: Vec<usize> = members
        .iter()
        .map(|&i| h.brains[i].module_id().unwrap())
        .collect();
    ids.sort_unstable();
    assert_eq!(ids, (0..members.len()).collect::<Vec<_>>());
    let t = h.time();
    let clock = h.brains[head].gait().unwrap().chain_time(t);
    for &i in members {
        let b = &h.brains[i];
        assert_eq!(b.state(), State::Snakebot);
        assert_eq!(b.chain(), Some(head));
        let gait = b.gait().unwrap();
        assert_eq!(gait.size(), members.len());
        assert!(
            (gait.chain_time(t) - clock).abs() < 1e-9,
            "robot {i} is off the chain's timer"
        );
        // Module k's front holds module k - 1's rear.
        if let Some(ahead) = h.bots[i].front {
            assert_eq!(h.brains[ahead].module_id().unwrap() + 1, gait.id());
        } else {
            assert_eq!(gait.id(), 0);
        }
    }
}

#[test]
fn a_head_and_two_joiners_number_themselves_and_start_together() {
    let mut h = Harness::new(&[(1.6, 0.7, 2.0), (1.0, 1.1, -0.5), (0.9, 0.3, 1.0)], 0, 1);
    assert!(
        h.run_until(180.0, Harness::all_moving),
        "not started after {} s",
        h.time()
    );
    assert_chain(&h, &[0, 1, 2]);
    let welcomes: Vec<usize> = h
        .log
        .iter()
        .filter_map(|(_, _, m)| match m {
            Message::Welcome { id, .. } => Some(*id),
            _ => None,
        })
        .collect();
    assert_eq!(welcomes.first(), Some(&1));
    assert!(welcomes.contains(&2));
    let starts: Vec<_> = h
        .log
        .iter()
        .filter(|(_, _, m)| matches!(m, Message::Start { .. }))
        .collect();
    assert_eq!(starts.len(), 1, "one start, from the tail");
    assert_eq!(h.brains[starts[0].1].module_id(), Some(2));
    assert!(matches!(
        starts[0].2,
        Message::Start {
            chain: 0,
            size: 3,
            ..
        }
    ));
    // The head turned east before it asked.
    assert!(h.bots[0].heading.abs() < 0.05);
}

#[test]
fn a_silent_docker_is_replaced_by_another_replier() {
    // Robot 1 is the closer replier, so it is chosen first; it then falls silent.
    let mut h = Harness::new(&[(1.6, 0.7, 0.0), (1.3, 0.8, 0.0), (0.7, 0.4, 0.5)], 0, 2);
    let chosen = h.run_until(30.0, |h| {
        h.brains[1].docking().phase() == Phase::Approaching
    });
    assert!(chosen, "the closer replier was not chosen");
    assert_eq!(
        h.brains[2].docking().phase(),
        Phase::Available,
        "the other was released"
    );
    h.bots[1].muted = true;
    let muted_at = h.time();
    assert!(
        h.run_until(200.0, Harness::all_moving),
        "not started after {} s",
        h.time()
    );
    assert_chain(&h, &[0, 2]);
    let released_1 = h
        .log
        .iter()
        .find(|(t, from, m)| *t > muted_at && *from == 0 && matches!(m, Message::Release { .. }));
    let (t, _, _) = released_1.expect("the head released the silent docker");
    let silence = h.scenario.docking.silence_timeout;
    assert!(
        *t - muted_at >= silence - 0.6 && *t - muted_at <= silence + 1.0,
        "released after {} s",
        t - muted_at
    );
}

#[test]
fn a_lone_initiator_gives_up_and_returns_to_the_swarm() {
    let scenario = Scenario::corridor();
    let mut d = Docking::new(DockingParams::from_scenario(&scenario), 4);
    d.initiate(0.0);
    assert_eq!(d.state(), Some(State::Initiating));
    let dt = scenario.physics.control_step;
    let mut sent = Vec::new();
    let mut heading: f64 = 1.0;
    let mut gave_up = None;
    let d_spec = &scenario.docking;
    let patience = d_spec.lead_out + d_spec.reply_window * d_spec.request_attempts as f64 + 10.0;
    for k in 0..(patience / dt) as usize {
        let p = Perception {
            heading,
            ..standing(4, k as f64 * dt, &[])
        };
        let mut a = Actuation::default();
        let event = d.step(&p, &mut a);
        heading = wrap_angle(heading + (a.right - a.left) / TRACK * dt);
        sent.extend(a.messages.iter().map(|m| m.message));
        if event == Some(DockingEvent::GaveUp) {
            gave_up = Some(p.time);
            break;
        }
    }
    let t = gave_up.expect("the initiator gave up");
    assert!(
        t >= d_spec.lead_out + d_spec.reply_window * d_spec.request_attempts as f64,
        "it led out, then asked as often as it may, each time waiting the reply window"
    );
    assert!(heading.abs() < 0.05, "it faced east first");
    assert!(sent.contains(&Message::DockRequest { chain: 4, size: 1 }));
    assert!(
        sent.contains(&Message::ChainSize { chain: 4, size: 1 }),
        "an initiator alone counts 1"
    );
    assert_eq!(d.phase(), Phase::Idle);
    assert_eq!((d.state(), d.chain(), d.module_id()), (None, None, None));
    assert!(!d.controls_motion(), "the policy's swarming drives again");
}

#[test]
fn a_module_that_leaves_tells_its_head_which_shrinks_its_size() {
    let mut h = Harness::new(&[(1.6, 0.7, 0.0), (1.1, 0.9, 0.0), (0.8, 0.3, 0.0)], 0, 3);
    assert!(h.run_until(180.0, Harness::all_moving));
    let tail = (0..3)
        .find(|&i| h.brains[i].module_id() == Some(2))
        .unwrap();
    // Drive the tail's protocol directly through the entry point the hormone uses.
    let mut d = h.brains[tail].docking().clone();
    d.leave();
    let mut a = Actuation::default();
    let p = Perception {
        front_docked: true,
        ..standing(tail, h.time(), &[])
    };
    d.step(&p, &mut a);
    assert!(!a.front_connector, "leaving releases the front connector");
    assert!(
        a.messages
            .iter()
            .any(|m| m.to.is_none() && m.message == Message::Left { chain: 0, id: 2 })
    );
    let mut head = h.brains[0].docking().clone();
    let heard = [Received {
        from: tail,
        addressed: false,
        message: Message::Left { chain: 0, id: 2 },
        strength_dbm: -20.0,
    }];
    let p = Perception {
        me: 0,
        front_docked: false,
        rear_docked: true,
        inbox: &heard,
        ..p
    };
    let event = head.step(&p, &mut Actuation::default());
    assert_eq!(event, Some(DockingEvent::ModuleLeft { chain: 0, id: 2 }));
    assert_eq!(head.chain_size(), 2);
    assert_eq!(head.gait().unwrap().size(), 2);

    // When the middle module leaves instead, the tail lets go of it, so the leaver
    // does not drag the tail behind it as it swarms. Without that news it holds on.
    let middle = (0..3)
        .find(|&i| h.brains[i].module_id() == Some(1))
        .unwrap();
    let left = [Received {
        from: middle,
        message: Message::Left { chain: 0, id: 1 },
        ..heard[0]
    }];
    for (inbox, holds) in [(&[][..], true), (&left[..], false)] {
        let mut d = h.brains[tail].docking().clone();
        let mut a = Actuation::default();
        let p = Perception {
            me: tail,
            front_docked: true,
            rear_docked: false,
            inbox,
            ..p
        };
        d.step(&p, &mut a);
        assert_eq!(a.front_connector, holds, "the news: {inbox:?}");
    }
}

/// `n` robots scattered over a 1.5 m x 1.2 m patch, at least 15 cm apart.
fn scatter(n: usize, seed: u64) -> Vec<(f64, f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut poses: Vec<(f64, f64, f64)> = Vec::new();
    while poses.len() < n {
        let p = (
            rng.random_range(0.8..2.3),
            rng.random_range(0.15..1.35),
            rng.random_range(-3.1..3.1),
        );
        if poses.iter().all(|q| dist([p.0, p.1], [q.0, q.1]) > 0.15) {
            poses.push(p);
        }
    }
    poses
}

#[test]
fn six_scattered_robots_assemble_into_one_snakebot() {
    for seed in 1..=4 {
        let poses = scatter(6, seed);
        // The world would pick an initiator; the easternmost leaves the chain room
        // to grow west behind it.
        let initiator = (0..6)
            .max_by(|&a, &b| poses[a].0.total_cmp(&poses[b].0))
            .unwrap();
        let mut h = Harness::new(&poses, initiator, seed);
        let done = h.run_until(300.0, Harness::all_moving);
        let states: Vec<_> = h
            .brains
            .iter()
            .map(|b| (b.state(), b.module_id()))
            .collect();
        assert!(
            done,
            "seed {seed}: not assembled after {} s: {states:?}",
            h.time()
        );
        assert_chain(&h, &[0, 1, 2, 3, 4, 5]);
        eprintln!(
            "seed {seed}: a 6-module Snakebot moved off at {:.1} s",
            h.time()
        );
    }
}

/// A waiting robot 2 cm from a side wall, where a head that led out along the wall
/// stops. A docker coming in at an angle has the wall in its IR rays next to the
/// standoff point; it must still get there, not steer away from the wall again and
/// again until the waiting robot gives up on it.
#[test]
fn a_docker_reaches_a_waiting_robot_beside_a_wall() {
    let y = 1.5 - RADIUS - 0.02;
    let dockers = [
        (1.2, 0.9, 0.5),
        (1.5, 1.2, 2.0),
        (1.0, 1.4, 0.0),
        (1.7, 0.6, -1.0),
    ];
    for (k, docker) in dockers.into_iter().enumerate() {
        let mut h = Harness::new(&[(2.0, y, 0.0), docker], 0, k as u64 + 1);
        let docked = h.run_until(60.0, |h| h.bots[1].front == Some(0));
        let b = &h.bots[1];
        assert!(
            docked,
            "docker from {docker:?}: not docked after {:.0} s, at ({:.3}, {:.3}) heading {:.2}",
            h.time(),
            b.pos[0],
            b.pos[1],
            b.heading
        );
        eprintln!("docker from {docker:?}: docked at {:.1} s", h.time());
    }
}

#[test]
fn a_waiting_robot_whose_docker_lets_go_asks_again() {
    let mut h = Harness::new(&[(1.6, 0.7, 0.0), (1.3, 0.8, 0.0), (0.7, 0.4, 0.5)], 0, 2);
    let caught = h.run_until(60.0, |h| h.brains[0].docking().phase() == Phase::Passive);
    assert!(caught, "the closer replier never docked");
    assert_eq!(h.bots[1].front, Some(0));
    // The docker lets go before it is welcomed, and is gone (it might have been
    // caught by the wrong chain, or given up on by its own waiting robot).
    h.bots[1].front_on = false;
    h.bots[1].muted = true;
    h.bots[1].pos = [2.9, 1.4];
    assert!(
        h.run_until(240.0, Harness::all_moving),
        "the head stayed {:?} after its docker left",
        h.brains[0].docking().phase()
    );
    assert_chain(&h, &[0, 2]);
}

#[test]
fn a_docker_given_up_on_does_not_answer_that_chain_again_for_a_while() {
    let scenario = Scenario::corridor();
    let timeout = scenario.docking.dock_timeout;
    let mut d = Docking::new(DockingParams::from_scenario(&scenario), 5);
    d.make_available();
    let heard = |from, addressed, message| Received {
        from,
        addressed,
        message,
        strength_dbm: -40.0,
    };
    // Answers `inbox` at `time`, and says whether it replied to chain `chain`.
    let mut replies = |time: f64, inbox: &[Received], chain| {
        let mut a = Actuation::default();
        d.step(&standing(5, time, inbox), &mut a);
        let replied = a
            .messages
            .iter()
            .any(|m| m.message == Message::DockReply { chain });
        (replied, d.phase())
    };
    let guide = heard(
        0,
        true,
        Message::Guide {
            chain: 0,
            heading: 0.0,
        },
    );
    assert_eq!(replies(0.0, &[guide], 0), (true, Phase::Approaching));
    let release = heard(0, true, Message::Release { chain: 0 });
    assert_eq!(replies(30.0, &[release], 0).1, Phase::Available);
    // The chain's next tail asks; another chain asks too.
    let request = |from, chain| heard(from, false, Message::DockRequest { chain, size: 2 });
    assert_eq!(
        replies(40.0, &[request(3, 0)], 0),
        (false, Phase::Available)
    );
    assert_eq!(replies(41.0, &[request(8, 8)], 8), (true, Phase::Answered));
    // Chain 8 never guides it, so it forgets that answer and is free again.
    assert_eq!(replies(46.0, &[], 8).1, Phase::Available);
    let later = 30.0 + timeout + 1.0;
    assert_eq!(replies(later, &[request(3, 0)], 0), (true, Phase::Answered));
}
