//! The reconfiguration protocol of §3.3, as one robot's part in it.
//!
//! A robot whose rear connector is free (the initiating head, or later the chain's
//! tail) is the *waiting robot*: it broadcasts a dock request, picks the closest of
//! the robots that answer by signal strength, guides it with its heading, and gives
//! up on it after silence or a timeout. The chosen robot (the *docker*) locates the
//! waiting robot by trilateration from the guide messages' signal strength, drives
//! behind it and docks its front connector to the waiting robot's rear. The new
//! module is welcomed with its ID and becomes the waiting robot in turn. A tail that
//! nobody answers starts the Snakebot: every module synchronises its timer and
//! moves with the gait.
//!
//! [`Docking`] knows nothing about *when* to initiate, join or leave: a policy
//! (the assemble controller, later the hormone) calls [`Docking::initiate`],
//! [`Docking::make_available`] and [`Docking::leave`], and reacts to the
//! [`DockingEvent`]s that [`Docking::step`] reports.
//!
//! Each step of §3.3 has its file: `waiting.rs` (the waiting robot: requests,
//! choosing the closest replier, guiding, welcoming with an ID, starting the
//! Snakebot), `joining.rs` (answering, being chosen, docking), `approach.rs` (the
//! docker's drive), `trilateration.rs` (locating the waiting robot by signal
//! strength) and `module_sizes.rs` (`largestModuleSize`). This file holds the
//! protocol's state and the forming chain's passive modules.

mod approach;
mod geometry;
mod joining;
mod module_sizes;
mod trilateration;
mod waiting;

/// The plane vector of the docking geometry: odometry positions and offsets, metres.
pub use glam::DVec2;
pub use module_sizes::ModuleSizes;
pub use trilateration::Trilateration;

use approach::Approach;
use geometry::segment_distance;

use std::collections::BTreeMap;

use super::snakebot::Gait;
use super::{
    Actuation, Message, Outgoing, Perception, Received, RobotId, State, ir_closeness, wrap_angle,
};
use crate::radio::SignalModel;
use crate::scenario::{DockingSpec, Scenario, SnakebotSpec};

/// Everything the protocol needs from a scenario.
#[derive(Clone, Debug)]
pub struct DockingParams {
    /// The protocol's timings and geometry.
    pub spec: DockingSpec,
    /// The gait a started Snakebot moves with.
    pub gait: SnakebotSpec,
    /// One control step, seconds: the radio's latency, added to a start's timer.
    pub control_step: f64,
    /// How a receiver turns signal strength into distance.
    pub signal: SignalModel,
    /// IR ray directions, radians, left positive.
    pub ir_angles: Vec<f64>,
    /// An IR reading closer than this makes an approaching docker steer round, metres.
    pub avoid_distance: f64,
    /// Fastest wheel rim speed, m/s.
    pub max_speed: f64,
    /// Distance between the wheels, metres.
    pub wheel_track: f64,
    /// Shell diameter, metres: the distance between two docked modules' centres.
    pub diameter: f64,
}

impl DockingParams {
    /// The parameters a scenario sets.
    pub fn from_scenario(s: &Scenario) -> Self {
        Self {
            spec: s.docking.clone(),
            gait: s.snakebot.clone(),
            control_step: s.physics.control_step,
            signal: SignalModel::from_spec(&s.radio),
            ir_angles: s.ir_angles(),
            avoid_distance: s.swarm.avoid_distance,
            max_speed: s.robot.max_speed,
            wheel_track: s.robot.wheel_track,
            diameter: s.robot.diameter,
        }
    }
}

/// What happened this step that a policy may want to act on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DockingEvent {
    /// A lone initiator got no answer: the reconfiguration ended and the robot is
    /// out of the protocol (idle); the policy decides where it goes.
    GaveUp,
    /// A waiting robot chose this robot to dock to it.
    Engaged {
        /// The chain it is to join.
        chain: RobotId,
    },
    /// This robot's engagement ended without a dock (released, or the link was
    /// lost); it is available again.
    Disengaged {
        /// The chain it was engaged with.
        chain: RobotId,
    },
    /// This robot docked and was welcomed: it is the chain's new tail.
    Docked {
        /// The chain joined.
        chain: RobotId,
        /// Its module ID.
        id: usize,
    },
    /// A robot docked to this one's rear; this one goes passive.
    Recruited {
        /// The new module's ID.
        id: usize,
    },
    /// The chain started moving as a Snakebot.
    Started {
        /// The chain.
        chain: RobotId,
        /// This module's ID.
        id: usize,
        /// Modules in the chain.
        size: usize,
    },
    /// A module of this robot's chain left it.
    ModuleLeft {
        /// The chain.
        chain: RobotId,
        /// The ID the module had.
        id: usize,
    },
}

