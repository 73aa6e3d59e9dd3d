//! The mutable state of one trial and its [`World::step`].

use std::cell::OnceCell;
use std::sync::Arc;

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::arena::Arena;
use crate::engine::{Bodies, Engine, Pose};
use crate::metrics::{Metrics, Outcome};
use crate::pheromone::{Home, PheromoneGrid};
use crate::radio::{Message, Radio, Received};
use crate::robot::swarm::SwarmParams;
use crate::robot::{
    Actuation, Algorithm1, AssembleBrain, Brain, HormoneBrain, Ir, Perception, Rule, State,
    SwarmBrain,
};
use crate::scenario::{ControllerKind, Scenario};
use crate::seed;

/// One robot as an observer sees it after a step.
#[derive(Clone, Copy, Debug)]
pub struct RobotView {
    /// Where it is.
    pub pose: Pose,
    /// Its behaviour state.
    pub state: State,
    /// The robot whose rear its front connector holds.
    pub docked_to: Option<usize>,
    /// The chain it belongs to (named by its head) and its module ID there.
    pub module: Option<(usize, usize)>,
    /// What its brain is doing within its state.
    pub activity: &'static str,
    /// Yaw, radians, of this robot relative to the one its front connector holds:
    /// what the dock's yaw lock should keep at zero.
    pub dock_yaw: Option<f64>,
}

/// Everything that changes during a trial. Built from a shared, immutable
/// [`Scenario`] and a seed; advanced one control step at a time.
pub struct World {
    scenario: Arc<Scenario>,
    controller: ControllerKind,
    arena: Arena,
    seed: u64,
    /// The engine that moves the robots' bodies.
    bodies: Bodies,
    pheromone: PheromoneGrid,
    brains: Vec<Box<dyn Brain>>,
    robots: Vec<RobotView>,
    /// Each robot's home cell in the pheromone field, where it stood after the last
    /// step: it marks the floor there and senses from there at the next.
    homes: Vec<Home>,
    radio: Radio,
    inboxes: Vec<Vec<Received>>,
    odometry: Vec<[f64; 2]>,
    /// This step's (front, rear) dock sensing, before anyone acts.
    docked: Vec<(bool, bool)>,
    /// This step's decisions, kept to reuse the buffer.
    acts: Vec<Actuation>,
    steps: u64,
    docking_events: usize,
    metrics: Metrics,
}

impl World {
    /// A trial at time 0 with the scenario's controller.
    pub fn new(scenario: Arc<Scenario>, seed: u64) -> Self {
        let controller = scenario.controller;
        Self::with_controller(scenario, seed, controller)
    }

    /// A trial at time 0 whose robots all run the hormone controller with `rule`
    /// (an evolved genome, say) in place of Algorithm 1.
    pub fn with_rule(scenario: Arc<Scenario>, seed: u64, rule: Rule) -> Self {
        Self::build(scenario, seed, ControllerKind::Hormone, Some(rule))
    }

    /// A trial at time 0 whose robots all run `controller`.
    pub fn with_controller(scenario: Arc<Scenario>, seed: u64, controller: ControllerKind) -> Self {
        Self::build(scenario, seed, controller, None)
    }

    fn build(
        scenario: Arc<Scenario>,
        seed: u64,
        controller: ControllerKind,
        rule: Option<Rule>,
    ) -> Self {
        let rule =
            rule.unwrap_or_else(|| Rule::Algorithm1(Algorithm1::from_spec(&scenario.hormone)));
        let arena = Arena::new(&scenario);
        let starts = start_poses(&scenario, seed);
        let bodies = Bodies::new(&scenario, &arena, &starts, seed);
        let pheromone = PheromoneGrid::new(&scenario.pheromone, &arena, scenario.wall_clearance());
        let n = starts.len();
        // The assemble controller's fixed rule: the robot nearest the middle of the
        // start area's east edge initiates, so that its chain, which grows west
        // behind it, has room on both sides.
        let edge = (
            scenario.start.x[1],
            (scenario.start.y[0] + scenario.start.y[1]) / 2.0,
        );
        let to_edge = |i: usize| (starts[i].0 - edge.0).hypot(starts[i].1 - edge.1);
        let initiator = (0..n).min_by(|&a, &b| to_edge(a).total_cmp(&to_edge(b)));
        let brains = (0..n)
            .map(|i| -> Box<dyn Brain> {
                let brain_seed = seed::derive(seed, seed::stream::BRAIN + i as u64);
                match controller {
                    ControllerKind::Swarm => Box::new(SwarmBrain::new(
                        SwarmParams::from_scenario(&scenario),
                        brain_seed,
                    )),
                    ControllerKind::Assemble => Box::new(AssembleBrain::new(
                        &scenario,
                        i,
                        Some(i) == initiator,
                        brain_seed,
                    )),
                    ControllerKind::Hormone => {
                        Box::new(HormoneBrain::new(&scenario, i, rule.clone(), brain_seed))
                    }
                }
            })
            .collect();
        let metrics = Metrics::new(&arena, scenario.checkpoints.radius, n);
        let radio = Radio::new(&scenario.radio, seed::derive(seed, seed::stream::RADIO));
        let mut world = Self {
            docked: vec![(false, false); n],
            acts: Vec::with_capacity(n),
            radio,
            controller,
            inboxes: vec![Vec::new(); n],
            odometry: vec![[0.0; 2]; n],
            docking_events: 0,
            scenario,
            arena,
            seed,
            bodies,
            pheromone,
            brains,
            robots: Vec::with_capacity(n),
            homes: Vec::with_capacity(n),
            steps: 0,
            metrics,
        };
        world.observe();
        world
    }

