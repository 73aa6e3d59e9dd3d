//! One robot's brain: what it senses ([`Perception`]) in, what its actuators do
//! ([`Actuation`]) out. A brain never reads the world, so it runs and is tested
//! without physics, and the same brain could drive another engine.

pub mod assemble;
pub mod docking;
pub mod evolved;
pub mod hormone;
pub mod increment;
pub mod snakebot;
pub mod swarm;

pub use assemble::AssembleBrain;
pub use docking::{DVec2, Docking, DockingEvent, DockingParams, ModuleSizes, Phase, Trilateration};
pub use evolved::{ControllerError, GenomeRule, set_controller};
pub use hormone::{HormoneBrain, HormoneReading, Impatience};
pub use increment::{Algorithm1, HormonePerception, Increment, Rule};
pub use snakebot::{Gait, pitch_target};
pub use swarm::{Layer, SwarmBrain};

use std::cell::OnceCell;

use smallvec::SmallVec;

use crate::pheromone::Sample;
pub use crate::radio::{Message, Outgoing, Received, RobotId};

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
    /// The five states in the paper's order, 0 to 4.
    pub const ALL: [State; 5] = [
        State::Swarming,
        State::Snakebot,
        State::ReadyToJoin,
        State::Initiating,
        State::Docked,
    ];

    /// The state's number as the paper writes it.
    pub fn number(self) -> u8 {
        self as u8
    }

    /// A few words on what a robot in this state does, for printouts.
    pub fn describe(self) -> &'static str {
        match self {
            State::Swarming => "swarming",
            State::Snakebot => "in a moving Snakebot",
            State::ReadyToJoin => "swarming, ready to join",
            State::Initiating => "head of a forming Snakebot",
            State::Docked => "docked, waiting for more",
        }
    }
}

/// Everything a robot senses in one control step.
#[derive(Clone, Copy, Debug)]
pub struct Perception<'a> {
    /// The robot's radio address.
    pub me: RobotId,
    /// The robot's own clock, seconds since the trial began.
    pub time: f64,
    /// What the IR rays see ([`Ir::rays`]).
    pub ir: Ir<'a>,
    /// Compass heading, radians, 0 = east, counter-clockwise positive. The paper's
    /// robots use it to face east before a reconfiguration.
    pub heading: f64,
    /// The pheromone sensor's reading of the robot's own cell and the 8 around it,
    /// the neighbours at compass bearings 0, 45, ..., 315 degrees.
    pub pheromone: Sample,
    /// Where wheel odometry and the compass put the robot, metres from where it
    /// started, in compass axes (x east, y north). Drifts when the wheels slip.
    pub odometry: [f64; 2],
    /// Whether the front (active) connector holds another robot's rear.
    pub front_docked: bool,
    /// Whether another robot's front connector holds this robot's rear.
    pub rear_docked: bool,
    /// Messages that reached the robot this step (sent during the previous one).
    pub inbox: &'a [Received],
}

/// A robot's IR readings for one control step. The rays are cast the first time
/// the brain reads them, so a brain that does not look (a docked module, a
/// Snakebot's) costs no casts; nothing moves between sensing and deciding, so
/// they read the same whenever they are cast.
#[derive(Clone, Copy)]
pub struct Ir<'a>(IrSource<'a>);

#[derive(Clone, Copy)]
enum IrSource<'a> {
    Seen(&'a [Option<f64>]),
    OnDemand {
        cast: &'a dyn Fn(&mut [Option<f64>]),
        rays: usize,
        seen: &'a OnceCell<SmallVec<[Option<f64>; 4]>>,
    },
}

impl<'a> Ir<'a> {
    /// Readings already taken, as a brain's test gives them.
    pub fn seen(rays: &'a [Option<f64>]) -> Self {
        Self(IrSource::Seen(rays))
    }

    /// Readings that `cast` fills in, `rays` of them, kept in `seen` once cast.
    pub fn on_demand(
        cast: &'a dyn Fn(&mut [Option<f64>]),
        rays: usize,
        seen: &'a OnceCell<SmallVec<[Option<f64>; 4]>>,
    ) -> Self {
        Self(IrSource::OnDemand { cast, rays, seen })
    }

