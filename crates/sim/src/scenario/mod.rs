//! The immutable description of one experiment: arena, robots, physics, pheromones,
//! radio, checkpoints, controller and trial length.
//!
//! A [`Scenario`] is read from TOML, checked by [`Scenario::validate`], and then
//! shared read-only by every [`crate::World`] built from it, as MuJoCo shares an
//! `mjModel` between its `mjData`s. Every number the paper leaves open lives here,
//! never in code; the built-in `corridor` scenario documents each choice beside it.

mod validate;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use crate::engine::EngineKind;
use crate::engine::FlatCalibration;
pub use validate::ScenarioError;

/// The default scenario, the paper's 24 m corridor, built into the binary.
pub const CORRIDOR_TOML: &str = include_str!("../../../../scenarios/corridor.toml");

/// One complete experiment description.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A short name, shown in summaries and snapshot titles.
    pub name: String,
    /// Seed of a trial unless the command line gives another.
    pub seed: u64,
    /// Simulated seconds of one trial.
    pub trial_seconds: f64,
    /// Which brain drives the robots.
    pub controller: ControllerKind,
    /// Which engine moves the bodies ("3d" unless the file says otherwise).
    #[serde(default)]
    pub engine: EngineKind,
    /// The flat engine's table from 3D (`snakeswarm calibrate flat` writes it): a
    /// file, relative to the scenario file; the table built into the binary when
    /// absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flat_calibration: Option<String>,
    /// The table `flat_calibration` names, read with the scenario.
    #[serde(skip)]
    pub flat: Option<FlatCalibration>,
    /// Floor, side walls and obstacles.
    pub arena: ArenaSpec,
    /// Where the robots start and how many there are.
    pub start: StartSpec,
    /// Body, wheels, sensors and connectors of every robot.
    pub robot: RobotSpec,
    /// Rigid-body engine settings.
    pub physics: PhysicsSpec,
    /// The stigmergic grid (§3.1).
    pub pheromone: PheromoneSpec,
    /// Robot-to-robot radio (§3.3).
    pub radio: RadioSpec,
    /// The grid of points whose visits Equation 2 counts.
    pub checkpoints: CheckpointSpec,
    /// Parameters of the three-layer swarm brain (§3.1).
    pub swarm: SwarmSpec,
    /// Timings and geometry of the reconfiguration protocol (§3.3).
    pub docking: DockingSpec,
    /// The Snakebot's gait (§3.2, Equation 1) and its actuators.
    pub snakebot: SnakebotSpec,
    /// The impatience hormone and Algorithm 1 (§4, §5).
    pub hormone: HormoneSpec,
}

/// The impatience hormone (§4) and the constants of Algorithm 1 (§5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HormoneSpec {
    /// Fraction of impatience kept every step (paper: 0.95).
    pub decay: f64,
    /// Impatience at which a transition fires (paper: 50).
    pub threshold: f64,
    /// Seconds between hormone updates: the "time step" of §4's decay.
    pub update_interval: f64,
    /// The state robots start in: 0 or 2 (paper: 2).
    pub initial_state: u8,
    /// Algorithm 1's PHEROMONECEILING (paper: 600).
    pub pheromone_ceiling: f64,
    /// Algorithm 1's REQUESTCEILING (paper: 100).
    pub request_ceiling: f64,
    /// Algorithm 1's NHEADMODULES (paper: 1).
    pub head_modules: usize,
}

/// The controllers a scenario or `--controller` can choose.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// Pheromone-based swarming only (§3.1).
    Swarm,
    /// One fixed robot initiates and the whole swarm assembles one Snakebot, which
    /// then moves (§3.2, §3.3), with no hormone deciding anything.
    Assemble,
    /// The paper's controller: every robot switches behaviour by its impatience,
    /// secreted by Algorithm 1 (§4, §5).
    Hormone,
}

impl std::str::FromStr for ControllerKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "swarm" => Ok(Self::Swarm),
            "assemble" => Ok(Self::Assemble),
            "hormone" => Ok(Self::Hormone),
            other => Err(format!(
                "unknown controller `{other}` (known: swarm, assemble, hormone)"
            )),
        }
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Swarm => "swarm",
            Self::Assemble => "assemble",
            Self::Hormone => "hormone",
        })
    }
}

