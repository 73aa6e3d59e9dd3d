//! The flat engine: robots as discs on the floor plane, for evolution at scale.
//!
//! What it keeps of the 3D engine, and how:
//! - free robots drive by differential-drive kinematics with a lone 3D robot's
//!   lag, settled speed and turn, and wheel slip as its encoders read it; discs
//!   never overlap each other or a wall (position-based contacts, a few sweeps
//!   per step);
//! - IR rays are 2D casts against discs and against walls taller than the ray;
//! - docks are rigid links: a chain is one straight body, as the yaw lock keeps
//!   it in 3D, which turns by its modules' wheels and crawls, while its pitch wave
//!   runs, at the speed the 3D gait gives a chain of its length;
//! - a low wall stops single robots and chains too short to climb it; a chain
//!   that can climb it passes after being held at it for the time the 3D
//!   climbing table gives for its length and the wall's height;
//! - a lintel over a gap lets single robots under and stops a chain's modules,
//!   whose gait lifts them into it in 3D.
//!
//! The wheel response, speeds and climbing times are a [`FlatCalibration`],
//! measured in 3D; `physics.flat_noise` varies the last two from trial to trial
//! ([`Flat::with_noise`]).

use std::cell::Cell;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use smallvec::SmallVec;

use super::{Connector, Engine, Pose};
use crate::arena::{Arena, BoxKind, WallBox};
use crate::scenario::{RobotSpec, Scenario, ScenarioError};

/// At most this many contact sweeps a step; a crowd pressed together settles in
/// a few.
const MAX_CONTACT_SWEEPS: usize = 32;
/// Sweeps stop once no overlap is deeper than this, metres.
const CONTACT_TOLERANCE: f64 = 1e-4;

/// Up to this many discs, a ray gathers its candidates by looking at every disc
/// rather than through the grid.
const SCAN_ALL_UP_TO: usize = 64;

/// What the flat engine takes from 3D: a crawling Snakebot's speed by length, and
/// how long a chain is held at a low wall before it is over, by length and height.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlatCalibration {
    /// How quickly a robot's wheels follow a new command, seconds: the time
    /// constant of the first-order lag that a lone 3D robot's body speed shows
    /// (motor torque against the body's inertia and the shell's friction).
    pub wheel_lag_s: f64,
    /// A lone robot's settled speed over its wheels' rim speed, straight ahead.
    pub forward_scale: f64,
    /// A lone robot's settled turn rate over what its wheels imply, on the spot:
    /// 3D's wheels skid a little when they turn it.
    pub turn_scale: f64,
    /// What the encoders read over the distance the body travels, cruising: 3D's
    /// wheels slip a little, and odometry built on them drifts.
    pub encoder_scale: f64,
    /// Seconds by which the encoders run ahead of the body while it speeds up (and
    /// behind while it slows): their reading exceeds the body's speed by this
    /// times its acceleration.
    pub encoder_lead_s: f64,
    /// `(modules, m/s)`: a chain's speed on flat floor, ascending in modules.
    pub speed: Vec<(usize, f64)>,
    /// One row per measured chain length and wall height.
    pub climb: Vec<ClimbRow>,
}

/// One cell of the climbing table as the flat engine uses it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClimbRow {
    /// Modules in the chain.
    pub modules: usize,
    /// Wall height, metres.
    pub height: f64,
    /// Seconds the chain is held at the wall before it passes; absent when most
    /// 3D trials of this cell never crossed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_s: Option<f64>,
}

/// The table shipped with the project, measured by `snakeswarm calibrate flat` on
/// the built-in corridor's robots, physics and gait.
pub const BUILT_IN_TOML: &str = include_str!("../../../../calibration/flat.toml");

impl FlatCalibration {
    /// The shipped table ([`BUILT_IN_TOML`]).
    pub fn built_in() -> Self {
        // Part of the binary and covered by a test: failing here is our bug.
        Self::from_toml_str(BUILT_IN_TOML, "calibration/flat.toml (built in)")
            .expect("the built-in flat calibration is valid")
    }