/// Where a robot stands in the protocol, for policies, tests and drawing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Not taking part: the policy drives.
    Idle,
    /// Swarming, ready to answer a request.
    Available,
    /// Answered a request, waiting to be chosen.
    Answered,
    /// Chosen: driving to dock behind the waiting robot.
    Approaching,
    /// Rear free: turning east, requesting, or guiding a docker.
    Waiting,
    /// In a forming chain, not its tail: holding still until the start.
    Passive,
    /// Moving as part of a Snakebot.
    Snakebot,
}

impl Phase {
    /// The phase's name in lower case.
    pub fn name(self) -> &'static str {
        match self {
            Self::Idle => "idle",
            Self::Available => "available",
            Self::Answered => "answered",
            Self::Approaching => "approaching",
            Self::Waiting => "waiting",
            Self::Passive => "passive",
            Self::Snakebot => "snakebot",
        }
    }
}

/// One robot's part in the reconfiguration protocol.
#[derive(Clone, Debug)]
pub struct Docking {
    params: DockingParams,
    me: RobotId,
    chain: Option<RobotId>,
    module_id: Option<usize>,
    /// The chain's size as this module knows it (exact at the head and the tail).
    chain_size: usize,
    role: Role,
    /// The last request heard, by waiting robot: its chain, size, and where this
    /// robot was and how far it was then (the docker's first range sample).
    requests: BTreeMap<RobotId, HeardRequest>,
    next_chain_broadcast: f64,
    /// Dockers this robot gave up on, and until when it ignores their answers:
    /// "looks for a *different* robot" (§3.3).
    shunned: Vec<(RobotId, f64)>,
    /// The other half of the same rule: chains whose waiting robot gave up on this
    /// one as their docker, and until when it does not answer them. Without it a
    /// robot wedged beside a chain was the closest replier to each new tail and
    /// cost every one of them the whole `dock_timeout`.
    given_up_by: Vec<(RobotId, f64)>,
    /// Dockers given up on in a row since the last dock: as many as
    /// `request_attempts` count as nobody being able to dock (the rear may be
    /// against a wall), and end the requests.
    failed_dockers: usize,
    /// The module ahead left the chain: this module's front connector lets it go,
    /// or the leaver would drag the chain's rear part behind it as it swarms.
    front_released: bool,
    /// Messages queued by entry points, sent with the next step.
    outbox: Vec<Outgoing>,
}

#[derive(Clone, Copy, Debug)]
struct HeardRequest {
    chain: RobotId,
    size: usize,
    at: DVec2,
    range: f64,
}

#[derive(Clone, Debug)]
enum Role {
    Idle,
    Available,
    Answered {
        chain: RobotId,
        waiter: RobotId,
        since: f64,
    },
    Approaching(Box<Approach>),
    Waiting(Wait),
    Passive {
        welcoming: Option<Welcoming>,
    },
    Snakebot(Gait),
}

/// A waiting robot's progress.
#[derive(Clone, Debug)]
struct Wait {
    stage: WaitStage,
    /// Robots that answered, with the strength of their answer, strongest kept.
    candidates: Vec<(RobotId, f64)>,
}

#[derive(Clone, Copy, Debug)]
enum WaitStage {
    /// The initiator turns east first, so the Snakebot faces along the corridor;
    /// `lead_out` tells whether it has yet to drive east.
    Facing { lead_out: bool },
    /// It drives east until `until`, steering round what its IR rays see, so that
    /// the chain, which grows west behind it, has room; then it faces east again.
    LeadingOut { until: f64 },
    /// Request number `attempt` sent; collecting answers until `until`.
    Requesting { until: f64, attempt: usize },
    /// Guiding the chosen docker.
    Guiding {
        docker: RobotId,
        since: f64,
        heard: f64,
        next_guide: f64,
    },
}