/// The corridor: a floor of `length` x `width` metres from (0, 0), east = +x.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArenaSpec {
    /// Extent along x (east), metres.
    pub length: f64,
    /// Extent along y (north), metres.
    pub width: f64,
    /// Height of the walls that enclose the arena, metres.
    pub side_wall_height: f64,
    /// Thickness of the enclosing walls, metres (they stand outside the floor).
    pub side_wall_thickness: f64,
    /// Obstacles across the corridor, west to east.
    #[serde(default)]
    pub walls: Vec<WallSpec>,
}

/// Whether a wall is meant to stop single robots only or everything.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WallKind {
    /// Too high for one robot, low enough for a Snakebot.
    Low,
    /// Too high for anything; only its gaps let single robots through.
    High,
}

/// A wall across the corridor at one x, optionally with gaps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Low or high.
    pub kind: WallKind,
    /// x of the wall's centre plane, metres.
    pub x: f64,
    /// Extent along x, metres.
    pub thickness: f64,
    /// Height above the floor, metres.
    pub height: f64,
    /// The y range the wall spans, metres; the whole width when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub span: Option<[f64; 2]>,
    /// Openings in the wall as y ranges, metres.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gaps: Vec<[f64; 2]>,
    /// Clear height of the gaps, metres: above it the wall closes over them, as
    /// a lintel over a doorway. A single robot rolls under; the arches of a
    /// crawling Snakebot's gait stand taller. Absent: the gaps are open to the top.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gap_height: Option<f64>,
}

/// The rectangle the robots start in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// Number of robots.
    pub robots: usize,
    /// West and east edges of the start area, metres.
    pub x: [f64; 2],
    /// South and north edges of the start area, metres.
    pub y: [f64; 2],
    /// Least distance between two robots' centres at the start, metres.
    pub spacing: f64,
}

/// Scenario files written before `robot.odometry_scale` existed trusted the
/// nominal wheel radius.
fn one() -> f64 {
    1.0
}

/// One robot's body, drive, sensors and connectors. Body frame: +x forward,
/// +y left, +z up, origin at the centre of the spherical shell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Diameter of the spherical shell, metres.
    pub diameter: f64,
    /// Mass of the whole robot, wheels included, kg.
    pub mass: f64,
    /// Centre of mass of the shell in the body frame, metres.
    pub centre_of_mass: [f64; 3],
    /// Radius of each drive wheel, metres.
    pub wheel_radius: f64,
    /// Distance between the two wheels' centres, metres.
    pub wheel_track: f64,
    /// Mass of each wheel, kg (part of `mass`).
    pub wheel_mass: f64,
    /// Fastest wheel rim speed, m/s.
    pub max_speed: f64,
    /// What the robot's encoders read per metre it travels, as its odometry was
    /// calibrated: odometry divides the encoders' distance by this. A real robot's
    /// wheels roll on a radius a little under the nominal one, and so do 3D's
    /// (`snakeswarm calibrate flat` prints the figure as `encoders x`); 1 trusts
    /// the nominal radius.
    #[serde(default = "one")]
    pub odometry_scale: f64,
    /// Directions of the IR rays in the horizontal plane, degrees, 0 = ahead, left positive.
    pub ir_angles_deg: Vec<f64>,
    /// How far an IR ray sees, measured from the shell's surface, metres.
    pub ir_range: f64,
    /// The active (front) connector's position in the body frame, metres.
    pub front_connector: [f64; 3],
    /// The passive (rear) connector's position in the body frame, metres.
    pub rear_connector: [f64; 3],
}