    /// Parses and checks a table; `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let table: Self = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: origin.to_owned(),
            message: e.to_string(),
        })?;
        table
            .validate()
            .map_err(|(path, reason)| ScenarioError::Invalid {
                file: origin.to_owned(),
                path,
                reason,
            })?;
        Ok(table)
    }

    /// The table as TOML, as `calibrate flat` writes it.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a calibration always serialises")
    }

    fn validate(&self) -> Result<(), (String, String)> {
        if !(self.wheel_lag_s.is_finite() && self.wheel_lag_s >= 0.0) {
            return Err((
                "wheel_lag_s".into(),
                "needs a finite time of 0 s or more".into(),
            ));
        }
        for (field, ratio) in [
            ("forward_scale", self.forward_scale),
            ("turn_scale", self.turn_scale),
            ("encoder_scale", self.encoder_scale),
        ] {
            if !(ratio.is_finite() && ratio > 0.0 && ratio <= 2.0) {
                return Err((
                    field.into(),
                    "needs a finite ratio above 0 and at most 2".into(),
                ));
            }
        }
        if !(self.encoder_lead_s.is_finite() && self.encoder_lead_s.abs() < 1.0) {
            return Err((
                "encoder_lead_s".into(),
                "needs a finite time under 1 s either way".into(),
            ));
        }
        if self.speed.is_empty() {
            return Err(("speed".into(), "needs at least one chain length".into()));
        }
        for (k, (modules, v)) in self.speed.iter().enumerate() {
            if *modules == 0 || !(v.is_finite() && *v >= 0.0) {
                return Err((
                    format!("speed[{k}]"),
                    "needs modules >= 1 and a finite speed >= 0 m/s".into(),
                ));
            }
            if k > 0 && self.speed[k - 1].0 >= *modules {
                return Err((format!("speed[{k}]"), "chain lengths must ascend".into()));
            }
        }
        for (k, row) in self.climb.iter().enumerate() {
            let hold_ok = row.hold_s.is_none_or(|h| h.is_finite() && h >= 0.0);
            if row.modules == 0 || !(row.height.is_finite() && row.height > 0.0) || !hold_ok {
                return Err((
                    format!("climb[{k}]"),
                    "needs modules >= 1, a height > 0 m and a hold of 0 s or more".into(),
                ));
            }
        }
        Ok(())
    }

    /// A chain's crawling speed: the nearest measured length at or below `modules`
    /// (chains longer than any measured take the longest's), 0 below the shortest.
    pub fn speed(&self, modules: usize) -> f64 {
        self.speed
            .iter()
            .rfind(|(m, _)| *m <= modules)
            .map_or(0.0, |(_, v)| *v)
    }

    /// How long a chain of `modules` is held at a wall of `height` metres: from the
    /// longest measured length at or below `modules` and the lowest measured height
    /// at or above `height`, so that an unmeasured cell is judged conservatively.
    /// `None`: it cannot climb.
    pub fn hold(&self, modules: usize, height: f64) -> Option<f64> {
        let cell = self
            .climb
            .iter()
            .filter(|r| r.modules <= modules && r.height >= height - 1e-9)
            .max_by(|a, b| {
                a.modules
                    .cmp(&b.modules)
                    .then(b.height.total_cmp(&a.height))
            })?;
        cell.hold_s
    }
}

#[derive(Clone, Copy, Debug)]
struct Disc {
    x: f64,
    y: f64,
    heading: f64,
    /// `[cos, sin]` of `heading`, kept with it: they are wanted several times a step.
    dir: [f64; 2],
    /// Commanded rim speeds (left, right), m/s.
    command: (f64, f64),
    /// Rim speeds the wheels have reached, following `command` with the
    /// calibrated lag, m/s.
    rim: (f64, f64),
    /// Where the disc stood before the last step: `(x, y, heading)`, and that
    /// heading's `dir`.
    before: (f64, f64, f64, [f64; 2]),
    /// Rim speeds as the encoders read them: the disc's actual motion in the last
    /// step, with the calibrated slip (a robot pushing against a wall reads 0, so
    /// its odometry does not run away).
    measured: (f64, f64),
    /// The disc's forward speed over the last step, m/s.
    forward: f64,
    /// The pitch target: a chain told to bend is running its gait.
    pitch: f64,
    front: Option<usize>,
    rear: Option<usize>,
    /// The low wall (index into the walls) this module is being carried over, and
    /// whether eastward (it started west of the wall's middle).
    passing: Option<(usize, bool)>,
}

impl Disc {
    /// A disc at rest at `(x, y)`, facing `heading`, docked to nothing.
    fn at(x: f64, y: f64, heading: f64) -> Self {
        let dir = [heading.cos(), heading.sin()];
        Disc {
            x,
            y,
            heading,
            dir,
            command: (0.0, 0.0),
            rim: (0.0, 0.0),
            before: (x, y, heading, dir),
            measured: (0.0, 0.0),
            forward: 0.0,
            pitch: 0.0,
            front: None,
            rear: None,
            passing: None,
        }
    }
}

/// A chain held at a low wall: since when, by which wall, and the factor its
/// calibrated hold is scaled by (1 without noise).
#[derive(Clone, Copy, Debug)]
struct Hold {
    head: usize,
    wall: usize,
    since: f64,
    factor: f64,
}

/// `physics.flat_noise`: the spread of the factors, and where they are drawn from.
#[derive(Clone, Debug)]
struct Noise {
    spread: f64,
    rng: ChaCha8Rng,
}

impl Noise {
    fn factor(&mut self) -> f64 {
        1.0 + self.spread * self.rng.random_range(-1.0..1.0)
    }
}

/// The flat state of one trial.
pub struct Flat {
    discs: Vec<Disc>,
    walls: Vec<WallBox>,
    /// The walls that a disc can touch or see, by where it stands along x.
    strips: WallStrips,
    /// The footprints of the lintels over gaps, which only chains meet.
    lintels: Vec<WallBox>,
    radius: f64,
    track: f64,
    dt: f64,
    time: f64,
    ir_angles: Vec<f64>,
    /// Per disc, the heading its rays' `[cos, sin]` in `ray_dirs` were worked out
    /// for (NaN before the first cast).
    ray_heading: Vec<Cell<f64>>,
    /// Per disc, one `[cos, sin]` per IR ray.
    ray_dirs: Vec<Cell<[f64; 2]>>,
    ir_range: f64,
    capture_distance: f64,
    capture_cos: f64,
    calibration: FlatCalibration,
    /// The share of the gap to a new wheel command that the rims close in one
    /// step: the calibrated lag's exact step response.
    wheel_follow: f64,
    holds: Vec<Hold>,
    /// Noise on the calibrated holds and speed, when the scenario asks for it.
    noise: Option<Noise>,
    /// This trial's factor on the calibrated crawling speed.
    speed_factor: f64,
    /// The discs binned as they stand after the last step, for the rays.
    grid: Grid,
    /// This step's bodies, in a buffer kept from step to step.
    bodies: Bodies,
}