/// A waiting robot that got a dock keeps welcoming until the new tail's request
/// shows that the welcome arrived.
#[derive(Clone, Copy, Debug)]
struct Welcoming {
    docker: RobotId,
    id: usize,
    next: f64,
}

impl Docking {
    /// A robot outside the protocol (idle).
    pub fn new(params: DockingParams, me: RobotId) -> Self {
        Self {
            params,
            me,
            chain: None,
            module_id: None,
            chain_size: 0,
            role: Role::Idle,
            requests: BTreeMap::new(),
            next_chain_broadcast: 0.0,
            shunned: Vec::new(),
            given_up_by: Vec::new(),
            failed_dockers: 0,
            front_released: false,
            outbox: Vec::new(),
        }
    }

    /// The protocol's parameters.
    pub fn params(&self) -> &DockingParams {
        &self.params
    }

    /// Where the robot stands in the protocol.
    pub fn phase(&self) -> Phase {
        match self.role {
            Role::Idle => Phase::Idle,
            Role::Available => Phase::Available,
            Role::Answered { .. } => Phase::Answered,
            Role::Approaching(_) => Phase::Approaching,
            Role::Waiting(_) => Phase::Waiting,
            Role::Passive { .. } => Phase::Passive,
            Role::Snakebot(_) => Phase::Snakebot,
        }
    }

    /// The behaviour state (§4) the protocol puts the robot in, or `None` when idle
    /// (the policy's own state, swarming).
    pub fn state(&self) -> Option<State> {
        match self.role {
            Role::Idle => None,
            Role::Available | Role::Answered { .. } | Role::Approaching(_) => {
                Some(State::ReadyToJoin)
            }
            Role::Waiting(_) | Role::Passive { .. } if self.is_head() => Some(State::Initiating),
            Role::Waiting(_) | Role::Passive { .. } => Some(State::Docked),
            Role::Snakebot(_) => Some(State::Snakebot),
        }
    }

    /// The chain the robot belongs to, named by its head.
    pub fn chain(&self) -> Option<RobotId> {
        self.chain
    }

    /// The robot's module ID in its chain, counted from the head (0).
    pub fn module_id(&self) -> Option<usize> {
        self.module_id
    }

    /// Whether the robot heads a chain (an initiator alone included).
    pub fn is_head(&self) -> bool {
        self.module_id == Some(0)
    }

    /// The number of modules in the robot's chain as it knows it; 0 outside a
    /// chain. Exact at the head and at the tail.
    pub fn chain_size(&self) -> usize {
        self.chain_size
    }

    /// The gait, once the Snakebot moves.
    pub fn gait(&self) -> Option<&Gait> {
        match &self.role {
            Role::Snakebot(g) => Some(g),
            _ => None,
        }
    }

    /// Where an approaching docker believes the waiting robot is, in its own
    /// odometry frame, once the estimate is trusted.
    pub fn target_estimate(&self) -> Option<DVec2> {
        match &self.role {
            Role::Approaching(a) => a.target,
            _ => None,
        }
    }

    /// Whether the protocol drives the wheels this step (otherwise the policy does,
    /// e.g. by swarming).
    pub fn controls_motion(&self) -> bool {
        !matches!(
            self.role,
            Role::Idle | Role::Available | Role::Answered { .. }
        )
    }

    /// Starts a reconfiguration with this robot as the head (state 3): it turns
    /// east, then asks for dockers. Any engagement or chain it had is left first.
    pub fn initiate(&mut self, time: f64) {
        self.leave();
        self.chain = Some(self.me);
        self.module_id = Some(0);
        self.chain_size = 1;
        self.failed_dockers = 0;
        self.next_chain_broadcast = time;
        self.role = Role::Waiting(Wait {
            stage: WaitStage::Facing { lead_out: true },
            candidates: Vec::new(),
        });
    }

    /// Makes an idle robot available to answer requests (state 2). Does nothing in
    /// any other phase.
    pub fn make_available(&mut self) {
        if matches!(self.role, Role::Idle) {
            self.role = Role::Available;
        }
    }