/// Settings of the rigid-body engine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsSpec {
    /// One control step, seconds (the paper's basicTimeStep, 32 ms).
    pub control_step: f64,
    /// Physics steps inside one control step.
    pub substeps: usize,
    /// Constraint-solver iterations per physics step (rapier's TGS sub-steps).
    pub solver_iterations: usize,
    /// Gauss-Seidel sweeps inside each solver iteration.
    pub pgs_iterations: usize,
    /// Downward acceleration, m/s^2.
    pub gravity: f64,
    /// Coulomb friction of floor and walls.
    pub ground_friction: f64,
    /// Coulomb friction of the robots' shells and wheels.
    pub robot_friction: f64,
    /// Restitution ("bounce") of every contact.
    pub restitution: f64,
    /// How hard a wheel motor pulls toward its target speed (rapier's velocity-motor factor).
    pub wheel_motor_factor: f64,
    /// Damping of the shell's rotation about its axle, 1/s (torque per unit pitch
    /// rate, divided by the shell's inertia): the gearbox and rolling resistance that
    /// stop the low-slung shell rocking like a pendulum after every change of speed.
    pub shell_pitch_damping: f64,
    /// The engine's length unit, metres: the size of a typical object.
    pub length_unit: f64,
    /// Stiffness of every contact with a fixed body, floor and walls alike, as a
    /// natural frequency, Hz (rapier's `static_contact_softness`; its default is
    /// 60). Softer contacts let a shell sink further into what it is pushed against.
    #[serde(default = "default_static_contact_hz")]
    pub static_contact_hz: f64,
    /// How far along its path each robot body's contacts are looked for in one
    /// physics step, metres (rapier's soft continuous collision detection); 0, the
    /// default, turns it off. Without it a contact is found only once the bodies
    /// are within rapier's prediction distance (2 mm at a length unit of 0.1 m),
    /// so a module swung down by its chain at ~1 m/s sinks a centimetre into a
    /// wall's edge before the solver sees it (docs/checks.md).
    #[serde(default)]
    pub soft_ccd_prediction: f64,
    /// How the 3D engine models a robot's wheels (`"bodies"` by default).
    #[serde(default)]
    pub wheels: WheelModel,
    /// With `wheels = "contact"`: the time constant, seconds, with which a rim's
    /// speed follows its command. The three-body robot's speed settles with about
    /// 0.33 s; the one-body robot, whose rims would otherwise jump to their
    /// command, then does too (`snakeswarm calibrate flat` measures both).
    #[serde(default = "default_contact_wheel_lag")]
    pub contact_wheel_lag: f64,
    /// With `wheels = "contact"`: the factor on the difference of the two rims'
    /// commands, so that the robot turns at the share of its kinematic rate that
    /// the three-body robot's slipping wheels give (about 0.9).
    #[serde(default = "default_contact_turn_scale")]
    pub contact_turn_scale: f64,
    /// With `wheels = "contact"`: the Coulomb friction of the wheels on floor and
    /// walls. It stands in for what a braked wheel body's motor gives under load,
    /// where a rim on the shell cannot turn at all: at the combined 0.75, chains of
    /// 7 modules crossed 6 cm walls that three-body chains of 15 cannot.
    #[serde(default = "default_contact_wheel_friction")]
    pub contact_wheel_friction: f64,
    /// The flat engine's noise on what it takes from 3D, as a fraction: each
    /// chain's hold at a low wall, and each trial's Snakebot crawling speed, is
    /// the calibrated value times a factor drawn evenly from `1 - flat_noise` to
    /// `1 + flat_noise`, from the trial's seed. So that a rule evolved on the flat
    /// engine cannot count on their exact values (Jakobi's implementation noise);
    /// 0, the default, keeps them exact.
    #[serde(default)]
    pub flat_noise: f64,
}

fn default_contact_wheel_lag() -> f64 {
    0.32
}

fn default_contact_turn_scale() -> f64 {
    0.9
}

fn default_contact_wheel_friction() -> f64 {
    0.19
}

/// How the 3D engine models a robot's two wheels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WheelModel {
    /// Each wheel its own body on a motorised hinge: three bodies and two joints a
    /// robot, with the wheels' inertia and the motors' pull.
    #[default]
    Bodies,
    /// Each wheel a ball on the shell's one body, driven by setting its floor
    /// contacts' surface speed to the commanded rim speed: no wheel bodies and no
    /// joints, so about half the solver's work (docs/performance.md).
    Contact,
}

fn default_static_contact_hz() -> f64 {
    60.0
}

/// The stigmergic grid of §3.1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PheromoneSpec {
    /// Side of one square cell, metres (a robot's size).
    pub cell: f64,
    /// What one robot adds to the cell under it every control step.
    pub deposit: f64,
    /// Fraction of each cell's content kept every control step (the rest evaporates).
    pub evaporation_keep: f64,
    /// Fraction of each cell's content spread evenly to its 8 neighbours every control step.
    pub diffusion: f64,
}

/// The robots' radio.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadioSpec {
    /// Greatest distance a message travels, metres.
    pub range: f64,
    /// Probability that one message is lost.
    pub loss: f64,
    /// Received strength at 1 m, dBm (log-distance path-loss model).
    pub tx_power_dbm: f64,
    /// How fast strength falls with distance: 2 in free space.
    pub path_loss_exponent: f64,
}