/// Every body of a step, each a free disc or a chain's modules head first.
#[derive(Clone, Debug, Default)]
struct Bodies {
    modules: Vec<usize>,
    /// Where each body's modules end in `modules`.
    ends: Vec<usize>,
    /// The body each disc belongs to.
    body_of: Vec<usize>,
}

impl Bodies {
    fn get(&self, b: usize) -> &[usize] {
        let start = if b == 0 { 0 } else { self.ends[b - 1] };
        &self.modules[start..self.ends[b]]
    }

    fn iter(&self) -> impl Iterator<Item = &[usize]> {
        (0..self.ends.len()).map(|b| self.get(b))
    }
}

impl Flat {
    /// Builds the arena's walls and places one disc at each start pose
    /// `(x, y, heading)`, with the scenario's calibration.
    pub fn new(
        scenario: &Scenario,
        arena: &Arena,
        starts: &[(f64, f64, f64)],
        calibration: FlatCalibration,
    ) -> Self {
        let r = &scenario.robot;
        let mut flat = Self {
            discs: starts
                .iter()
                .map(|&(x, y, heading)| Disc::at(x, y, heading))
                .collect(),
            walls: arena.walls.clone(),
            strips: WallStrips::new(&arena.walls, WallStrips::reach(r)),
            lintels: arena.lintels.iter().map(|l| l.footprint).collect(),
            radius: r.diameter / 2.0,
            track: r.wheel_track,
            dt: scenario.physics.control_step,
            time: 0.0,
            ir_angles: r.ir_angles_deg.iter().map(|a| a.to_radians()).collect(),
            ray_heading: vec![Cell::new(f64::NAN); starts.len()],
            ray_dirs: vec![Cell::new([0.0; 2]); starts.len() * r.ir_angles_deg.len()],
            ir_range: r.ir_range,
            capture_distance: scenario.docking.capture_distance,
            capture_cos: scenario.docking.capture_angle_deg.to_radians().cos(),
            wheel_follow: if calibration.wheel_lag_s > 0.0 {
                1.0 - (-scenario.physics.control_step / calibration.wheel_lag_s).exp()
            } else {
                1.0
            },
            calibration,
            holds: Vec::new(),
            noise: None,
            speed_factor: 1.0,
            bodies: Bodies::default(),
            grid: Grid::default(),
        };
        // Room for discs pushed a little off the floor's edge.
        let margin = 1.0;
        flat.grid = Grid::new(
            flat.radius * 2.0,
            (-margin, arena.length + margin),
            (-margin, arena.width + margin),
        );
        flat.grid.rebuild(&flat.discs);
        flat
    }

    /// Scales each chain's hold at a low wall, and this trial's crawling speed, by
    /// factors from `1 - spread` to `1 + spread`, drawn from `seed`
    /// (`physics.flat_noise`).
    pub fn with_noise(mut self, spread: f64, seed: u64) -> Self {
        let mut noise = Noise {
            spread,
            rng: ChaCha8Rng::seed_from_u64(seed),
        };
        self.speed_factor = noise.factor();
        self.noise = Some(noise);
        self
    }

    fn dir(&self, i: usize) -> [f64; 2] {
        self.discs[i].dir
    }

    /// The modules of the chain headed by `head`, head first.
    fn chain_from(&self, head: usize) -> Vec<usize> {
        let mut chain = vec![head];
        while let Some(next) = self.discs[*chain.last().expect("non-empty")].rear {
            chain.push(next);
        }
        chain
    }

    /// Fills `bodies` with every body: a free disc or a chain.
    fn find_bodies(&self, bodies: &mut Bodies) {
        bodies.modules.clear();
        bodies.ends.clear();
        bodies.body_of.resize(self.discs.len(), 0);
        for head in (0..self.discs.len()).filter(|&i| self.discs[i].front.is_none()) {
            let mut m = Some(head);
            while let Some(i) = m {
                bodies.modules.push(i);
                bodies.body_of[i] = bodies.ends.len();
                m = self.discs[i].rear;
            }
            bodies.ends.push(bodies.modules.len());
        }
    }

    /// Lays a chain's modules straight behind its first, one diameter apart.
    fn straighten(&mut self, chain: &[usize]) {
        let head = self.discs[chain[0]];
        let [c, s] = head.dir;
        for (k, &m) in chain.iter().enumerate().skip(1) {
            let back = k as f64 * 2.0 * self.radius;
            let d = &mut self.discs[m];
            d.x = head.x - back * c;
            d.y = head.y - back * s;
            d.heading = head.heading;
            d.dir = head.dir;
        }
    }

