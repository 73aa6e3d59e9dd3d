//! The `assemble` controller: the whole swarm builds one Snakebot and moves with
//! it. One robot, chosen by the world, initiates the reconfiguration; every other
//! robot swarms, ready to join (state 2), until it is chosen and docks. When the
//! tail finds nobody left to answer, the chain starts its gait and keeps it up for
//! good. No hormone decides anything here: it exercises the protocol of §3.3 and the
//! gait of §3.2 on their own.

use super::docking::{Docking, DockingEvent, DockingParams};
use super::snakebot::Gait;
use super::swarm::SwarmParams;
use super::{Actuation, Brain, Perception, RobotId, State, SwarmBrain};
use crate::scenario::Scenario;

/// Seconds a lone initiator that found nobody swarms before it asks again.
const RETRY_AFTER: f64 = 5.0;

/// The assemble-everything policy of one robot.
#[derive(Clone, Debug)]
pub struct AssembleBrain {
    swarm: SwarmBrain,
    docking: Docking,
    /// When the initiator (next) initiates; `None` for the others and once it has.
    initiate_at: Option<f64>,
}

impl AssembleBrain {
    /// Robot `me`'s brain; the `initiator` starts the reconfiguration at once (it
    /// turns east and leads out before asking), the others make themselves
    /// available. `seed` drives the swarming.
    pub fn new(scenario: &Scenario, me: RobotId, initiator: bool, seed: u64) -> Self {
        let mut docking = Docking::new(DockingParams::from_scenario(scenario), me);
        if !initiator {
            docking.make_available();
        }
        Self {
            swarm: SwarmBrain::new(SwarmParams::from_scenario(scenario), seed),
            docking,
            initiate_at: initiator.then_some(0.0),
        }
    }

    /// The chain the robot belongs to, named by its head.
    pub fn chain(&self) -> Option<RobotId> {
        self.docking.chain()
    }

    /// The robot's module ID, counted from the head (0).
    pub fn module_id(&self) -> Option<usize> {
        self.docking.module_id()
    }

    /// Whether the robot heads a chain.
    pub fn is_head(&self) -> bool {
        self.docking.is_head()
    }

    /// The robot's part in the protocol.
    pub fn docking(&self) -> &Docking {
        &self.docking
    }

    /// The gait, once the Snakebot moves.
    pub fn gait(&self) -> Option<&Gait> {
        self.docking.gait()
    }
}

impl Brain for AssembleBrain {
    fn step(&mut self, p: &Perception) -> Actuation {
        if self.initiate_at.is_some_and(|t| p.time >= t) {
            self.initiate_at = None;
            self.docking.initiate(p.time);
        }
        let mut a = Actuation::default();
        if let Some(DockingEvent::GaveUp) = self.docking.step(p, &mut a) {
            // Nobody was available yet (all busy or out of range): swarm with the
            // others for a while and ask again, as the whole swarm is to assemble.
            self.initiate_at = Some(p.time + RETRY_AFTER);
        }
        if !self.docking.controls_motion() {
            let s = self.swarm.step(p);
            a.left = s.left;
            a.right = s.right;
        }
        a
    }

    fn state(&self) -> State {
        self.docking.state().unwrap_or(State::Swarming)
    }

    fn chain(&self) -> Option<RobotId> {
        self.docking.chain()
    }

    fn module_id(&self) -> Option<usize> {
        self.docking.module_id()
    }

    fn activity(&self) -> &'static str {
        self.docking.phase().name()
    }
}