/// Checkpoints of Equation 2.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointSpec {
    /// Distance between neighbouring checkpoints, metres.
    pub spacing: f64,
    /// A checkpoint is visited once a robot's centre comes this close, metres.
    pub radius: f64,
}

/// The swarm brain's parameters (§3.1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwarmSpec {
    /// An IR reading closer than this triggers wall avoidance, metres.
    pub avoid_distance: f64,
    /// How long the robot keeps turning away after the obstacle is gone, seconds.
    pub avoid_hold: f64,
    /// Cruising speed as a fraction of `robot.max_speed`.
    pub cruise: f64,
    /// Pheromone following acts when the lowest neighbour is at least this much
    /// below the robot's own cell (relative difference).
    pub follow_contrast: f64,
    /// Turn gain of pheromone following: wheel-speed difference per radian of bearing,
    /// as a fraction of cruising speed.
    pub follow_gain: f64,
    /// Mean time between new random headings of the random walk, seconds.
    pub walk_turn_interval: f64,
    /// Largest turn rate the random walk picks, as a fraction of cruising speed.
    pub walk_turn_max: f64,
}

/// The reconfiguration protocol's timings and geometry (§3.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DockingSpec {
    /// Seconds a robot with a free rear connector waits for replies to its request
    /// before it asks again or decides that no robot is available.
    pub reply_window: f64,
    /// Requests without any reply before a robot decides that no robot is
    /// available (a lost or badly timed request is not the end of a chain).
    pub request_attempts: usize,
    /// Seconds between the waiting robot's guide messages to its docker (the keep-alive).
    pub guide_interval: f64,
    /// Seconds without a message from the other side that count as a lost link.
    pub silence_timeout: f64,
    /// Seconds the waiting robot gives a docker before it picks another (and for
    /// which it then ignores that docker's answers).
    pub dock_timeout: f64,
    /// Seconds an initiator drives east, once facing it, before its first request.
    pub lead_out: f64,
    /// Distance behind the waiting robot's rear connector, metres, where a docker
    /// lines up before its final straight approach.
    pub standoff: f64,
    /// Seconds between a chain head's size broadcasts.
    pub chain_broadcast_interval: f64,
    /// Seconds a robot remembers a chain's size broadcast (`largestModuleSize` expiry).
    pub chain_memory: f64,
    /// A front connector docks when it is this close to a rear connector, metres...
    pub capture_distance: f64,
    /// ... and the two robots' headings differ by less than this, degrees.
    pub capture_angle_deg: f64,
}

/// The Snakebot's gait, Equation 1: pitch = -a (id - k) pi sin(id + w t + phi),
/// clamped to the actuator's range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SnakebotSpec {
    /// a, rad per module (paper: 0.1).
    pub amplitude: f64,
    /// k, the module count the amplitude is measured from (paper: 16).
    pub amplitude_origin: f64,
    /// w, rad/s (paper: 3).
    pub frequency: f64,
    /// phi, rad (paper: -1).
    pub phase: f64,
    /// The pitch actuator's range, +- radians; Equation 1 asks for up to 1.6 pi.
    pub pitch_limit: f64,
    /// Whether the gait counts IDs from the tail instead of the head, which
    /// reverses the direction the wave runs (and so the direction of travel).
    pub ids_from_tail: bool,
    /// Wheel rim speed of every module while the chain moves, m/s.
    pub wheel_speed: f64,
    /// Wheel-speed difference per radian of heading error that steers the chain
    /// east, m/s per rad.
    pub steer_gain: f64,
    /// Stiffness of the pitch and yaw position motors.
    pub motor_stiffness: f64,
    /// Damping of the pitch and yaw position motors.
    pub motor_damping: f64,
    /// The most torque a pitch actuator gives, N m: a servo stalls rather than
    /// push without limit.
    pub motor_max_torque: f64,
    /// Solver iterations a docked module's island gets on top of `physics.solver_iterations`.
    pub extra_solver_iterations: usize,
}

/// How many files deep `extends` may chain.
const MAX_EXTENDS: usize = 8;

fn parse_error(file: &str, e: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::Parse {
        file: file.to_owned(),
        message: e.to_string(),
    }
}