    /// Moves a body by its wheels and, for a chain whose gait runs, its crawl.
    fn drive(&mut self, chain: &[usize]) {
        let n = chain.len();
        let forward: f64 = chain
            .iter()
            .map(|&m| (self.discs[m].rim.0 + self.discs[m].rim.1) / 2.0)
            .sum::<f64>()
            / n as f64;
        // A lone robot drives and turns as a 3D one settles to; a chain's crawl and
        // turn are its own (below).
        let (forward_scale, turn_scale) = if n == 1 {
            (self.calibration.forward_scale, self.calibration.turn_scale)
        } else {
            (1.0, 1.0)
        };
        let v = forward * forward_scale
            + if self.crawling(chain) {
                self.calibration.speed(n) * self.speed_factor
            } else {
                0.0
            };
        // Wheels at the chain's ends skid sideways when it turns, so a long chain
        // turns slowly: the turn that balances each module's wheel pair against the
        // sideways drag of every module's offset from the middle.
        let mid = (n as f64 - 1.0) / 2.0;
        let half = self.track / 2.0;
        let drive: f64 = chain
            .iter()
            .map(|&m| (self.discs[m].rim.1 - self.discs[m].rim.0) * half)
            .sum();
        let resist: f64 = (0..n)
            .map(|k| {
                let s = (k as f64 - mid) * 2.0 * self.radius;
                2.0 * half * half + s * s
            })
            .sum();
        let omega = turn_scale * drive / resist;
        // Turn about the chain's middle, then advance.
        let head = chain[0];
        let [c, s] = self.dir(head);
        let off = mid * 2.0 * self.radius;
        let (cx, cy) = (self.discs[head].x - off * c, self.discs[head].y - off * s);
        let heading = self.discs[head].heading + omega * self.dt;
        // A body that does not turn keeps its direction: no trigonometry.
        let [c2, s2] = if heading.to_bits() == self.discs[head].heading.to_bits() {
            self.discs[head].dir
        } else {
            [heading.cos(), heading.sin()]
        };
        let d = &mut self.discs[head];
        d.heading = crate::robot::wrap_angle(heading);
        d.dir = if d.heading == heading {
            [c2, s2]
        } else {
            [d.heading.cos(), d.heading.sin()]
        };
        d.x = cx + off * c2 + v * self.dt * c2;
        d.y = cy + off * s2 + v * self.dt * s2;
        self.straighten(chain);
    }

    /// Whether a chain's gait runs: some module's pitch actuator is told to bend
    /// (a chain at rest holds every dock straight; the gait's clamped wave is
    /// never 0 at all modules at once).
    fn crawling(&self, chain: &[usize]) -> bool {
        chain.len() > 1 && chain.iter().any(|&m| self.discs[m].pitch.abs() > 1e-9)
    }

    /// Whether module `m` is blocked by wall `w`.
    fn blocks(&self, m: usize, w: usize) -> bool {
        self.discs[m].passing.is_none_or(|(p, _)| p != w)
    }

    /// The push that takes a disc at `(x, y)` out of `wall`, if it overlaps it.
    fn wall_push(&self, x: f64, y: f64, wall: &WallBox) -> Option<[f64; 2]> {
        let r = self.radius;
        if x < wall.x_min - r || x > wall.x_max + r || y < wall.y_min - r || y > wall.y_max + r {
            return None;
        }
        let px = x.clamp(wall.x_min, wall.x_max);
        let py = y.clamp(wall.y_min, wall.y_max);
        let (dx, dy) = (x - px, y - py);
        let d = dx.hypot(dy);
        if d >= r {
            return None;
        }
        if d > 1e-12 {
            return Some([dx / d * (r - d), dy / d * (r - d)]);
        }
        // The centre is inside the box: out through the nearest face.
        let exits = [
            (x - wall.x_min + r, [-1.0, 0.0]),
            (wall.x_max - x + r, [1.0, 0.0]),
            (y - wall.y_min + r, [0.0, -1.0]),
            (wall.y_max - y + r, [0.0, 1.0]),
        ];
        let (depth, n) = exits
            .into_iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("four faces");
        Some([n[0] * depth, n[1] * depth])
    }

    /// Resolves overlaps, moving whole chains and sharing each push between two
    /// bodies by mass (a chain weighs its modules): sweeps of disc against disc,
    /// then disc against wall, until no overlap deeper than a tenth of a
    /// millimetre is left. Walls come last in each sweep, so no disc ends inside
    /// one.
    fn resolve_contacts(&mut self, bodies: &Bodies) {
        let body_of = &bodies.body_of;
        let r = self.radius;
        // Pairs farther apart than this cannot touch; the margin lets rounding only
        // send more pairs on to the exact test.
        let apart2 = (2.0 * r * (1.0 + 1e-9)).powi(2);
        let mut grid = std::mem::take(&mut self.grid);
        let strips = std::mem::take(&mut self.strips);
        let mut deepest = 0.0_f64;
        for _ in 0..MAX_CONTACT_SWEEPS {
            deepest = 0.0;
            grid.rebuild(&self.discs);
            for i in 0..self.discs.len() {
                for j in grid.near(self.discs[i].x, self.discs[i].y, 1) {
                    let (bi, bj) = (body_of[i], body_of[j]);
                    if j <= i || bi == bj {
                        continue;
                    }
                    let dx = self.discs[j].x - self.discs[i].x;
                    let dy = self.discs[j].y - self.discs[i].y;
                    if dx * dx + dy * dy > apart2 {
                        continue;
                    }
                    let d = dx.hypot(dy);
                    if d >= 2.0 * r {
                        continue;
                    }
                    let (nx, ny) = if d > 1e-12 {
                        (dx / d, dy / d)
                    } else {
                        (1.0, 0.0)
                    };
                    let depth = 2.0 * r - d;
                    deepest = deepest.max(depth);
                    let (a, b) = (bodies.get(bi), bodies.get(bj));
                    let (mi, mj) = (a.len() as f64, b.len() as f64);
                    self.shift(a, [-nx * depth, -ny * depth], mj / (mi + mj));
                    self.shift(b, [nx * depth, ny * depth], mi / (mi + mj));
                }
            }
            for chain in bodies.iter() {
                for &m in chain {
                    // The walls in index order, as if every one were tried: a push
                    // that moves the disc to another strip goes on with that strip's
                    // walls after the last one tried, however far it went.
                    let mut walls = strips.near(self.discs[m].x);
                    let mut k = 0;
                    while let Some(&w) = walls.get(k) {
                        k += 1;
                        if !self.blocks(m, w) {
                            continue;
                        }
                        let wall = self.walls[w];
                        if let Some(p) = self.wall_push(self.discs[m].x, self.discs[m].y, &wall) {
                            deepest = deepest.max(p[0].hypot(p[1]));
                            self.shift(chain, p, 1.0);
                            walls = strips.near(self.discs[m].x);
                            k = walls.partition_point(|&v| v <= w);
                        }
                    }
                    if chain.len() < 2 {
                        continue;
                    }
                    for l in 0..self.lintels.len() {
                        let lintel = self.lintels[l];
                        let (x, y) = (self.discs[m].x, self.discs[m].y);
                        // A module that docked while under the lintel is let out the
                        // way it likes; pushed out through the nearest face, it was
                        // carried through the wall whenever that face was the far one.
                        if lintel.contains(x, y) {
                            continue;
                        }
                        if let Some(p) = self.wall_push(x, y, &lintel) {
                            deepest = deepest.max(p[0].hypot(p[1]));
                            self.shift(chain, p, 1.0);
                        }
                    }
                }
            }
            if deepest < CONTACT_TOLERANCE {
                break;
            }
        }
        // A last sweep that found no overlap moved nothing: the grid is current.
        if deepest > 0.0 {
            grid.rebuild(&self.discs);
        }
        self.grid = grid;
        self.strips = strips;
    }