    /// The scenario this trial runs.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The arena's geometry.
    pub fn arena(&self) -> &Arena {
        &self.arena
    }

    /// The trial's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Simulated seconds since the start.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.scenario.physics.control_step
    }

    /// Control steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Every robot as of the last step.
    pub fn robots(&self) -> &[RobotView] {
        &self.robots
    }

    /// Robot `i`'s impatience and hormone perceptions, if its brain has a hormone.
    pub fn hormone_of(&self, i: usize) -> Option<crate::robot::HormoneReading> {
        self.brains[i].hormone()
    }

    /// The pheromone field.
    pub fn pheromone(&self) -> &PheromoneGrid {
        &self.pheromone
    }

    /// The trial's running tallies.
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    /// Advances the trial by one control step, in phases over the whole swarm so
    /// that no robot's perception depends on its index: last step's messages
    /// arrive, every robot senses, every brain decides, every actuation is carried
    /// out (connectors catch or release in index order), the bodies move, the
    /// observers look, the robots mark the floor, and the medium diffuses and
    /// evaporates.
    pub fn step(&mut self) {
        let time = self.time();
        let n = self.brains.len();
        let positions: Vec<[f64; 3]> = self.robots.iter().map(|r| r.pose.position).collect();
        self.radio.deliver(&positions, &mut self.inboxes);
        // Sense all; the IR rays are cast when a brain reads them (`Ir`).
        let rays = self.scenario.robot.ir_angles_deg.len();
        for i in 0..n {
            self.docked[i] = (
                self.bodies.front_partner(i).is_some(),
                self.bodies.rear_partner(i).is_some(),
            );
        }
        // Decide all.
        let mut acts = std::mem::take(&mut self.acts);
        acts.clear();
        let bodies = &self.bodies;
        for i in 0..n {
            let pose = self.robots[i].pose;
            let cast = |out: &mut [Option<f64>]| bodies.ir(i, out);
            let seen = OnceCell::new();
            let perception = Perception {
                me: i,
                time,
                ir: Ir::on_demand(&cast, rays, &seen),
                heading: pose.heading,
                pheromone: self.pheromone.sample_home(self.homes[i]),
                odometry: self.odometry[i],
                front_docked: self.docked[i].0,
                rear_docked: self.docked[i].1,
                inbox: &self.inboxes[i],
            };
            acts.push(self.brains[i].step(&perception));
        }
        // Act all.
        for (i, act) in acts.iter().enumerate() {
            self.actuate(i, act);
        }
        self.acts = acts;
        // Integrate, observe, then mark the floor (the observers read no pheromone).
        self.bodies.step();
        self.steps += 1;
        self.observe();
        let dt = self.scenario.physics.control_step;
        for i in 0..n {
            let pose = self.robots[i].pose;
            self.pheromone.deposit_home(self.homes[i]);
            let (l, r) = self.bodies.wheel_speeds(i);
            let v = (l + r) / 2.0 * dt / self.scenario.robot.odometry_scale;
            let [c, s] = self.bodies.heading_dir(i, pose.heading);
            self.odometry[i][0] += v * c;
            self.odometry[i][1] += v * s;
        }
        self.pheromone.step();
    }

    /// Carries out robot `i`'s actuation: wheels, connector, actuators, radio.
    fn actuate(&mut self, i: usize, act: &Actuation) {
        self.bodies.set_wheel_speeds(i, act.left, act.right);
        if self
            .bodies
            .set_front_connector(i, act.front_connector)
            .is_some()
        {
            self.docking_events += 1;
        }
        self.bodies.set_pitch(i, act.pitch);
        if act
            .messages
            .iter()
            .any(|m| matches!(m.message, Message::DockRequest { .. }))
        {
            self.metrics.observe_request(self.time());
        }
        self.radio.send(i, &act.messages);
    }

    /// Steps until `seconds` of simulated time have passed since the start, calling
    /// `progress` with the time every simulated second.
    pub fn run_until(&mut self, seconds: f64, mut progress: impl FnMut(f64)) {
        let end = self.scenario.steps_for(seconds);
        let per_second = self.scenario.steps_for(1.0).max(1);
        while self.steps < end {
            self.step();
            if self.steps.is_multiple_of(per_second) {
                progress(self.time());
            }
        }
    }

    fn observe(&mut self) {
        self.robots.clear();
        self.homes.clear();
        let time = self.time();
        for i in 0..self.bodies.robot_count() {
            let pose = self.bodies.pose(i);
            let [x, y, _] = pose.position;
            self.homes.push(self.pheromone.home_at(x, y));
            let dock_yaw = self.bodies.dock_yaw(i);
            self.robots.push(RobotView {
                pose,
                state: self.brains[i].state(),
                docked_to: self.bodies.front_partner(i),
                module: self.brains[i].chain().zip(self.brains[i].module_id()),
                activity: self.brains[i].activity(),
                dock_yaw,
            });
            let docked =
                self.bodies.front_partner(i).is_some() || self.bodies.rear_partner(i).is_some();
            self.metrics.observe(time, i, pose.position, docked);
            if self.brains[i].state() == State::Snakebot {
                self.metrics.observe_snakebot_roll(i, pose.roll);
            }
            if let Some(yaw) = dock_yaw {
                self.metrics.observe_dock_yaw(yaw);
            }
            if self.steps > 0 {
                let dt = self.scenario.physics.control_step;
                self.metrics
                    .observe_state(i, self.robots[i].state.number(), dt);
            }
        }
        self.metrics.observe_chains(
            time,
            self.robots
                .iter()
                .map(|r| (r.state == State::Snakebot, r.docked_to)),
        );
    }

    /// The trial's outcome so far.
    pub fn outcome(&self) -> Outcome {
        let m = &self.metrics;
        Outcome {
            scenario: self.scenario.name.clone(),
            seed: self.seed,
            controller: self.controller.to_string(),
            simulated_s: self.time(),
            robots: self.robots.len(),
            checkpoints_visited: m.checkpoints_visited(),
            checkpoints_total: self.arena.checkpoints.len(),
            robots_cleared: m.robots_cleared(),
            first_cleared_s: m.first_cleared(),
            fitness: m.fitness(),
            max_x: m.max_x,
            robots_escaped: m.escaped.iter().filter(|e| **e).count(),
            snakebots_formed: m.snakebots_formed,
            max_snakebots_at_once: m.max_snakebots_at_once,
            max_snakebot_size: m.max_snakebot_size,
            first_snakebot_s: m.first_snakebot_at,
            reconfiguration_s: m
                .first_snakebot_at
                .zip(m.first_request_at)
                .map(|(moved, asked)| moved - asked),
            robots_cleared_in_chain: m.cleared_in_chain,
            max_dock_yaw_deg: m.max_dock_yaw.to_degrees(),
            modules_toppled: m.toppled.iter().filter(|t| **t).count(),
            docking_events: self.docking_events,
            state_time_s: m.state_time_s,
            transitions: m
                .transitions
                .iter()
                .map(|((a, b), n)| (format!("{a}->{b}"), *n))
                .collect(),
            between_walls_visited: match self.arena.low_walls_x[..] {
                [a, b, ..] => Some(m.checkpoints_visited_between(a, b)),
                _ => None,
            },
        }
    }
}

/// Start poses `(x, y, heading)`: a random choice of the start area's grid points,
/// each robot facing a random way.
fn start_poses(s: &Scenario, seed: u64) -> Vec<(f64, f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed::derive(seed, seed::stream::START));
    let st = &s.start;
    let radius = s.robot.diameter / 2.0;
    let axis = |lo: f64, hi: f64| {
        let n = ((hi - lo - 2.0 * radius) / st.spacing).floor() as usize + 1;
        // Centre the grid in the area.
        let first = lo + radius + (hi - lo - 2.0 * radius - (n - 1) as f64 * st.spacing) / 2.0;
        (0..n).map(move |k| first + k as f64 * st.spacing)
    };
    let mut points: Vec<(f64, f64)> = axis(st.y[0], st.y[1])
        .flat_map(|y| axis(st.x[0], st.x[1]).map(move |x| (x, y)))
        .collect();
    points.shuffle(&mut rng);
    points
        .into_iter()
        .take(st.robots)
        .map(|(x, y)| {
            (
                x,
                y,
                rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            )
        })
        .collect()
}