/// The value at a dotted key such as `arena.walls[0].height`, if it exists.
fn key_slot<'a>(root: &'a mut toml::Value, key: &str) -> Option<&'a mut toml::Value> {
    let mut at = root;
    for part in key.split('.') {
        let (name, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        at = at.as_table_mut()?.get_mut(name)?;
        for index in indices.split_terminator(']') {
            let i: usize = index.strip_prefix('[')?.parse().ok()?;
            at = at.as_array_mut()?.get_mut(i)?;
        }
    }
    Some(at)
}

/// A value as the command line gives it: TOML (`600`, `0.5`, `true`,
/// `[0.0, 0.2]`, `"flat"`), or else the text itself as a string (`flat`).
pub fn override_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_owned()))
}

/// Puts `over`'s keys into `base`: tables merge key by key, anything else
/// (numbers, strings, lists such as `arena.walls`) replaces what was there.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (key, value) in over {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

impl Scenario {
    /// The built-in corridor scenario of the paper.
    pub fn corridor() -> Self {
        // The built-in file is part of the binary and covered by tests, so a
        // failure here is a bug of ours, not bad user input.
        Self::from_toml_str(CORRIDOR_TOML, "corridor (built in)")
            .expect("built-in corridor is valid")
    }

    /// The high walls' check: the corridor with the swarm controller and the
    /// robots starting between the last low wall and the first high wall, so that
    /// only single robots winding through the offset gaps can clear (the paper's
    /// "small offset gaps that give individual robots the opportunity to
    /// circumnavigate").
    pub fn gaps() -> Self {
        let mut s = Self::corridor();
        s.name = "gaps".into();
        s.controller = ControllerKind::Swarm;
        let walls = |kind: WallKind| s.arena.walls.iter().filter(move |w| w.kind == kind);
        let low_east = walls(WallKind::Low)
            .map(|w| w.x + w.thickness / 2.0)
            .fold(f64::NEG_INFINITY, f64::max);
        let high_west = walls(WallKind::High)
            .map(|w| w.x - w.thickness / 2.0)
            .fold(f64::INFINITY, f64::min);
        // A centimetre clear of each wall, beyond the robot's radius.
        let margin = s.robot.diameter / 2.0 + 0.01;
        s.start.x = [low_east + margin, high_west - margin];
        s.validate()
            .expect("the gaps scenario is the corridor, re-placed");
        s
    }

    /// This scenario's robots, physics and controller in an open square arena
    /// sized for `robots` of them, for benchmarks at scale: they start on the
    /// scenario's spacing in a square in the middle, and the floor around it is
    /// twice as wide, with no obstacles, so that they have room to swarm.
    pub fn open_arena(&self, robots: usize) -> Self {
        let mut s = self.clone();
        let side = ((robots as f64).sqrt().ceil() + 1.0) * s.start.spacing;
        let length = (2.0 * side).max(1.0);
        s.name = format!("{} (open arena, {robots} robots)", self.name);
        s.arena.length = length;
        s.arena.width = length;
        s.arena.walls.clear();
        s.start.robots = robots;
        s.start.x = [(length - side) / 2.0, (length + side) / 2.0];
        s.start.y = s.start.x;
        s
    }

    /// Names of the built-in scenarios.
    pub const BUILT_IN: &[&str] = &["corridor", "gaps"];

    /// A built-in scenario by name.
    pub fn built_in(name: &str) -> Option<Self> {
        match name {
            "corridor" => Some(Self::corridor()),
            "gaps" => Some(Self::gaps()),
            _ => None,
        }
    }