    fn shift(&mut self, body: &[usize], by: [f64; 2], share: f64) {
        for &m in body {
            self.discs[m].x += by[0] * share;
            self.discs[m].y += by[1] * share;
        }
    }

    /// Holds each crawling chain whose head meets a low wall, and lets it over once
    /// it has been held as long as the calibration says; ends the pass of modules
    /// left in a part too short to climb, and clears the mark of modules that are
    /// past their wall.
    fn climb(&mut self, bodies: &Bodies) {
        let r = self.radius;
        let mut holds = Vec::new();
        for chain in bodies.iter() {
            if !self.crawling(chain) {
                continue;
            }
            let head = chain[0];
            let [c, s] = self.dir(head);
            // A point just ahead of the head's shell.
            let (x, y) = (
                self.discs[head].x + (r + 0.005) * c,
                self.discs[head].y + (r + 0.005) * s,
            );
            let Some(w) = (0..self.walls.len()).find(|&w| {
                self.walls[w].kind == BoxKind::Low
                    && self.blocks(head, w)
                    && self.walls[w].contains(x, y)
            }) else {
                continue;
            };
            let held = self.holds.iter().find(|h| h.head == head && h.wall == w);
            let (since, factor) = match held {
                Some(h) => (h.since, h.factor),
                None => (self.time, self.noise.as_mut().map_or(1.0, Noise::factor)),
            };
            match self.calibration.hold(chain.len(), self.walls[w].height) {
                Some(hold) if self.time - since >= hold * factor => {
                    let middle = (self.walls[w].x_min + self.walls[w].x_max) / 2.0;
                    for &m in chain {
                        self.discs[m].passing = Some((w, self.discs[m].x < middle));
                    }
                }
                _ => holds.push(Hold {
                    head,
                    wall: w,
                    since,
                    factor,
                }),
            }
        }
        self.holds = holds;
        // A chain that loses modules on the wall must carry itself over with what
        // is left, as in 3D: the modules of a part too short to climb, or of a
        // lone robot, fall back to the side they came from unless they are over
        // the top. Without this a module that left mid-pass drove on over the
        // wall alone, and evolution learnt to leave a Snakebot on every wall top.
        for chain in bodies.iter() {
            let climbs = |height| self.calibration.hold(chain.len(), height).is_some();
            for &m in chain {
                let Some((w, east)) = self.discs[m].passing else {
                    continue;
                };
                let wall = &self.walls[w];
                let x = self.discs[m].x;
                let beyond = |edge: f64| if east { x > edge } else { x < edge };
                let middle = (wall.x_min + wall.x_max) / 2.0;
                let far_face = if east { wall.x_max + r } else { wall.x_min - r };
                if beyond(far_face) || !(climbs(wall.height) || beyond(middle)) {
                    self.discs[m].passing = None;
                }
            }
        }
    }

    /// The nearest hit along a ray from `(x, y)` in direction `(c, s)` within
    /// `range`, among the `walls` and `discs` given.
    fn cast(
        &self,
        (x, y): (f64, f64),
        (c, s): (f64, f64),
        range: f64,
        walls: &[&WallBox],
        discs: &[usize],
    ) -> Option<f64> {
        let mut best = range;
        let mut hit = false;
        for wall in walls {
            if let Some(t) = ray_box(x, y, c, s, wall)
                && t <= best
            {
                best = t;
                hit = true;
            }
        }
        let r2 = self.radius * self.radius;
        for &j in discs {
            let d = &self.discs[j];
            let (ox, oy) = (d.x - x, d.y - y);
            let along = ox * c + oy * s;
            let off2 = ox * ox + oy * oy - along * along;
            if along < 0.0 || off2 > r2 {
                continue;
            }
            let t = along - (r2 - off2).sqrt();
            if t >= 0.0 && t <= best {
                best = t;
                hit = true;
            }
        }
        hit.then_some(best)
    }
}