    /// Distance seen by each ray (in the order of the robot spec's
    /// `ir_angles_deg`), metres from the shell, or `None` when nothing is in range.
    pub fn rays(&self) -> &'a [Option<f64>] {
        match self.0 {
            IrSource::Seen(rays) => rays,
            IrSource::OnDemand { cast, rays, seen } => seen.get_or_init(|| {
                let mut out = SmallVec::from_elem(None, rays);
                cast(&mut out);
                out
            }),
        }
    }
}

impl std::fmt::Debug for Ir<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            IrSource::Seen(rays) => f.debug_tuple("Ir").field(&rays).finish(),
            IrSource::OnDemand { seen, .. } => match seen.get() {
                Some(rays) => f.debug_tuple("Ir").field(&&rays[..]).finish(),
                None => f.write_str("Ir(not cast)"),
            },
        }
    }
}

/// What a robot's actuators are told to do in one control step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Actuation {
    /// Target rim speed of the left wheel, m/s (positive forward).
    pub left: f64,
    /// Target rim speed of the right wheel, m/s.
    pub right: f64,
    /// Whether the front electromagnet is on: it docks to a rear connector that
    /// comes close and aligned, and switching it off releases that dock.
    pub front_connector: bool,
    /// Target angle of the front (pitch) actuator, radians, positive nose-up. (The
    /// rear, yaw, actuator stays locked straight, as in the paper's Snakebot.)
    pub pitch: f64,
    /// Messages to send; they arrive at the next step.
    pub messages: Vec<Outgoing>,
}

/// A robot controller.
pub trait Brain: Send {
    /// Decides this control step's actuation from this step's perception.
    fn step(&mut self, perception: &Perception) -> Actuation;
    /// The behaviour state the brain is in, for metrics and drawing.
    fn state(&self) -> State;
    /// The chain (named by its head) the robot is a module of, for snapshots;
    /// brains without docking are in none.
    fn chain(&self) -> Option<RobotId> {
        None
    }
    /// The robot's module ID in its chain, counted from the head (0).
    fn module_id(&self) -> Option<usize> {
        None
    }
    /// A word for what the brain is doing within its state (e.g. "approaching"),
    /// for timelines and debugging.
    fn activity(&self) -> &'static str {
        ""
    }
    /// The robot's impatience and what it perceived, for brains that have a hormone.
    fn hormone(&self) -> Option<hormone::HormoneReading> {
        None
    }
}

/// How close what the IR rays see within `within` metres is, summed on the left
/// (rays at positive angles) and on the right: (left, right), each 0 when clear.
/// The avoidance layers turn away from the larger.
pub fn ir_closeness(ir: &[Option<f64>], angles: &[f64], within: f64) -> (f64, f64) {
    let (mut left, mut right) = (0.0, 0.0);
    for (d, angle) in ir.iter().zip(angles) {
        if let Some(d) = d.filter(|d| *d < within) {
            if *angle >= 0.0 {
                left += within - d;
            } else {
                right += within - d;
            }
        }
    }
    (left, right)
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    // What `rem_euclid` gives within one turn either side of 0, without its
    // `fmod`, which is slow and almost never needed.
    let w = if (0.0..t).contains(&a) {
        a
    } else if a < 0.0 && a > -t {
        a + t
    } else {
        a.rem_euclid(t)
    };
    if w > std::f64::consts::PI { w - t } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brains that never look cost no casts, and one that looks twice costs one.
    #[test]
    fn ir_is_cast_once_and_only_when_read() {
        let casts = std::cell::Cell::new(0);
        let cast = |out: &mut [Option<f64>]| {
            casts.set(casts.get() + 1);
            out[1] = Some(0.02);
        };
        let seen = OnceCell::new();
        let ir = Ir::on_demand(&cast, 4, &seen);
        assert_eq!(casts.get(), 0);
        assert_eq!(format!("{ir:?}"), "Ir(not cast)");
        assert_eq!(ir.rays(), &[None, Some(0.02), None, None]);
        assert_eq!(ir.rays().len(), 4);
        assert_eq!(casts.get(), 1);
        assert_eq!(Ir::seen(&[Some(0.01)]).rays(), &[Some(0.01)]);
    }
}
