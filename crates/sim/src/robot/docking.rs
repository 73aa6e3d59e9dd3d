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

use std::collections::{BTreeMap, VecDeque};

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
    at: [f64; 2],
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
    pub fn target_estimate(&self) -> Option<[f64; 2]> {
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
                    at: p.odometry,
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

    // ---- Available robot and docker -------------------------------------------------

    fn step_available(&mut self, p: &Perception) -> (Role, Option<DockingEvent>) {
        // A guide straight away (a waiting robot that falls back on an earlier
        // replier) is as good as being chosen after an answer.
        if let Some((waiter, chain, heading)) = guide_in(p.inbox, None) {
            return self.engage(p, waiter, chain, heading);
        }
        let request = p.inbox.iter().find_map(|r| match r.message {
            Message::DockRequest { chain, .. } if !r.addressed => Some((r.from, chain)),
            _ => None,
        });
        match request {
            Some((waiter, chain)) => {
                self.queue(Some(waiter), Message::DockReply { chain });
                (
                    Role::Answered {
                        chain,
                        waiter,
                        since: p.time,
                    },
                    None,
                )
            }
            None => (Role::Available, None),
        }
    }

    fn step_answered(
        &mut self,
        p: &Perception,
        chain: RobotId,
        waiter: RobotId,
        since: f64,
    ) -> (Role, Option<DockingEvent>) {
        self.turn_away_other_guides(p, waiter);
        if let Some((_, chain, heading)) = guide_in(p.inbox, Some(waiter)) {
            return self.engage(p, waiter, chain, heading);
        }
        let released = released_by(p.inbox, waiter);
        let forgotten =
            p.time - since > self.params.spec.reply_window + self.params.spec.silence_timeout;
        if released || forgotten {
            return (Role::Available, Some(DockingEvent::Disengaged { chain }));
        }
        (
            Role::Answered {
                chain,
                waiter,
                since,
            },
            None,
        )
    }

    /// A robot engaged with one waiting robot tells any other that guides it that it
    /// is not coming, so that one picks another docker at once.
    fn turn_away_other_guides(&mut self, p: &Perception, waiter: RobotId) {
        for r in p.inbox {
            if let Message::Guide { chain, .. } = r.message
                && r.addressed
                && r.from != waiter
            {
                self.queue(Some(r.from), Message::Release { chain });
            }
        }
    }

    fn engage(
        &mut self,
        p: &Perception,
        waiter: RobotId,
        chain: RobotId,
        heading: f64,
    ) -> (Role, Option<DockingEvent>) {
        let mut ap = Approach::new(chain, waiter, heading, p.time);
        if let Some(h) = self.requests.get(&waiter).filter(|h| h.chain == chain) {
            ap.chain_size = h.size;
            ap.samples.add(h.at, h.range);
        }
        if let Some(r) = p.inbox.iter().find(|r| r.from == waiter) {
            ap.samples.add(p.odometry, self.range(r));
        }
        self.queue(Some(waiter), Message::DockReply { chain });
        (
            Role::Approaching(Box::new(ap)),
            Some(DockingEvent::Engaged { chain }),
        )
    }

    fn step_approaching(
        &mut self,
        p: &Perception,
        a: &mut Actuation,
        mut ap: Box<Approach>,
    ) -> (Role, Option<DockingEvent>) {
        let (chain, waiter) = (ap.chain, ap.waiter);
        self.turn_away_other_guides(p, waiter);
        for r in p.inbox.iter().filter(|r| r.from == waiter) {
            ap.heard = p.time;
            ap.samples.add(p.odometry, self.range(r));
            ap.last_range = Some(self.range(r));
            match r.message {
                Message::Guide { heading, .. } => ap.heading = heading,
                Message::Release { .. } if r.addressed => {
                    return (Role::Available, Some(DockingEvent::Disengaged { chain }));
                }
                Message::Welcome { chain, id } if r.addressed && p.front_docked => {
                    return self.join(p, a, chain, id);
                }
                _ => {}
            }
        }
        let silent = p.time - ap.heard > self.params.spec.silence_timeout;
        let unwelcomed = ap
            .docked_since
            .is_some_and(|t| p.time - t > self.params.spec.silence_timeout);
        if silent || unwelcomed {
            self.queue(Some(waiter), Message::Release { chain });
            return (Role::Available, Some(DockingEvent::Disengaged { chain }));
        }
        if p.time >= ap.next_keepalive {
            self.queue(Some(waiter), Message::DockReply { chain });
            ap.next_keepalive = p.time + self.params.spec.guide_interval;
        }
        ap.drive(&self.params, p, a);
        (Role::Approaching(ap), None)
    }

    /// Welcomed after a dock: this robot is now the tail and asks for the next one.
    fn join(
        &mut self,
        p: &Perception,
        a: &mut Actuation,
        chain: RobotId,
        id: usize,
    ) -> (Role, Option<DockingEvent>) {
        self.chain = Some(chain);
        self.module_id = Some(id);
        self.chain_size = id + 1;
        self.failed_dockers = 0;
        let wait = self.request(p.time);
        hold_still(a, true);
        (
            Role::Waiting(wait),
            Some(DockingEvent::Docked { chain, id }),
        )
    }

    // ---- Waiting robot ---------------------------------------------------------------

    fn request(&mut self, time: f64) -> Wait {
        self.request_attempt(time, 1)
    }

    fn request_attempt(&mut self, time: f64, attempt: usize) -> Wait {
        let chain = self.chain.unwrap_or(self.me);
        self.queue(
            None,
            Message::DockRequest {
                chain,
                size: self.chain_size,
            },
        );
        let until = time + self.params.spec.reply_window;
        Wait {
            stage: WaitStage::Requesting { until, attempt },
            candidates: Vec::new(),
        }
    }

    fn step_waiting(
        &mut self,
        p: &Perception,
        a: &mut Actuation,
        mut w: Wait,
    ) -> (Role, Option<DockingEvent>) {
        let chain = self.chain.unwrap_or(self.me);
        hold_still(a, !self.is_head());
        let docker = match w.stage {
            WaitStage::Guiding { docker, .. } => Some(docker),
            _ => None,
        };
        for r in p.inbox.iter().filter(|r| r.addressed) {
            match r.message {
                Message::DockReply { chain: c }
                    if c == chain
                        && !self.shunned.iter().any(|s| s.0 == r.from && s.1 > p.time) =>
                {
                    let known = w.candidates.iter().any(|c| c.0 == r.from);
                    add_candidate(&mut w.candidates, r.from, r.strength_dbm);
                    if let WaitStage::Guiding { docker, heard, .. } = &mut w.stage {
                        if *docker == r.from {
                            *heard = p.time;
                        } else if !known {
                            // A late replier is released at once like the others
                            // not chosen, and kept as a fallback.
                            self.queue(Some(r.from), Message::Release { chain });
                        }
                    }
                }
                Message::Release { chain: c } if c == chain && Some(r.from) == docker => {
                    w.candidates.retain(|c| c.0 != r.from);
                    return (Role::Waiting(self.choose_docker(p.time, w)), None);
                }
                _ => {}
            }
        }
        match w.stage {
            WaitStage::Facing { lead_out } => {
                let error = wrap_angle(0.0 - p.heading);
                if error.abs() < 2f64.to_radians() {
                    w = if lead_out {
                        let until = p.time + self.params.spec.lead_out;
                        Wait {
                            stage: WaitStage::LeadingOut { until },
                            ..w
                        }
                    } else {
                        self.request(p.time)
                    };
                } else {
                    let turn = (4.0 * error).clamp(-2.0, 2.0);
                    set_wheels(a, &self.params, 0.0, turn);
                }
                (Role::Waiting(w), None)
            }
            WaitStage::LeadingOut { until } => {
                // A way east that is blocked is where the Snakebot is needed: the
                // chain grows there, where the swarm has piled up.
                if p.time >= until || self.blocked_ahead(p) {
                    w.stage = WaitStage::Facing { lead_out: false };
                } else {
                    // Turn away from the nearer side that an IR ray sees; with
                    // nothing seen, head east.
                    let (left, right) =
                        ir_closeness(p.ir, &self.params.ir_angles, self.params.avoid_distance);
                    if left + right > 0.0 {
                        let turn = if left > right { -2.0 } else { 2.0 };
                        set_wheels(a, &self.params, 0.0, turn);
                    } else {
                        let error = wrap_angle(0.0 - p.heading);
                        set_wheels(a, &self.params, self.params.max_speed, 4.0 * error);
                    }
                }
                (Role::Waiting(w), None)
            }
            WaitStage::Requesting { until, attempt } if p.time >= until => {
                self.requests_ended(p, w, attempt)
            }
            WaitStage::Requesting { .. } => (Role::Waiting(w), None),
            WaitStage::Guiding {
                docker,
                since,
                heard,
                next_guide,
            } => {
                if p.rear_docked {
                    return self.welcome(p, docker);
                }
                let silent = p.time - heard > self.params.spec.silence_timeout;
                let slow = p.time - since > self.params.spec.dock_timeout;
                if silent || slow {
                    self.queue(Some(docker), Message::Release { chain });
                    w.candidates.retain(|c| c.0 != docker);
                    self.shunned.retain(|s| s.1 > p.time);
                    self.shunned
                        .push((docker, p.time + self.params.spec.dock_timeout));
                    self.failed_dockers += 1;
                    if self.failed_dockers >= self.params.spec.request_attempts {
                        let nobody = Wait {
                            candidates: Vec::new(),
                            ..w
                        };
                        return self.requests_ended(p, nobody, self.params.spec.request_attempts);
                    }
                    return (Role::Waiting(self.choose_docker(p.time, w)), None);
                }
                if p.time >= next_guide {
                    self.queue(
                        Some(docker),
                        Message::Guide {
                            chain,
                            heading: p.heading,
                        },
                    );
                    let next_guide = p.time + self.params.spec.guide_interval;
                    w.stage = WaitStage::Guiding {
                        docker,
                        since,
                        heard,
                        next_guide,
                    };
                }
                (Role::Waiting(w), None)
            }
        }
    }

    /// Whether, facing east, both central IR rays see something close: a wall
    /// across the way rather than a robot or a corner to one side.
    fn blocked_ahead(&self, p: &Perception) -> bool {
        let facing_east = wrap_angle(p.heading).abs() < 0.35;
        let mut central = self
            .params
            .ir_angles
            .iter()
            .zip(p.ir)
            .filter(|(angle, _)| angle.abs() < 0.35);
        facing_east && central.all(|(_, d)| d.is_some_and(|d| d < self.params.avoid_distance))
    }

    /// The reply window closed: guide the closest replier, or, with nobody, ask
    /// again, and after the last attempt give up (a lone head) or start the
    /// Snakebot (a tail).
    fn requests_ended(
        &mut self,
        p: &Perception,
        w: Wait,
        attempt: usize,
    ) -> (Role, Option<DockingEvent>) {
        if !w.candidates.is_empty() {
            let chain = self.chain.unwrap_or(self.me);
            let chosen = strongest(&w.candidates);
            for &(other, _) in w.candidates.iter().filter(|c| Some(c.0) != chosen) {
                self.queue(Some(other), Message::Release { chain });
            }
            return (Role::Waiting(self.choose_docker(p.time, w)), None);
        }
        if attempt < self.params.spec.request_attempts {
            return (
                Role::Waiting(self.request_attempt(p.time, attempt + 1)),
                None,
            );
        }
        if self.chain_size <= 1 {
            self.chain = None;
            self.module_id = None;
            self.chain_size = 0;
            return (Role::Idle, Some(DockingEvent::GaveUp));
        }
        let (chain, id, size) = (
            self.chain.unwrap_or(self.me),
            self.module_id.unwrap_or(0),
            self.chain_size,
        );
        self.queue(
            None,
            Message::Start {
                chain,
                size,
                t0: p.time,
            },
        );
        let gait = Gait::new(self.params.gait.clone(), id, size, p.time, 0.0);
        (
            Role::Snakebot(gait),
            Some(DockingEvent::Started { chain, id, size }),
        )
    }

    /// Guides the strongest remaining candidate, or asks again when none is left.
    fn choose_docker(&mut self, time: f64, w: Wait) -> Wait {
        let Some(docker) = strongest(&w.candidates) else {
            return self.request(time);
        };
        // The first guide goes out at once (next_guide = now).
        let stage = WaitStage::Guiding {
            docker,
            since: time,
            heard: time,
            next_guide: time,
        };
        Wait {
            stage,
            candidates: w.candidates,
        }
    }

    fn welcome(&mut self, p: &Perception, docker: RobotId) -> (Role, Option<DockingEvent>) {
        // The other candidates were released when the docker was chosen.
        let chain = self.chain.unwrap_or(self.me);
        let id = self.module_id.unwrap_or(0) + 1;
        self.chain_size = self.chain_size.max(id + 1);
        self.queue(Some(docker), Message::Welcome { chain, id });
        let welcoming = Welcoming {
            docker,
            id,
            next: p.time + self.params.spec.guide_interval,
        };
        (
            Role::Passive {
                welcoming: Some(welcoming),
            },
            Some(DockingEvent::Recruited { id }),
        )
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
            welcoming = None;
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

// ---- The docking approach -------------------------------------------------------------

/// A docker's drive to the waiting robot's rear connector.
#[derive(Clone, Debug)]
struct Approach {
    chain: RobotId,
    waiter: RobotId,
    /// The waiting robot's heading, from its guides.
    heading: f64,
    /// Modules in the waiting robot's chain, to steer round it.
    chain_size: usize,
    samples: Trilateration,
    /// The waiting robot's centre in this robot's odometry frame, once trusted.
    target: Option<[f64; 2]>,
    last_range: Option<f64>,
    stage: Stage,
    heard: f64,
    next_keepalive: f64,
    docked_since: Option<f64>,
    /// Steering round an obstacle: turn direction, end of the turn, end of the
    /// straight run past it.
    detour: Option<(f64, f64, f64)>,
}

#[derive(Clone, Copy, Debug)]
enum Stage {
    /// Driving an S-shaped path to give the trilateration a baseline.
    Localising { since: f64 },
    /// Driving to the standoff point behind the waiting robot.
    ToStandoff,
    /// At the standoff point, turning to the waiting robot's heading.
    Align,
    /// Creeping straight in with the connector on; the best range so far and when.
    Final { since: f64, best: f64, best_at: f64 },
    /// Reversing away after a missed dock, until the given time.
    BackOff { until: f64 },
}

/// Creeping speed of the final straight approach, m/s: slow enough for the IR
/// centring to act; the electromagnet's 3 cm reach forgives the rest.
const CREEP: f64 = 0.1;
/// Speed over the last 5 cm to the standoff point, m/s.
const ARRIVE: f64 = 0.08;
/// Lateral clearance kept from the waiting chain's axis when steering round it, metres.
const CHAIN_CLEARANCE: f64 = 0.10;

impl Approach {
    fn new(chain: RobotId, waiter: RobotId, heading: f64, time: f64) -> Self {
        Self {
            chain,
            waiter,
            heading,
            chain_size: 1,
            samples: Trilateration::new(40, 0.01),
            target: None,
            last_range: None,
            stage: Stage::Localising { since: time },
            heard: time,
            next_keepalive: time,
            docked_since: None,
            detour: None,
        }
    }

    fn axis(&self) -> ([f64; 2], [f64; 2]) {
        let u = [self.heading.cos(), self.heading.sin()];
        (u, [-u[1], u[0]])
    }

    /// The docked position: one diameter behind the waiting robot's centre.
    fn dock_point(&self, params: &DockingParams, target: [f64; 2]) -> [f64; 2] {
        let (u, _) = self.axis();
        sub(target, scale(u, params.diameter))
    }

    fn standoff_point(&self, params: &DockingParams, target: [f64; 2]) -> [f64; 2] {
        let (u, _) = self.axis();
        sub(target, scale(u, params.diameter + params.spec.standoff))
    }

    fn drive(&mut self, params: &DockingParams, p: &Perception, a: &mut Actuation) {
        a.front_connector = false;
        if p.front_docked {
            self.docked_since.get_or_insert(p.time);
            hold_still(a, true);
            return;
        }
        self.docked_since = None;
        if let Some(t) = self.samples.estimate() {
            self.target = Some(t);
        }
        let me = p.odometry;
        let stage = self.stage;
        self.stage = match (stage, self.target) {
            (Stage::Localising { since }, None) => {
                // Alternate arcs every 3 s: an S path, never a straight line.
                let side = if ((p.time - since) / 3.0).floor() as i64 % 2 == 0 {
                    1.0
                } else {
                    -1.0
                };
                self.avoiding_or(params, p, a, |a| set_wheels(a, params, 0.1, 1.0 * side));
                stage
            }
            (Stage::Localising { .. }, Some(_)) => Stage::ToStandoff,
            (_, None) => Stage::Localising { since: p.time },
            (Stage::ToStandoff, Some(t)) => self.drive_to_standoff(params, p, a, t),
            (Stage::Align, Some(t)) => {
                if distance(me, self.standoff_point(params, t)) > 0.03 {
                    Stage::ToStandoff
                } else {
                    let error = wrap_angle(self.heading - p.heading);
                    set_wheels(a, params, 0.0, (4.0 * error).clamp(-1.5, 1.5));
                    if error.abs() < 5f64.to_radians() {
                        Stage::Final {
                            since: p.time,
                            best: f64::INFINITY,
                            best_at: p.time,
                        }
                    } else {
                        Stage::Align
                    }
                }
            }
            (
                Stage::Final {
                    since,
                    best,
                    best_at,
                },
                Some(t),
            ) => self.final_approach(params, p, a, t, since, best, best_at),
            (Stage::BackOff { until }, Some(_)) => {
                set_wheels(a, params, -0.05, 0.0);
                if p.time >= until {
                    Stage::ToStandoff
                } else {
                    stage
                }
            }
        };
    }

    /// Drives round the waiting chain (planned) and round anything else the IR rays
    /// see (reactive) to the standoff point.
    fn drive_to_standoff(
        &mut self,
        params: &DockingParams,
        p: &Perception,
        a: &mut Actuation,
        target: [f64; 2],
    ) -> Stage {
        let standoff = self.standoff_point(params, target);
        if distance(p.odometry, standoff) < 0.01 {
            a.left = 0.0;
            a.right = 0.0;
            return Stage::Align;
        }
        let waypoint = self.waypoint(params, p.odometry, target);
        let near_goal = distance(p.odometry, standoff) < 0.05;
        let speed = if near_goal { ARRIVE } else { params.max_speed };
        self.avoiding_or(params, p, a, |a| go_to(a, params, p, waypoint, speed));
        Stage::ToStandoff
    }

    /// The next point to drive to: the standoff point when the way is clear of the
    /// chain, else the corner beside and behind the chain on this robot's side, else
    /// a point straight out to that side.
    fn waypoint(&self, params: &DockingParams, me: [f64; 2], target: [f64; 2]) -> [f64; 2] {
        let standoff = self.standoff_point(params, target);
        let (u, n) = self.axis();
        let length = (self.chain_size.max(1) - 1) as f64 * params.diameter;
        let chain = (target, add(target, scale(u, length)));
        let reach = params.diameter + CHAIN_CLEARANCE * 0.5;
        let blocked = |to: [f64; 2]| segment_distance((me, to), chain) < reach;
        if !blocked(standoff) {
            return standoff;
        }
        let offset = sub(me, target);
        let side = if dot(offset, n) >= 0.0 { 1.0 } else { -1.0 };
        let out = params.diameter + CHAIN_CLEARANCE;
        let corner = add(standoff, scale(n, side * out));
        if !blocked(corner) {
            return corner;
        }
        let along = dot(offset, u);
        add(target, add(scale(u, along), scale(n, side * (out + 0.02))))
    }

    #[allow(clippy::too_many_arguments)]
    fn final_approach(
        &mut self,
        params: &DockingParams,
        p: &Perception,
        a: &mut Actuation,
        target: [f64; 2],
        since: f64,
        mut best: f64,
        mut best_at: f64,
    ) -> Stage {
        let (u, n) = self.axis();
        let rel = sub(p.odometry, self.dock_point(params, target));
        let (behind, lateral) = (-dot(rel, u), dot(rel, n));
        let range = self.last_range.unwrap_or(f64::INFINITY);
        if range < best - 0.003 {
            best = range;
            best_at = p.time;
        }
        let overshot = behind < -0.015;
        let off_line = lateral.abs() > 0.04;
        let stalled = p.time - best_at > 3.0;
        let too_long = p.time - since > 2.0 * (params.spec.standoff + 0.05) / CREEP;
        if overshot || off_line || stalled || too_long {
            return Stage::BackOff {
                until: p.time + 1.5,
            };
        }
        // Aim back onto the line behind the rear connector, then refine with the two
        // central IR rays, which see the waiting robot's shell near the end.
        let correction = (-lateral).atan2(behind.max(0.05)).clamp(-0.3, 0.3);
        let mut turn = 4.0 * wrap_angle(self.heading + correction - p.heading);
        turn += self.ir_centring(params, p);
        a.front_connector = true;
        set_wheels(a, params, CREEP, turn.clamp(-1.0, 1.0));
        Stage::Final {
            since,
            best,
            best_at,
        }
    }

    /// A turn rate toward the side whose central IR ray sees the target nearer.
    fn ir_centring(&self, params: &DockingParams, p: &Perception) -> f64 {
        let central = |left: bool| {
            params
                .ir_angles
                .iter()
                .zip(p.ir)
                .filter(|(angle, _)| angle.abs() < 0.35 && (**angle > 0.0) == left)
                .filter_map(|(_, d)| *d)
                .fold(f64::INFINITY, f64::min)
        };
        let (left, right) = (central(true), central(false));
        if left.is_finite() && right.is_finite() {
            (8.0 * (right - left)).clamp(-0.3, 0.3)
        } else {
            0.0
        }
    }

    /// Subsumption: steering round what the IR rays see overrides `drive`. The
    /// robot turns away until clear, then runs straight on for a second, so it gets
    /// past the obstacle instead of turning straight back into it.
    fn avoiding_or(
        &mut self,
        params: &DockingParams,
        p: &Perception,
        a: &mut Actuation,
        drive: impl FnOnce(&mut Actuation),
    ) {
        let (left, right) = ir_closeness(p.ir, &params.ir_angles, params.avoid_distance);
        if left > 0.0 || right > 0.0 {
            let dir = match self.detour {
                Some((dir, _, _)) => dir,
                None if left > right => -1.0,
                None => 1.0,
            };
            self.detour = Some((dir, p.time + 0.3, p.time + 1.3));
        }
        match self.detour {
            Some((dir, turn_until, _)) if p.time < turn_until => {
                set_wheels(a, params, 0.0, 2.0 * dir)
            }
            Some((_, _, run_until)) if p.time < run_until => {
                set_wheels(a, params, params.max_speed, 0.0)
            }
            _ => {
                self.detour = None;
                drive(a);
            }
        }
    }
}

/// Go-to-point: turn on the spot when the point is well off to a side, else drive
/// at it while steering, slowing down on arrival.
fn go_to(a: &mut Actuation, params: &DockingParams, p: &Perception, point: [f64; 2], speed: f64) {
    let d = sub(point, p.odometry);
    let error = wrap_angle(d[1].atan2(d[0]) - p.heading);
    let turn = (4.0 * error).clamp(-2.0, 2.0);
    let forward = if error.abs() > 0.6 {
        0.0
    } else {
        speed.min(norm(d)) * error.cos()
    };
    set_wheels(a, params, forward, turn);
}

// ---- Trilateration ---------------------------------------------------------------------

/// Range-only localisation of a fixed point from (position, range) samples taken
/// while moving: a linear least-squares solve of the differenced range equations,
/// refined by Gauss-Newton on the ranges themselves. Only the latest `capacity`
/// samples are kept, so a target that was nudged is found again.
#[derive(Clone, Debug)]
pub struct Trilateration {
    samples: VecDeque<([f64; 2], f64)>,
    capacity: usize,
    min_spread: f64,
}

impl Trilateration {
    /// Keeps up to `capacity` samples; trusts an estimate only when the sample
    /// positions spread at least `min_spread` metres (standard deviation) in their
    /// narrowest direction, since collinear samples cannot tell the target from its
    /// mirror image.
    pub fn new(capacity: usize, min_spread: f64) -> Self {
        Self {
            samples: VecDeque::with_capacity(capacity),
            capacity: capacity.max(3),
            min_spread,
        }
    }

    /// Adds the range measured at odometry position `at`.
    pub fn add(&mut self, at: [f64; 2], range: f64) {
        if self.samples.len() == self.capacity {
            self.samples.pop_front();
        }
        self.samples.push_back((at, range));
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether no sample is held.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The narrowest spread of the sample positions, metres (the square root of the
    /// smaller eigenvalue of their covariance).
    pub fn spread(&self) -> f64 {
        let (_, cov) = self.moments();
        let (a, b, c) = (cov[0], cov[1], cov[2]);
        let smaller = (a + c) / 2.0 - (((a - c) / 2.0).powi(2) + b * b).sqrt();
        smaller.max(0.0).sqrt()
    }

    /// The target's position, or `None` while the samples are too few or too nearly
    /// collinear, or do not agree with any single point.
    pub fn estimate(&self) -> Option<[f64; 2]> {
        if self.samples.len() < 3 || self.spread() < self.min_spread {
            return None;
        }
        let mut c = self.linear_solve()?;
        for _ in 0..5 {
            c = self.gauss_newton_step(c)?;
        }
        let n = self.samples.len() as f64;
        let rms = (self
            .samples
            .iter()
            .map(|(p, r)| (distance(*p, c) - r).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
        (rms < 0.03).then_some(c)
    }

    /// Mean position and covariance (xx, xy, yy) of the samples.
    fn moments(&self) -> ([f64; 2], [f64; 3]) {
        let n = self.samples.len().max(1) as f64;
        let mean = self
            .samples
            .iter()
            .fold([0.0; 2], |m, (p, _)| add(m, scale(*p, 1.0 / n)));
        let mut cov = [0.0; 3];
        for (p, _) in &self.samples {
            let d = sub(*p, mean);
            cov[0] += d[0] * d[0] / n;
            cov[1] += d[0] * d[1] / n;
            cov[2] += d[1] * d[1] / n;
        }
        (mean, cov)
    }

    /// `|p_i - c|^2 = r_i^2`, minus its mean over the samples, is linear in `c`:
    /// `2 (p_i - mean p) . c = (|p_i|^2 - mean |p|^2) - (r_i^2 - mean r^2)`.
    fn linear_solve(&self) -> Option<[f64; 2]> {
        let n = self.samples.len() as f64;
        let (mean, _) = self.moments();
        let mean_p2 = self.samples.iter().map(|(p, _)| dot(*p, *p)).sum::<f64>() / n;
        let mean_r2 = self.samples.iter().map(|(_, r)| r * r).sum::<f64>() / n;
        let (mut m, mut rhs) = ([0.0; 3], [0.0; 2]);
        for (p, r) in &self.samples {
            let d = scale(sub(*p, mean), 2.0);
            let b = (dot(*p, *p) - mean_p2) - (r * r - mean_r2);
            m[0] += d[0] * d[0];
            m[1] += d[0] * d[1];
            m[2] += d[1] * d[1];
            rhs[0] += d[0] * b;
            rhs[1] += d[1] * b;
        }
        solve2(m, rhs)
    }

    fn gauss_newton_step(&self, c: [f64; 2]) -> Option<[f64; 2]> {
        let (mut m, mut rhs) = ([0.0; 3], [0.0; 2]);
        for (p, r) in &self.samples {
            let d = sub(c, *p);
            let dist = norm(d).max(1e-6);
            let j = scale(d, 1.0 / dist);
            let residual = dist - r;
            m[0] += j[0] * j[0];
            m[1] += j[0] * j[1];
            m[2] += j[1] * j[1];
            rhs[0] -= j[0] * residual;
            rhs[1] -= j[1] * residual;
        }
        solve2(m, rhs).map(|step| add(c, step))
    }
}

/// Solves the symmetric 2x2 system `[[m0, m1], [m1, m2]] x = rhs`.
fn solve2(m: [f64; 3], rhs: [f64; 2]) -> Option<[f64; 2]> {
    let det = m[0] * m[2] - m[1] * m[1];
    if det.abs() < 1e-12 {
        return None;
    }
    Some([
        (m[2] * rhs[0] - m[1] * rhs[1]) / det,
        (m[0] * rhs[1] - m[1] * rhs[0]) / det,
    ])
}

// ---- The largest module size ---------------------------------------------------------

/// `largestModuleSize` (Table 2): the sizes chain heads broadcast, each forgotten
/// `chain_memory` seconds after it was last heard.
#[derive(Clone, Debug, Default)]
pub struct ModuleSizes {
    memory: f64,
    heard: BTreeMap<RobotId, (usize, f64)>,
}

impl ModuleSizes {
    /// Remembers each chain for `memory` seconds.
    pub fn new(memory: f64) -> Self {
        Self {
            memory,
            heard: BTreeMap::new(),
        }
    }

    /// Takes in this step's chain broadcasts and forgets the expired ones.
    pub fn observe(&mut self, time: f64, inbox: &[Received]) {
        for r in inbox {
            if let Message::ChainSize { chain, size } = r.message {
                self.heard.insert(chain, (size, time));
            }
        }
        let memory = self.memory;
        self.heard.retain(|_, (_, at)| time - *at <= memory);
    }

    /// The largest chain size heard within the memory, 0 when none.
    pub fn largest(&self, time: f64) -> usize {
        self.heard
            .values()
            .filter(|(_, at)| time - *at <= self.memory)
            .map(|(size, _)| *size)
            .max()
            .unwrap_or(0)
    }

    /// The size last heard from `chain`, if still remembered.
    pub fn size_of(&self, chain: RobotId, time: f64) -> Option<usize> {
        self.heard
            .get(&chain)
            .filter(|(_, at)| time - *at <= self.memory)
            .map(|(s, _)| *s)
    }
}

// ---- Plane geometry ------------------------------------------------------------------

fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn scale(a: [f64; 2], k: f64) -> [f64; 2] {
    [a[0] * k, a[1] * k]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn norm(a: [f64; 2]) -> f64 {
    dot(a, a).sqrt()
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    norm(sub(a, b))
}

fn point_segment_distance(p: [f64; 2], (a, b): ([f64; 2], [f64; 2])) -> f64 {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    let t = if len2 > 0.0 {
        (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    distance(p, add(a, scale(ab, t)))
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// The least distance between two segments (0 when they cross).
fn segment_distance(s: ([f64; 2], [f64; 2]), t: ([f64; 2], [f64; 2])) -> f64 {
    let side = |a: [f64; 2], b: [f64; 2], p: [f64; 2]| cross(sub(b, a), sub(p, a));
    let crosses = side(s.0, s.1, t.0) * side(s.0, s.1, t.1) < 0.0
        && side(t.0, t.1, s.0) * side(t.0, t.1, s.1) < 0.0;
    if crosses {
        return 0.0;
    }
    [
        point_segment_distance(s.0, t),
        point_segment_distance(s.1, t),
        point_segment_distance(t.0, s),
        point_segment_distance(t.1, s),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trilateration_finds_a_point_from_noiseless_ranges_on_an_arc() {
        let target = [0.83, -0.41];
        let mut t = Trilateration::new(40, 0.01);
        for k in 0..8 {
            let a = k as f64 * 0.2;
            let at = [0.15 * a.sin(), 0.15 * (1.0 - a.cos())];
            t.add(at, distance(at, target));
        }
        let e = t.estimate().expect("an arc gives geometry");
        assert!(distance(e, target) < 0.01, "{e:?}");
    }

    #[test]
    fn trilateration_refuses_collinear_samples() {
        let target = [0.5, 0.3];
        let mut t = Trilateration::new(40, 0.01);
        for k in 0..10 {
            let at = [k as f64 * 0.03, k as f64 * 0.01];
            t.add(at, distance(at, target));
        }
        assert!(t.spread() < 1e-9);
        assert_eq!(t.estimate(), None);
    }

    #[test]
    fn module_sizes_remember_the_largest_chain_until_it_goes_quiet() {
        let msg = |chain, size| Received {
            from: chain,
            addressed: false,
            message: Message::ChainSize { chain, size },
            strength_dbm: -40.0,
        };
        let mut m = ModuleSizes::new(5.0);
        m.observe(0.0, &[msg(3, 4), msg(7, 2)]);
        assert_eq!(m.largest(0.0), 4);
        m.observe(3.0, &[msg(7, 2)]);
        assert_eq!(m.largest(4.9), 4);
        m.observe(5.5, &[]);
        assert_eq!(m.largest(5.5), 2, "chain 3 went quiet 5.5 s ago");
        assert_eq!(m.size_of(3, 5.5), None);
        m.observe(9.0, &[]);
        assert_eq!(m.largest(9.0), 0);
    }

    #[test]
    fn a_segment_past_the_chain_is_blocked_and_one_beside_it_is_not() {
        let chain = ([0.0, 0.0], [0.3, 0.0]);
        assert_eq!(segment_distance(([0.1, -0.2], [0.1, 0.2]), chain), 0.0);
        assert!((segment_distance(([-0.2, 0.15], [0.5, 0.15]), chain) - 0.15).abs() < 1e-12);
    }
}