    /// Leaves whatever the robot is part of: a chain (its front connector is
    /// released and `Left` broadcast), a request (its repliers and docker are
    /// released) or an engagement as docker. The robot ends idle; the messages go out
    /// with the next step.
    pub fn leave(&mut self) {
        let role = std::mem::replace(&mut self.role, Role::Idle);
        let release = |chain| Message::Release { chain };
        match role {
            Role::Answered { chain, waiter, .. } => self.queue(Some(waiter), release(chain)),
            Role::Approaching(a) => self.queue(Some(a.waiter), release(a.chain)),
            Role::Waiting(w) => {
                let chain = self.chain.unwrap_or(self.me);
                let mut released: Vec<RobotId> = w.candidates.iter().map(|c| c.0).collect();
                if let WaitStage::Guiding { docker, .. } = w.stage {
                    released.push(docker);
                }
                released.sort_unstable();
                released.dedup();
                for r in released {
                    self.queue(Some(r), release(chain));
                }
            }
            _ => {}
        }
        if let (Some(chain), Some(id)) = (self.chain, self.module_id) {
            self.queue(None, Message::Left { chain, id });
        }
        self.chain = None;
        self.module_id = None;
        self.chain_size = 0;
        self.front_released = false;
    }

    /// Runs one control step: reads the inbox, moves the protocol on, and writes
    /// wheels (when [`Self::controls_motion`]), connector, actuators and messages into
    /// `a`. Returns what happened that the policy should know.
    pub fn step(&mut self, p: &Perception, a: &mut Actuation) -> Option<DockingEvent> {
        self.remember_requests(p);
        let mut event = self.hear_chain_news(p);
        let role = std::mem::replace(&mut self.role, Role::Idle);
        let (role, e) = match role {
            Role::Idle => (Role::Idle, None),
            Role::Available => self.step_available(p),
            Role::Answered {
                chain,
                waiter,
                since,
            } => self.step_answered(p, chain, waiter, since),
            Role::Approaching(ap) => self.step_approaching(p, a, ap),
            Role::Waiting(w) => self.step_waiting(p, a, w),
            Role::Passive { welcoming } => self.step_passive(p, a, welcoming),
            Role::Snakebot(g) => {
                g.actuate(p.time, p.heading, a);
                (Role::Snakebot(g), None)
            }
        };
        self.role = role;
        event = e.or(event);
        if self.front_released {
            a.front_connector = false;
        }
        self.broadcast_chain_size(p.time);
        a.messages.append(&mut self.outbox);
        event
    }

    fn queue(&mut self, to: Option<RobotId>, message: Message) {
        self.outbox.push(Outgoing { to, message });
    }

    fn range(&self, r: &Received) -> f64 {
        self.params.signal.distance_from(r.strength_dbm)
    }

    /// Every request heard is remembered, so that a docker knows the chain's size
    /// (to steer round it) and has a first range sample from before it was chosen.
    fn remember_requests(&mut self, p: &Perception) {
        for r in p.inbox {
            if let Message::DockRequest { chain, size } = r.message {
                let heard = HeardRequest {
                    chain,
                    size,
                    at: p.odometry.into(),
                    range: self.range(r),
                };
                self.requests.insert(r.from, heard);
            }
        }
    }

    /// What the chain's other modules say: its size (heard by the head) and who left.
    fn hear_chain_news(&mut self, p: &Perception) -> Option<DockingEvent> {
        let mut event = None;
        let mine = self.chain?;
        for r in p.inbox {
            match r.message {
                Message::DockRequest { chain, size } if chain == mine && self.is_head() => {
                    self.chain_size = size;
                }
                Message::Left { chain, id } if chain == mine && Some(id) != self.module_id => {
                    if self.module_id == Some(id + 1) {
                        self.front_released = true;
                    }
                    if self.module_id.is_some_and(|m| m < id) {
                        self.chain_size = self.chain_size.min(id);
                        if let Role::Snakebot(g) = &mut self.role {
                            g.set_size(self.chain_size);
                        }
                    }
                    event = Some(DockingEvent::ModuleLeft { chain, id });
                }
                _ => {}
            }
        }
        event
    }

