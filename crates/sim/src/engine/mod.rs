//! The bodies and contacts of a trial, behind one interface ([`Engine`]) that
//! [`crate::World`] drives: poses and IR ray casts out; wheel, connector and
//! pitch actuation in; one `step`. Brains, pheromones, radio, metrics and the
//! hormone never know which engine runs, as ARGoS keeps its controllers apart
//! from its physics engines.
//!
//! - [`Rapier3d`]: full rigid-body physics (rapier3d), the reference;
//! - [`Flat`]: discs on the floor plane, with a Snakebot's speed and climbing
//!   from a [`FlatCalibration`] measured in 3D, for evolution at scale.
//!
//! World frame: x east, y north, z up, floor at z = 0.

pub mod flat;
pub mod rapier3d;

pub use flat::{ClimbRow, Flat, FlatCalibration};
pub use rapier3d::Rapier3d;

use crate::arena::Arena;
use crate::scenario::Scenario;

/// Where a robot is and how it is oriented, as the world (not the robot) knows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Centre of the shell, metres.
    pub position: [f64; 3],
    /// Direction of the robot's forward axis in the floor plane, radians, 0 = east,
    /// counter-clockwise positive.
    pub heading: f64,
    /// Angle between the shell's up axis and the vertical, radians.
    pub tilt: f64,
    /// Angle between the shell's lateral (axle) axis and the floor plane, radians:
    /// the gait pitches modules but never rolls them, so a Snakebot module far
    /// from 0 here has fallen onto its side.
    pub roll: f64,
}

/// Which of a robot's two connectors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Connector {
    /// The active connector at the front, on the pitch actuator.
    Front,
    /// The passive connector at the back, on the yaw actuator.
    Rear,
}

/// What an engine does for the world: the operations a robot's body offers its
/// sensors and actuators, and time passing.
pub trait Engine {
    /// The number of robots.
    fn robot_count(&self) -> usize;

    /// Sets the target rim speeds of robot `i`'s left and right wheels, m/s.
    fn set_wheel_speeds(&mut self, i: usize, left: f64, right: f64);

    /// Sets the target of robot `b`'s pitch actuator (positive nose-up), which acts
    /// on the dock its front connector holds, if any.
    fn set_pitch(&mut self, b: usize, pitch: f64);

    /// Switches robot `b`'s front electromagnet. On and free, it catches the first
    /// robot whose free rear connector is within the capture distance and which
    /// faces within the capture angle of `b`, and returns that robot; off, it
    /// releases whatever it holds.
    fn set_front_connector(&mut self, b: usize, on: bool) -> Option<usize>;

    /// Joins robot `b`'s front connector to robot `a`'s rear connector wherever the
    /// two are, as the electromagnet does once it has caught. The dock turns only
    /// about the pitch axis: the paper's horizontal (yaw) actuators are "locked at
    /// their initial perpendicular position" (§3.2).
    fn dock(&mut self, b: usize, a: usize);

    /// Advances the bodies by one control step.
    fn step(&mut self);

    /// Robot `i`'s pose.
    fn pose(&self, i: usize) -> Pose;

    /// `[cos, sin]` of `heading`, robot `i`'s heading as its pose gives it; an
    /// engine that keeps them to hand returns its own, to the bit the same.
    fn heading_dir(&self, _i: usize, heading: f64) -> [f64; 2] {
        [heading.cos(), heading.sin()]
    }

    /// What robot `i`'s IR rays see: per ray, in the order of the robot spec's
    /// `ir_angles_deg`, the distance from the shell's surface to the first wall
    /// or robot within range, or `None`.
    fn ir(&self, i: usize, out: &mut [Option<f64>]);

    /// Robot `i`'s measured wheel rim speeds (left, right), m/s, as encoders would
    /// read them.
    fn wheel_speeds(&self, i: usize) -> (f64, f64);

    /// The robot whose rear connector robot `i`'s front connector holds.
    fn front_partner(&self, i: usize) -> Option<usize>;

    /// The robot whose front connector holds robot `i`'s rear connector.
    fn rear_partner(&self, i: usize) -> Option<usize>;

    /// How far robot `b`'s dock has turned about the locked yaw axis: the angle,
    /// radians, between `b`'s forward axis and the plane in which the pitch hinge
    /// lets it swing, as seen from the robot whose rear `b` holds. 0 for a perfect
    /// lock, whatever the pitch; `None` when `b` holds no dock.
    fn dock_yaw(&self, b: usize) -> Option<f64>;