/// The entry distance of a ray into a box's footprint, if it enters ahead.
fn ray_box(x: f64, y: f64, c: f64, s: f64, b: &WallBox) -> Option<f64> {
    let mut t0 = 0.0_f64;
    let mut t1 = f64::INFINITY;
    for (o, d, lo, hi) in [(x, c, b.x_min, b.x_max), (y, s, b.y_min, b.y_max)] {
        if d.abs() < 1e-12 {
            if o < lo || o > hi {
                return None;
            }
        } else {
            let (a, z) = ((lo - o) / d, (hi - o) / d);
            t0 = t0.max(a.min(z));
            t1 = t1.min(a.max(z));
        }
    }
    (t0 <= t1).then_some(t0)
}

/// Discs binned by a square grid over the arena, so that contacts and rays look
/// only at neighbours. The discs come out in bin order, and by disc within a bin,
/// which fixes the order in which contacts are resolved. Each bin's discs are
/// linked into a list, so a rebuild costs n whatever the arena's size, and a
/// neighbourhood is read without a search (a list sorted by bin, searched by
/// bisection for each neighbourhood, cost more even for 15 discs).
#[derive(Clone, Debug, Default)]
struct Grid {
    cell: f64,
    origin: [f64; 2],
    size: [usize; 2],
    /// Each bin's first disc, each disc's next in its bin ([`NONE`] ends a list),
    /// and the bins that hold any, to be emptied at the next rebuild without
    /// touching the rest.
    first: Vec<u32>,
    next: Vec<u32>,
    filled: Vec<u32>,
}

/// The walls binned by x: strip `k` lists, in ascending order, every wall that
/// comes within `reach` in x of some point of the strip. Contacts and rays then
/// look at the few walls around a disc, in the order they would have met them
/// among all, so nothing they find changes.
#[derive(Clone, Debug, Default)]
struct WallStrips {
    x0: f64,
    lists: Vec<Vec<usize>>,
}

impl WallStrips {
    const WIDTH: f64 = 0.25;
    /// Added to the farthest a disc reaches (a ray's end), a margin for rounding.
    const SLACK: f64 = 0.01;

    /// How far from a disc's centre the strips must hold walls: as far as the rays
    /// look for walls (the IR range and the diameter, as in `ir`), and the slack.
    fn reach(robot: &RobotSpec) -> f64 {
        robot.ir_range + robot.diameter + Self::SLACK
    }

    fn new(walls: &[WallBox], reach: f64) -> Self {
        if walls.is_empty() {
            return Self {
                x0: 0.0,
                lists: Vec::new(),
            };
        }
        let lo = walls.iter().map(|w| w.x_min).fold(f64::INFINITY, f64::min);
        let hi = walls
            .iter()
            .map(|w| w.x_max)
            .fold(f64::NEG_INFINITY, f64::max);
        // Beyond the strips no wall comes within `reach`.
        let x0 = lo - reach - Self::WIDTH;
        let n = ((hi + reach + Self::WIDTH - x0) / Self::WIDTH).ceil() as usize;
        let lists = (0..n)
            .map(|k| {
                let (a, b) = (
                    x0 + k as f64 * Self::WIDTH,
                    x0 + (k + 1) as f64 * Self::WIDTH,
                );
                (walls.iter().enumerate())
                    .filter(|(_, w)| w.x_min - reach <= b && w.x_max + reach >= a)
                    .map(|(i, _)| i)
                    .collect()
            })
            .collect();
        Self { x0, lists }
    }

    /// The walls that may come within `reach` of a disc whose centre is at `x`.
    fn near(&self, x: f64) -> &[usize] {
        // Truncation floors what is not negative (and NaN is neither).
        let k = (x - self.x0) / Self::WIDTH;
        match k >= 0.0 {
            true => self.lists.get(k as usize).map_or(&[], Vec::as_slice),
            false => &[],
        }
    }
}

/// The end of a bin's list of discs.
const NONE: u32 = u32::MAX;

impl Grid {
    /// An empty grid of `cell`-metre bins covering `[x0, x1] x [y0, y1]`.
    fn new(cell: f64, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> Self {
        let nx = ((x1 - x0) / cell).ceil() as usize + 1;
        let ny = ((y1 - y0) / cell).ceil() as usize + 1;
        Self {
            cell,
            origin: [x0, y0],
            size: [nx, ny],
            ..Self::default()
        }
    }

    /// The bin of `(x, y)`, clamped to the grid.
    fn bin(&self, x: f64, y: f64) -> (usize, usize) {
        // Clamped at 0 first, so truncation floors.
        let f = |v: f64, o: f64, n: usize| (((v - o) / self.cell).max(0.0) as usize).min(n - 1);
        (
            f(x, self.origin[0], self.size[0]),
            f(y, self.origin[1], self.size[1]),
        )
    }

    fn index(&self, x: f64, y: f64) -> usize {
        let (i, j) = self.bin(x, y);
        j * self.size[0] + i
    }

    fn rebuild(&mut self, discs: &[Disc]) {
        if self.first.is_empty() {
            self.first = vec![NONE; self.size[0] * self.size[1]];
        }
        for &b in &self.filled {
            self.first[b as usize] = NONE;
        }
        self.filled.clear();
        self.next.clear();
        self.next.resize(discs.len(), NONE);
        // Pushed on the front of their bin's list from the last disc back, so that
        // each list runs by disc.
        for (k, d) in discs.iter().enumerate().rev() {
            let b = self.index(d.x, d.y);
            if self.first[b] == NONE {
                self.filled.push(b as u32);
            }
            self.next[k] = self.first[b];
            self.first[b] = k as u32;
        }
    }

    /// Discs in the bins within `reach` bins of `(x, y)`, in bin order and by disc
    /// within a bin.
    fn near(&self, x: f64, y: f64, reach: usize) -> impl Iterator<Item = usize> + '_ {
        let (i, j) = self.bin(x, y);
        let (nx, ny) = (self.size[0], self.size[1]);
        let rows = j.saturating_sub(reach)..=(j + reach).min(ny - 1);
        let (c0, c1) = (i.saturating_sub(reach), (i + reach).min(nx - 1));
        rows.flat_map(move |row| {
            let mut bins = row * nx + c0..row * nx + c1 + 1;
            let mut at = NONE;
            std::iter::from_fn(move || {
                while at == NONE {
                    at = self.first[bins.next()?];
                }
                let k = at;
                at = self.next[k as usize];
                Some(k as usize)
            })
        })
    }
}