    /// The head tells everyone in range how big its chain is (`largestModuleSize`).
    fn broadcast_chain_size(&mut self, time: f64) {
        let heading_a_chain = self.is_head()
            && matches!(
                self.role,
                Role::Waiting(_) | Role::Passive { .. } | Role::Snakebot(_)
            );
        if heading_a_chain && time >= self.next_chain_broadcast {
            let message = Message::ChainSize {
                chain: self.me,
                size: self.chain_size,
            };
            self.queue(None, message);
            self.next_chain_broadcast = time + self.params.spec.chain_broadcast_interval;
        }
    }

    // ---- Passive module --------------------------------------------------------------

    fn step_passive(
        &mut self,
        p: &Perception,
        a: &mut Actuation,
        mut welcoming: Option<Welcoming>,
    ) -> (Role, Option<DockingEvent>) {
        hold_still(a, !self.is_head());
        let chain = self.chain.unwrap_or(self.me);
        for r in p.inbox {
            match r.message {
                Message::Start { chain: c, size, t0 } if c == chain => {
                    // The start left its sender one control step ago, at its timer's 0.
                    let clock_offset = t0 + self.params.control_step - p.time;
                    let id = self.module_id.unwrap_or(0);
                    self.chain_size = size;
                    let gait = Gait::new(self.params.gait.clone(), id, size, t0, clock_offset);
                    gait.actuate(p.time, p.heading, a);
                    return (
                        Role::Snakebot(gait),
                        Some(DockingEvent::Started { chain, id, size }),
                    );
                }
                Message::DockRequest { chain: c, .. }
                    if c == chain && welcoming.is_some_and(|w| w.docker == r.from) =>
                {
                    welcoming = None;
                }
                _ => {}
            }
        }
        if !p.rear_docked {
            // The module behind is gone: a docker that gave up after its catch, or
            // a tail that left. This one is the tail again and asks for dockers;
            // staying passive left the chain waiting for the rest of the trial.
            self.chain_size = self.module_id.unwrap_or(0) + 1;
            return (Role::Waiting(self.request(p.time)), None);
        }
        if let Some(w) = &mut welcoming
            && p.time >= w.next
        {
            self.outbox.push(Outgoing {
                to: Some(w.docker),
                message: Message::Welcome { chain, id: w.id },
            });
            w.next = p.time + self.params.spec.guide_interval;
        }
        (Role::Passive { welcoming }, None)
    }
}

/// An addressed guide in the inbox, from `from` if given: (sender, chain, heading).
fn guide_in(inbox: &[Received], from: Option<RobotId>) -> Option<(RobotId, RobotId, f64)> {
    inbox.iter().find_map(|r| match r.message {
        Message::Guide { chain, heading } if r.addressed && from.is_none_or(|f| f == r.from) => {
            Some((r.from, chain, heading))
        }
        _ => None,
    })
}

fn released_by(inbox: &[Received], waiter: RobotId) -> bool {
    inbox
        .iter()
        .any(|r| r.addressed && r.from == waiter && matches!(r.message, Message::Release { .. }))
}

fn add_candidate(candidates: &mut Vec<(RobotId, f64)>, from: RobotId, strength: f64) {
    match candidates.iter_mut().find(|c| c.0 == from) {
        Some(c) => c.1 = strength,
        None => candidates.push((from, strength)),
    }
}

/// The candidate with the strongest signal, the closest; ties go to the lower address.
fn strongest(candidates: &[(RobotId, f64)]) -> Option<RobotId> {
    candidates
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
        .map(|c| c.0)
}

fn hold_still(a: &mut Actuation, front: bool) {
    a.left = 0.0;
    a.right = 0.0;
    a.pitch = 0.0;
    a.front_connector = front;
}

/// Wheel rim speeds for moving at `forward` m/s while turning at `turn` rad/s,
/// scaled down together when a wheel would exceed the top speed, so the path's
/// curvature is kept.
fn set_wheels(a: &mut Actuation, params: &DockingParams, forward: f64, turn: f64) {
    let half = turn * params.wheel_track / 2.0;
    let (l, r) = (forward - half, forward + half);
    let scale = (l.abs().max(r.abs()) / params.max_speed).max(1.0);
    a.left = l / scale;
    a.right = r / scale;
}