    /// World position of one of robot `i`'s connectors.
    fn connector(&self, i: usize, which: Connector) -> [f64; 3];
}

/// Which engine a scenario runs on (`engine` in the scenario file).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum EngineKind {
    /// Full rigid-body physics, [`Rapier3d`].
    #[default]
    #[serde(rename = "3d")]
    ThreeD,
    /// Discs on the floor plane, [`Flat`].
    #[serde(rename = "flat")]
    Flat,
}

impl EngineKind {
    /// The name used in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::ThreeD => "3d",
            EngineKind::Flat => "flat",
        }
    }
}

impl std::str::FromStr for EngineKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "3d" => Ok(Self::ThreeD),
            "flat" => Ok(Self::Flat),
            other => Err(format!("unknown engine `{other}` (known: 3d, flat)")),
        }
    }
}

impl std::fmt::Display for EngineKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The engine a world holds, chosen by the scenario: an enum, so that the step
/// loop dispatches statically.
pub enum Bodies {
    /// Full rigid-body physics.
    ThreeD(Box<Rapier3d>),
    /// Discs on the floor plane.
    Flat(Box<Flat>),
}

impl Bodies {
    /// Builds the scenario's engine over `arena`, one robot at each start pose
    /// `(x, y, heading)`, for the trial of `seed`.
    pub fn new(scenario: &Scenario, arena: &Arena, starts: &[(f64, f64, f64)], seed: u64) -> Self {
        match scenario.engine {
            EngineKind::ThreeD => Bodies::ThreeD(Box::new(Rapier3d::new(scenario, arena, starts))),
            EngineKind::Flat => {
                let calibration = scenario
                    .flat
                    .clone()
                    .unwrap_or_else(FlatCalibration::built_in);
                let flat = Flat::new(scenario, arena, starts, calibration);
                let noise = scenario.physics.flat_noise;
                let flat = if noise > 0.0 {
                    flat.with_noise(
                        noise,
                        crate::seed::derive(seed, crate::seed::stream::FLAT_NOISE),
                    )
                } else {
                    flat
                };
                Bodies::Flat(Box::new(flat))
            }
        }
    }
}

/// Forwards each [`Engine`] operation to the engine inside.
macro_rules! forward {
    ($self:ident, $e:ident => $call:expr) => {
        match $self {
            Bodies::ThreeD($e) => $call,
            Bodies::Flat($e) => $call,
        }
    };
}

impl Engine for Bodies {
    fn robot_count(&self) -> usize {
        forward!(self, e => e.robot_count())
    }
    fn set_wheel_speeds(&mut self, i: usize, left: f64, right: f64) {
        forward!(self, e => e.set_wheel_speeds(i, left, right))
    }
    fn set_pitch(&mut self, b: usize, pitch: f64) {
        forward!(self, e => e.set_pitch(b, pitch))
    }
    fn set_front_connector(&mut self, b: usize, on: bool) -> Option<usize> {
        forward!(self, e => e.set_front_connector(b, on))
    }
    fn dock(&mut self, b: usize, a: usize) {
        forward!(self, e => e.dock(b, a))
    }
    fn step(&mut self) {
        forward!(self, e => e.step())
    }
    fn pose(&self, i: usize) -> Pose {
        forward!(self, e => e.pose(i))
    }
    fn heading_dir(&self, i: usize, heading: f64) -> [f64; 2] {
        forward!(self, e => e.heading_dir(i, heading))
    }
    fn ir(&self, i: usize, out: &mut [Option<f64>]) {
        forward!(self, e => e.ir(i, out))
    }
    fn wheel_speeds(&self, i: usize) -> (f64, f64) {
        forward!(self, e => e.wheel_speeds(i))
    }
    fn front_partner(&self, i: usize) -> Option<usize> {
        forward!(self, e => e.front_partner(i))
    }
    fn rear_partner(&self, i: usize) -> Option<usize> {
        forward!(self, e => e.rear_partner(i))
    }
    fn dock_yaw(&self, b: usize) -> Option<f64> {
        forward!(self, e => e.dock_yaw(b))
    }
    fn connector(&self, i: usize, which: Connector) -> [f64; 3] {
        forward!(self, e => e.connector(i, which))
    }
}
