//! One robot's brain: what it senses ([`Perception`]) in, what its actuators do
//! ([`Actuation`]) out. A brain never reads the world, so it runs and is tested
//! without physics, and the same brain could drive another engine.

pub mod swarm;

pub use swarm::{Layer, SwarmBrain};

use crate::pheromone::Sample;

/// The five behaviour states of §4.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum State {
    /// State 0: swarming only.
    Swarming = 0,
    /// State 1: moving as part of a Snakebot.
    Snakebot = 1,
    /// State 2: swarming, ready to join a Snakebot.
    ReadyToJoin = 2,
    /// State 3: initiating a reconfiguration (the head of a forming Snakebot).
    Initiating = 3,
    /// State 4: docked, looking for more robots.
    Docked = 4,
}

impl State {
    /// The state's number as the paper writes it.
    pub fn number(self) -> u8 {
        self as u8
    }
}

/// Everything a robot senses in one control step.
#[derive(Clone, Copy, Debug)]
pub struct Perception<'a> {
    /// The robot's own clock, seconds since the trial began.
    pub time: f64,
    /// Distance seen by each IR ray (in the order of the robot spec's
    /// `ir_angles_deg`), metres from the shell, or `None` when nothing is in range.
    pub ir: &'a [Option<f64>],
    /// Compass heading, radians, 0 = east, counter-clockwise positive. The paper's
    /// robots use it to face east before a reconfiguration.
    pub heading: f64,
    /// The pheromone sensor's reading of the robot's own cell and the 8 around it,
    /// the neighbours at compass bearings 0, 45, ..., 315 degrees.
    pub pheromone: Sample,
}

/// What a robot's actuators are told to do in one control step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Actuation {
    /// Target rim speed of the left wheel, m/s (positive forward).
    pub left: f64,
    /// Target rim speed of the right wheel, m/s.
    pub right: f64,
}

/// A robot controller.
pub trait Brain: Send {
    /// Decides this control step's actuation from this step's perception.
    fn step(&mut self, perception: &Perception) -> Actuation;
    /// The behaviour state the brain is in, for metrics and drawing.
    fn state(&self) -> State;
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI { w - t } else { w }
}