impl Engine for Flat {
    fn robot_count(&self) -> usize {
        self.discs.len()
    }

    fn set_wheel_speeds(&mut self, i: usize, left: f64, right: f64) {
        self.discs[i].command = (left, right);
    }

    fn set_pitch(&mut self, b: usize, pitch: f64) {
        self.discs[b].pitch = pitch;
    }

    fn set_front_connector(&mut self, b: usize, on: bool) -> Option<usize> {
        if !on {
            if let Some(a) = self.discs[b].front.take() {
                self.discs[a].rear = None;
            }
            return None;
        }
        if self.discs[b].front.is_some() {
            return None;
        }
        let front = self.connector(b, Connector::Front);
        let forward_b = self.dir(b);
        let a = (0..self.discs.len()).find(|&a| {
            let rear = self.connector(a, Connector::Rear);
            let fa = self.dir(a);
            a != b
                && self.discs[a].rear.is_none()
                && (rear[0] - front[0]).hypot(rear[1] - front[1]) <= self.capture_distance
                && fa[0] * forward_b[0] + fa[1] * forward_b[1] >= self.capture_cos
        })?;
        self.dock(b, a);
        Some(a)
    }

    // The link is rigid: the docker snaps into line behind the robot it holds,
    // and so does everything behind it.
    fn dock(&mut self, b: usize, a: usize) {
        self.discs[b].front = Some(a);
        self.discs[a].rear = Some(b);
        let mut head = a;
        while let Some(f) = self.discs[head].front {
            head = f;
        }
        let chain = self.chain_from(head);
        self.straighten(&chain);
        self.grid.rebuild(&self.discs);
    }

    fn step(&mut self) {
        let follow = self.wheel_follow;
        for d in &mut self.discs {
            d.before = (d.x, d.y, d.heading, d.dir);
            d.rim.0 += (d.command.0 - d.rim.0) * follow;
            d.rim.1 += (d.command.1 - d.rim.1) * follow;
        }
        let mut bodies = std::mem::take(&mut self.bodies);
        self.find_bodies(&mut bodies);
        for body in bodies.iter() {
            self.drive(body);
        }
        self.climb(&bodies);
        self.resolve_contacts(&bodies);
        self.bodies = bodies;
        let half = self.track / 2.0;
        for d in &mut self.discs {
            let (x, y, heading, [c, s]) = d.before;
            let forward = ((d.x - x) * c + (d.y - y) * s) / self.dt;
            let turn = crate::robot::wrap_angle(d.heading - heading) / self.dt;
            let encoder = forward * self.calibration.encoder_scale
                + self.calibration.encoder_lead_s * (forward - d.forward) / self.dt;
            d.forward = forward;
            d.measured = (encoder - turn * half, encoder + turn * half);
        }
        self.time += self.dt;
    }

    fn heading_dir(&self, i: usize, _heading: f64) -> [f64; 2] {
        self.discs[i].dir
    }

    fn pose(&self, i: usize) -> Pose {
        let d = &self.discs[i];
        // A disc being carried over a low wall rides on its top, as in 3D.
        let on = d.passing.map_or(0.0, |(w, _)| {
            let wall = &self.walls[w];
            if wall.distance(d.x, d.y) < self.radius {
                wall.height
            } else {
                0.0
            }
        });
        Pose {
            position: [d.x, d.y, self.radius + on],
            heading: d.heading,
            tilt: 0.0,
            roll: 0.0,
        }
    }