    /// Parses and validates a scenario; `origin` names the source in errors, and a
    /// `flat_calibration` file is read relative to the working folder.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        Self::parse(text, origin, Path::new("."))
    }

    /// Reads, parses and validates a scenario file.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            file: origin.clone(),
            message: e.to_string(),
        })?;
        let folder = path.parent().unwrap_or(Path::new("."));
        Self::parse(&text, &origin, folder)
    }

    fn parse(text: &str, origin: &str, folder: &Path) -> Result<Self, ScenarioError> {
        // A file that extends nothing is read from its text again, not from the
        // table, so that type errors keep their line numbers.
        let parsed = match Self::extended(text, origin, folder, 0)? {
            Some(table) => toml::Value::Table(table).try_into(),
            None => toml::from_str(text),
        };
        let mut scenario: Scenario = parsed.map_err(|e| parse_error(origin, e))?;
        scenario.validate().map_err(|e| e.in_file(origin))?;
        if let Some(name) = &scenario.flat_calibration {
            let path = folder.join(name);
            let file = path.display().to_string();
            let text = std::fs::read_to_string(&path).map_err(|e| ScenarioError::Io {
                file: file.clone(),
                message: format!("{e} (named by `flat_calibration` in {origin})"),
            })?;
            scenario.flat = Some(FlatCalibration::from_toml_str(&text, &file)?);
        }
        Ok(scenario)
    }

    /// A scenario file that starts with `extends = "NAME"` gives only the keys it
    /// changes: its tables are merged, key by key, into the built-in scenario or
    /// the file (relative to this one) that it names. Returns the merged table, or
    /// `None` for a file that extends nothing.
    fn extended(
        text: &str,
        origin: &str,
        folder: &Path,
        depth: usize,
    ) -> Result<Option<toml::Table>, ScenarioError> {
        let mut table: toml::Table = toml::from_str(text).map_err(|e| parse_error(origin, e))?;
        let Some(base) = table.remove("extends") else {
            return Ok(None);
        };
        let invalid = |reason: String| ScenarioError::Invalid {
            file: origin.to_owned(),
            path: "extends".into(),
            reason,
        };
        let toml::Value::String(base) = base else {
            return Err(invalid(
                "must be a built-in scenario's name or a scenario file's path".into(),
            ));
        };
        if depth >= MAX_EXTENDS {
            return Err(invalid(format!(
                "scenarios extend each other more than {MAX_EXTENDS} deep; does `{base}` extend itself?"
            )));
        }
        let mut merged = match Self::built_in(&base) {
            Some(s) => match toml::Value::try_from(&s) {
                Ok(toml::Value::Table(t)) => t,
                _ => unreachable!("a scenario serialises to a table"),
            },
            None => {
                let path = folder.join(&base);
                let file = path.display().to_string();
                let text = std::fs::read_to_string(&path).map_err(|e| ScenarioError::Io {
                    file: file.clone(),
                    message: format!("{e} (named by `extends` in {origin})"),
                })?;
                let base_folder = path.parent().unwrap_or(Path::new("."));
                match Self::extended(&text, &file, base_folder, depth + 1)? {
                    Some(t) => t,
                    None => toml::from_str(&text).map_err(|e| parse_error(&file, e))?,
                }
            }
        };
        merge(&mut merged, table);
        Ok(Some(merged))
    }

    /// This scenario with the values at dotted keys replaced, checked as a file
    /// would be: `hormone.head_modules`, `arena.walls[0].height`. Every key must
    /// already exist; `origin` names the source of the overrides in errors.
    pub fn with_overrides(
        &self,
        overrides: &[(String, toml::Value)],
        origin: &str,
    ) -> Result<Self, ScenarioError> {
        let mut root = match toml::Value::try_from(self) {
            Ok(v) => v,
            Err(e) => unreachable!("a scenario always serialises: {e}"),
        };
        for (key, value) in overrides {
            let slot = key_slot(&mut root, key).ok_or_else(|| ScenarioError::Invalid {
                file: origin.to_owned(),
                path: key.clone(),
                reason: "no such key in the scenario (`snakeswarm scenario show` lists them)"
                    .into(),
            })?;
            *slot = value.clone();
        }
        let mut scenario: Scenario = root.try_into().map_err(|e| parse_error(origin, e))?;
        scenario.validate().map_err(|e| e.in_file(origin))?;
        if scenario.flat_calibration == self.flat_calibration {
            scenario.flat = self.flat.clone();
        }
        Ok(scenario)
    }

    /// A built-in name or a file path, as the command line takes them.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        match Self::built_in(name_or_path) {
            Some(s) => Ok(s),
            None => Self::from_file(Path::new(name_or_path)),
        }
    }

    /// The scenario as TOML, every value resolved, to start a new one from.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario always serialises")
    }

    /// The IR rays' directions in radians, left positive.
    pub fn ir_angles(&self) -> Vec<f64> {
        self.robot
            .ir_angles_deg
            .iter()
            .map(|d| d.to_radians())
            .collect()
    }

    /// How close a swarming robot's centre comes to a wall: its radius plus the
    /// distance at which it turns away.
    pub fn wall_clearance(&self) -> f64 {
        self.robot.diameter / 2.0 + self.swarm.avoid_distance
    }

    /// The number of control steps in one trial of `seconds` simulated seconds.
    pub fn steps_for(&self, seconds: f64) -> u64 {
        (seconds / self.physics.control_step).round() as u64
    }
}