    // Rays are level at the shell's centre height: walls lower than that pass
    // under them, and so does the low wall a module is being carried over. Whatever
    // a ray can touch lies within the range plus two radii of the centre, so the
    // walls and discs are gathered once for all four rays. The squared reach is
    // widened a hair so that rounding can only let in more, never leave out one
    // a ray would hit.
    fn ir(&self, i: usize, out: &mut [Option<f64>]) {
        let d = &self.discs[i];
        let reach = self.ir_range + 2.0 * self.radius;
        let reach2 = (reach * (1.0 + 1e-9)).powi(2);
        let walls: SmallVec<[&WallBox; 8]> = (self.strips.near(d.x).iter())
            .map(|&w| (w, &self.walls[w]))
            .filter(|&(w, wall)| wall.height > self.radius && self.blocks(i, w))
            .filter(|(_, wall)| {
                let dx = (wall.x_min - d.x).max(d.x - wall.x_max).max(0.0);
                let dy = (wall.y_min - d.y).max(d.y - wall.y_max).max(0.0);
                dx * dx + dy * dy <= reach2
            })
            .map(|(_, wall)| wall)
            .collect();
        let within = |&j: &usize| {
            let (dx, dy) = (self.discs[j].x - d.x, self.discs[j].y - d.y);
            j != i && dx * dx + dy * dy <= reach2
        };
        // The nearest hit does not depend on the order in which discs are tried, so
        // a small swarm is simply scanned: cheaper than searching the grid's bins.
        let discs: SmallVec<[usize; 16]> = if self.discs.len() <= SCAN_ALL_UP_TO {
            (0..self.discs.len()).filter(within).collect()
        } else {
            let bins = (reach / self.grid.cell).ceil() as usize;
            self.grid.near(d.x, d.y, bins).filter(within).collect()
        };
        if walls.is_empty() && discs.is_empty() {
            // Nothing in reach: no ray can hit, so their directions are not needed.
            out.fill(None);
            return;
        }
        // The rays' directions are kept for the heading they were worked out for,
        // since a robot that waits or drives straight keeps its heading for many
        // steps.
        let rays = self.ir_angles.len();
        let cached = &self.ray_dirs[i * rays..(i + 1) * rays];
        if self.ray_heading[i].get().to_bits() != d.heading.to_bits() {
            self.ray_heading[i].set(d.heading);
            for (angle, dir) in self.ir_angles.iter().zip(cached) {
                let (s, c) = (d.heading + angle).sin_cos();
                dir.set([c, s]);
            }
        }
        for (dir, slot) in cached.iter().zip(out.iter_mut()) {
            let [c, s] = dir.get();
            let origin = (d.x + self.radius * c, d.y + self.radius * s);
            *slot = self.cast(origin, (c, s), self.ir_range, &walls, &discs);
        }
    }

    fn wheel_speeds(&self, i: usize) -> (f64, f64) {
        self.discs[i].measured
    }

    fn front_partner(&self, i: usize) -> Option<usize> {
        self.discs[i].front
    }

    fn rear_partner(&self, i: usize) -> Option<usize> {
        self.discs[i].rear
    }

    fn dock_yaw(&self, b: usize) -> Option<f64> {
        self.discs[b].front.map(|_| 0.0)
    }

    fn connector(&self, i: usize, which: Connector) -> [f64; 3] {
        let [c, s] = self.dir(i);
        let k = match which {
            Connector::Front => self.radius,
            Connector::Rear => -self.radius,
        };
        let d = &self.discs[i];
        [d.x + k * c, d.y + k * s, self.radius]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contacts are resolved in the order `near` lists the discs: by bin, row after
    /// row, and by disc within a bin. Checked against every disc's bin worked out
    /// afresh, over crowded bins, empty ones and discs off the grid (clamped),
    /// after a rebuild that has to empty the bins of the one before.
    #[test]
    fn the_grid_lists_discs_by_bin_and_by_disc_within_a_bin() {
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut uniform = |lo: f64, hi: f64| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
        };
        let discs: Vec<Disc> = (0..300)
            .map(|_| Disc::at(uniform(-1.5, 4.5), uniform(-1.5, 2.5), 0.0))
            .collect();
        let elsewhere: Vec<Disc> = (0..100)
            .map(|_| Disc::at(uniform(-1.5, 4.5), uniform(-1.5, 2.5), 0.0))
            .collect();
        let mut grid = Grid::new(0.07, (-1.0, 4.0), (-1.0, 2.0));
        grid.rebuild(&elsewhere);
        grid.rebuild(&discs);
        let (g, d) = (&grid, &discs);
        for _ in 0..500 {
            let (x, y) = (uniform(-1.5, 4.5), uniform(-1.5, 2.5));
            for reach in [1, 2] {
                let (i, j) = g.bin(x, y);
                let bins = |c: usize, n: usize| c.saturating_sub(reach)..=(c + reach).min(n - 1);
                let expected: Vec<usize> = bins(j, g.size[1])
                    .flat_map(|row| bins(i, g.size[0]).map(move |col| (col, row)))
                    .flat_map(|bin| (0..d.len()).filter(move |&k| g.bin(d[k].x, d[k].y) == bin))
                    .collect();
                let listed: Vec<usize> = grid.near(x, y, reach).collect();
                assert_eq!(listed, expected, "at ({x}, {y}), reach {reach}");
            }
        }
        let everything: Vec<usize> = grid.near(1.5, 0.5, 200).collect();
        assert_eq!(everything.len(), discs.len(), "every disc is in some bin");
    }

    /// Contacts and rays look only at the walls of a disc's strip, so a strip
    /// must hold every wall within reach of any point in it, in the walls' order.
    #[test]
    fn wall_strips_list_every_wall_within_reach_in_order() {
        let scenario = Scenario::built_in("corridor").expect("built in");
        let walls = Arena::new(&scenario).walls;
        let reach = WallStrips::reach(&scenario.robot);
        let strips = WallStrips::new(&walls, reach);
        let mut x = -1.0;
        while x < scenario.arena.length + 1.0 {
            let near = strips.near(x);
            let within: Vec<usize> = (walls.iter().enumerate())
                .filter(|(_, w)| (w.x_min - x).max(x - w.x_max) <= reach)
                .map(|(i, _)| i)
                .collect();
            assert!(near.is_sorted(), "at x = {x}: {near:?}");
            for w in &within {
                assert!(
                    near.contains(w),
                    "at x = {x}: wall {w} missing from {near:?}"
                );
            }
            x += 0.001;
        }
        assert!(strips.near(f64::NAN).is_empty());
        assert!(strips.near(-10.0).is_empty() && strips.near(1e6).is_empty());
        // The point of the strips: a disc in the open corridor meets only a few walls.
        assert!(
            strips.near(2.0).len() < walls.len() / 2,
            "{:?}",
            strips.near(2.0)
        );
    }
}
