//! Replays: a whole trial in one compact file, to watch in the viewer or to draw
//! snapshots from afterwards.
//!
//! The file is little-endian:
//!
//! | bytes | what |
//! |---|---|
//! | 8 | the magic `SSREPLAY` |
//! | 4 | the format version, [`VERSION`] |
//! | 4 | `h`, the length of the header |
//! | `h` | the header: UTF-8 JSON, [`ReplayHeader`] |
//! | to a multiple of 8 | zero padding |
//! | 8 per frame | each frame's simulated time, f64 |
//! | [`RECORD_BYTES`] per robot per frame | the robots, frame by frame, [`RobotFrame`] |
//! | 8 per field | each pheromone field's simulated time, f64 |
//! | 2 per cell per field | the fields, row-major with x fastest: the level in tenths, u16, saturating |
//!
//! A robot record is x, y, z, heading and impatience (NaN without a hormone) as
//! f32; the state, with bit 7 set on a chain's head, and the activity code as u8;
//! and the robot whose rear its front connector holds as u16 (65535: none).
//!
//! The recorder only reads the world, so recording never changes a trial.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::snapshot::{RobotMark, SnapshotScene, WallBox};
use super::{heat_map, title};
use crate::World;

/// The first bytes of every replay.
pub const MAGIC: &[u8; 8] = b"SSREPLAY";
/// The format version this build reads and writes.
pub const VERSION: u32 = 1;
/// Bytes of one robot in one frame.
pub const RECORD_BYTES: usize = 24;
/// The bit of a record's state byte that marks a chain's head.
const HEAD_BIT: u8 = 0x80;
/// Pheromone levels are kept in tenths.
pub const FIELD_SCALE: f32 = 0.1;
/// Robots are recorded at least this often per simulated second.
pub const FRAMES_PER_SECOND: f64 = 10.0;

/// Something that happened during the trial, at simulated time `t`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Event {
    /// A robot changed behaviour state.
    State {
        /// Simulated seconds.
        t: f64,
        /// The robot.
        robot: usize,
        /// The state it left.
        from: u8,
        /// The state it entered.
        to: u8,
    },
    /// A robot's front connector took hold of `to`'s rear.
    Dock {
        /// Simulated seconds.
        t: f64,
        /// The docker.
        robot: usize,
        /// The robot it holds.
        to: usize,
    },
    /// A robot's front connector let go of `from`.
    Undock {
        /// Simulated seconds.
        t: f64,
        /// The robot that let go.
        robot: usize,
        /// The robot it held.
        from: usize,
    },
    /// A checkpoint was visited for the first time.
    Checkpoint {
        /// Simulated seconds.
        t: f64,
        /// Its index in the header's `checkpoints`.
        index: usize,
    },
    /// A robot cleared all obstacles for the first time.
    Clear {
        /// Simulated seconds.
        t: f64,
        /// The robot.
        robot: usize,
    },
}

impl Event {
    /// When it happened, simulated seconds.
    pub fn time(&self) -> f64 {
        match *self {
            Event::State { t, .. }
            | Event::Dock { t, .. }
            | Event::Undock { t, .. }
            | Event::Checkpoint { t, .. }
            | Event::Clear { t, .. } => t,
        }
    }
}

/// What a replay says about itself and its trial: the JSON header.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReplayHeader {
    /// The resolved scenario, as TOML (`Scenario::from_toml_str` reads it back).
    pub scenario: String,
    /// The scenario's name.
    pub name: String,
    /// The trial's seed.
    pub seed: u64,
    /// Robots in every frame.
    pub robots: usize,
    /// Robot diameter, metres.
    pub diameter: f32,
    /// The hormone's threshold, the full turn of an impatience ring.
    pub threshold: f32,
    /// Corridor length and width, metres.
    pub arena: [f32; 2],
    /// Every wall as an axis-aligned box.
    pub walls: Vec<WallBox>,
    /// Checkpoint positions, metres.
    pub checkpoints: Vec<[f32; 2]>,
    /// x east of which a robot has cleared all obstacles.
    pub cleared_x: Option<f32>,
    /// The pheromone grid: cells along x and y, and the cell side, metres.
    pub grid: (usize, usize, f32),
    /// Which grid cells walls block, row-major with x fastest.
    pub grid_walls: Vec<bool>,
    /// Frames recorded.
    pub frames: usize,
    /// Pheromone fields recorded.
    pub fields: usize,
    /// The names of the activity codes in [`RobotFrame::activity`].
    pub activities: Vec<String>,
    /// What happened, in order of time.
    pub events: Vec<Event>,
    /// The trial's outcome, as `run --json` prints it.
    pub outcome: serde_json::Value,
}

/// One robot in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotFrame {
    /// Centre of the shell, metres.
    pub position: [f32; 3],
    /// Heading, radians, 0 = east, counter-clockwise positive.
    pub heading: f32,
    /// Impatience, when the robot's controller has a hormone.
    pub impatience: Option<f32>,
    /// Behaviour state 0..=4.
    pub state: u8,
    /// Index into the header's `activities`.
    pub activity: u8,
    /// The robot whose rear its front connector holds.
    pub docked_to: Option<u16>,
    /// Whether it is the head (module 0) of a chain.
    pub head: bool,
}

impl RobotFrame {
    fn encode(&self, out: &mut Vec<u8>) {
        for v in self.position {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&self.heading.to_le_bytes());
        out.extend_from_slice(&self.impatience.unwrap_or(f32::NAN).to_le_bytes());
        out.push(self.state | if self.head { HEAD_BIT } else { 0 });
        out.push(self.activity);
        out.extend_from_slice(&self.docked_to.unwrap_or(u16::MAX).to_le_bytes());
    }

    fn decode(b: &[u8]) -> Self {
        let f = |k: usize| f32::from_le_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
        let impatience = f(16);
        Self {
            position: [f(0), f(4), f(8)],
            heading: f(12),
            impatience: (!impatience.is_nan()).then_some(impatience),
            state: b[20] & !HEAD_BIT,
            activity: b[21],
            docked_to: Some(u16::from_le_bytes([b[22], b[23]])).filter(|&d| d != u16::MAX),
            head: b[20] & HEAD_BIT != 0,
        }
    }
}

/// A whole recorded trial, in memory.
#[derive(Clone, Debug)]
pub struct Replay {
    /// What the replay says about itself.
    pub header: ReplayHeader,
    /// Each frame's simulated time.
    pub frame_times: Vec<f64>,
    /// `frames * robots` robots, frame by frame.
    pub robots: Vec<RobotFrame>,
    /// Each field's simulated time.
    pub field_times: Vec<f64>,
    /// `fields * nx * ny` levels in tenths.
    pub fields: Vec<u16>,
}

/// Why a replay could not be read or written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", path.display())]
pub struct ReplayError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub kind: ReplayErrorKind,
}

/// What is wrong with a replay.
#[derive(Debug, thiserror::Error)]
pub enum ReplayErrorKind {
    /// The file could not be read.
    #[error("cannot read: {0}")]
    Io(#[from] std::io::Error),
    /// The first bytes are not a replay's.
    #[error("not a snakeswarm replay (no `SSREPLAY` at byte 0)")]
    Magic,
    /// Written by another version of the format.
    #[error("replay format version {found}, but this build reads version {VERSION} only")]
    Version {
        /// The file's version.
        found: u32,
    },
    /// The file ends before its contents do.
    #[error("truncated at byte {offset}: {what} needs {needed} bytes there, the file has {have}")]
    Truncated {
        /// Where the missing part starts.
        offset: usize,
        /// What is missing.
        what: &'static str,
        /// Bytes needed from `offset`.
        needed: usize,
        /// Bytes left from `offset`.
        have: usize,
    },
    /// Bytes follow the last field.
    #[error("{extra} unexpected bytes after the last field, at byte {offset}")]
    Trailing {
        /// Where they start.
        offset: usize,
        /// How many.
        extra: usize,
    },
    /// The header is not the JSON a replay holds.
    #[error("header at byte 16: {0}")]
    Header(String),
    /// A value is out of its range.
    #[error("at byte {offset}: {what}")]
    Corrupt {
        /// Where.
        offset: usize,
        /// What is wrong.
        what: String,
    },
}

/// Bytes before the binary part for a header of `h` bytes.
fn binary_start(h: usize) -> usize {
    (16 + h).div_ceil(8) * 8
}

impl Replay {
    /// The encoded file.
    pub fn to_bytes(&self) -> Vec<u8> {
        let header = serde_json::to_vec(&self.header).expect("a replay header always serialises");
        let start = binary_start(header.len());
        let mut out = Vec::with_capacity(
            start
                + 8 * (self.frame_times.len() + self.field_times.len())
                + RECORD_BYTES * self.robots.len()
                + 2 * self.fields.len(),
        );
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(header.len() as u32).to_le_bytes());
        out.extend_from_slice(&header);
        out.resize(start, 0);
        for t in &self.frame_times {
            out.extend_from_slice(&t.to_le_bytes());
        }
        for r in &self.robots {
            r.encode(&mut out);
        }
        for t in &self.field_times {
            out.extend_from_slice(&t.to_le_bytes());
        }
        for v in &self.fields {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    /// Reads the replay file at `path`.
    pub fn read(path: &Path) -> Result<Self, ReplayError> {
        let bytes = std::fs::read(path).map_err(|e| ReplayError {
            path: path.to_path_buf(),
            kind: e.into(),
        })?;
        Self::from_bytes(&bytes, path)
    }

    /// Decodes `bytes`, read from `path` (named in errors).
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, ReplayError> {
        Self::decode(bytes).map_err(|kind| ReplayError {
            path: path.to_path_buf(),
            kind,
        })
    }

    fn decode(bytes: &[u8]) -> Result<Self, ReplayErrorKind> {
        let mut c = Cursor { bytes, at: 0 };
        if c.take("the magic", 8).map_err(|_| ReplayErrorKind::Magic)? != MAGIC {
            return Err(ReplayErrorKind::Magic);
        }
        let u32_at = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        let found = u32_at(c.take("the version", 4)?);
        if found != VERSION {
            return Err(ReplayErrorKind::Version { found });
        }
        let h = u32_at(c.take("the header length", 4)?) as usize;
        let header: ReplayHeader = serde_json::from_slice(c.take("the header", h)?)
            .map_err(|e| ReplayErrorKind::Header(e.to_string()))?;
        let start = binary_start(h);
        c.take("the header's padding", start - 16 - h)?;
        if header.frames == 0 {
            return Err(ReplayErrorKind::Header(
                "a replay holds at least its first frame, this one none".to_string(),
            ));
        }
        let (nx, ny, _) = header.grid;
        let cells = nx
            .checked_mul(ny)
            .filter(|&c| c > 0 && header.grid_walls.len() == c)
            .ok_or_else(|| {
                ReplayErrorKind::Header(format!(
                    "grid {nx} x {ny} does not match its {} wall flags",
                    header.grid_walls.len()
                ))
            })?;
        let sized = |count: usize, each: usize, what: &str| {
            count.checked_mul(each).ok_or_else(|| {
                ReplayErrorKind::Header(format!("{count} {what} of {each} bytes overflow"))
            })
        };
        let frame_bytes = sized(header.frames, 8, "frame times")?;
        let frame_times = f64s(c.take("the frame times", frame_bytes)?);
        let record_count = sized(header.frames, header.robots, "robot records")?;
        let offset = c.at;
        let raw = c.take(
            "the robot records",
            sized(record_count, RECORD_BYTES, "robot records")?,
        )?;
        let robots: Vec<RobotFrame> = raw
            .chunks_exact(RECORD_BYTES)
            .map(RobotFrame::decode)
            .collect();
        let field_time_bytes = sized(header.fields, 8, "field times")?;
        let field_times = f64s(c.take("the field times", field_time_bytes)?);
        let field_bytes = sized(
            sized(header.fields, cells, "field cells")?,
            2,
            "field cells",
        )?;
        let fields = c
            .take("the pheromone fields", field_bytes)?
            .chunks_exact(2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]))
            .collect();
        if c.at != bytes.len() {
            return Err(ReplayErrorKind::Trailing {
                offset: c.at,
                extra: bytes.len() - c.at,
            });
        }
        for (k, r) in robots.iter().enumerate() {
            let bad = if r.state > 4 {
                Some(format!("state {} is not 0 to 4", r.state))
            } else if usize::from(r.activity) >= header.activities.len() {
                Some(format!("activity code {} has no name", r.activity))
            } else if r.docked_to.is_some_and(|d| usize::from(d) >= header.robots) {
                Some(format!(
                    "docked to robot {:?} of {}",
                    r.docked_to, header.robots
                ))
            } else if !r.position.iter().chain([&r.heading]).all(|v| v.is_finite()) {
                Some("a position or heading is not finite".to_string())
            } else {
                None
            };
            if let Some(what) = bad {
                return Err(ReplayErrorKind::Corrupt {
                    offset: offset + k * RECORD_BYTES,
                    what: format!(
                        "robot {} of frame {}: {what}",
                        k % header.robots.max(1),
                        k / header.robots.max(1)
                    ),
                });
            }
        }
        let ordered =
            |t: &[f64]| t.windows(2).all(|w| w[0] < w[1]) && t.iter().all(|t| t.is_finite());
        if !ordered(&frame_times) || !ordered(&field_times) {
            return Err(ReplayErrorKind::Corrupt {
                offset: start,
                what: "frame or field times are not finite and increasing".to_string(),
            });
        }
        Ok(Self {
            header,
            frame_times,
            robots,
            field_times,
            fields,
        })
    }

    /// The robots of frame `k`.
    pub fn frame(&self, k: usize) -> &[RobotFrame] {
        let n = self.header.robots;
        &self.robots[k * n..(k + 1) * n]
    }

    /// The last frame at or before `time` (the first frame before the first).
    pub fn frame_at(&self, time: f64) -> usize {
        self.frame_times
            .partition_point(|&t| t <= time + 1e-9)
            .saturating_sub(1)
    }

    /// Robots in each state 0..=4 in frame `k`.
    pub fn state_counts(&self, k: usize) -> [usize; 5] {
        let mut counts = [0; 5];
        for r in self.frame(k) {
            counts[usize::from(r.state.min(4))] += 1;
        }
        counts
    }

    /// The snapshot of the trial at `time`: the frame and the field last recorded
    /// by then, and the checkpoints visited by then.
    pub fn scene_at(&self, time: f64) -> SnapshotScene {
        let h = &self.header;
        let k = self.frame_at(time);
        let shown = self.frame_times.get(k).copied().unwrap_or(0.0);
        let radius = h.diameter / 2.0;
        let robots = self
            .frame(k)
            .iter()
            .map(|r| RobotMark {
                x: r.position[0],
                y: r.position[1],
                z: r.position[2],
                heading: r.heading,
                radius,
                state: r.state,
                impatience: r.impatience.map(|i| (i, h.threshold)),
                head: r.head,
                linked_to: r.docked_to.map(usize::from),
            })
            .collect();
        let (nx, ny, cell) = h.grid;
        let pheromone = (!self.field_times.is_empty()).then(|| {
            let f = self
                .field_times
                .partition_point(|&t| t <= shown + 1e-9)
                .saturating_sub(1);
            let cells = nx * ny;
            let values = self.fields[f * cells..(f + 1) * cells]
                .iter()
                .map(|&v| f32::from(v) * FIELD_SCALE)
                .collect();
            heat_map(nx, ny, cell, values, h.grid_walls.clone())
        });
        let mut visited = vec![false; h.checkpoints.len()];
        for e in &h.events {
            if let Event::Checkpoint { t, index } = *e
                && t <= shown + 1e-9
                && let Some(v) = visited.get_mut(index)
            {
                *v = true;
            }
        }
        SnapshotScene {
            title: title(&h.name, h.seed, shown),
            arena_length: h.arena[0],
            arena_width: h.arena[1],
            view_x: (0.0, h.arena[0]),
            walls: h.walls.clone(),
            robots,
            pheromone,
            checkpoints: h
                .checkpoints
                .iter()
                .zip(visited)
                .map(|(c, v)| (c[0], c[1], v))
                .collect(),
            cleared_x: h.cleared_x,
        }
    }
}

/// Reads a replay front to back, naming where it falls short.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, what: &'static str, needed: usize) -> Result<&'a [u8], ReplayErrorKind> {
        let have = self.bytes.len().saturating_sub(self.at);
        if needed > have {
            return Err(ReplayErrorKind::Truncated {
                offset: self.at,
                what,
                needed,
                have,
            });
        }
        let part = &self.bytes[self.at..self.at + needed];
        self.at += needed;
        Ok(part)
    }
}

fn f64s(b: &[u8]) -> Vec<f64> {
    b.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("chunks of 8")))
        .collect()
}

/// Records a trial while it runs: call [`Recorder::observe`] after every step.
#[derive(Clone, Debug)]
pub struct Recorder {
    header: ReplayHeader,
    frame_steps: u64,
    field_steps: u64,
    frame_times: Vec<f64>,
    robots: Vec<RobotFrame>,
    field_times: Vec<f64>,
    fields: Vec<u16>,
    activities: BTreeMap<&'static str, u8>,
    last: Vec<(u8, Option<usize>)>,
    visited: usize,
    cleared: Vec<bool>,
}

impl Recorder {
    /// Starts recording `world`, which has not stepped yet, and records its first frame.
    pub fn new(world: &World) -> Self {
        let s = world.scenario();
        let arena = world.arena();
        let grid = world.pheromone();
        let (nx, ny) = grid.dims();
        let dt = s.physics.control_step;
        let header = ReplayHeader {
            scenario: s.to_toml(),
            name: s.name.clone(),
            seed: world.seed(),
            robots: world.robots().len(),
            diameter: s.robot.diameter as f32,
            threshold: s.hormone.threshold as f32,
            arena: [arena.length as f32, arena.width as f32],
            walls: super::walls(arena),
            checkpoints: arena
                .checkpoints
                .iter()
                .map(|c| [c.0 as f32, c.1 as f32])
                .collect(),
            cleared_x: arena.cleared_x.map(|x| x as f32),
            grid: (nx, ny, grid.cell() as f32),
            grid_walls: grid.walls().to_vec(),
            frames: 0,
            fields: 0,
            activities: Vec::new(),
            events: Vec::new(),
            outcome: serde_json::Value::Null,
        };
        let mut recorder = Self {
            header,
            frame_steps: ((1.0 / FRAMES_PER_SECOND / dt).floor() as u64).max(1),
            field_steps: s.steps_for(1.0).max(1),
            frame_times: Vec::new(),
            robots: Vec::new(),
            field_times: Vec::new(),
            fields: Vec::new(),
            activities: BTreeMap::new(),
            last: world
                .robots()
                .iter()
                .map(|r| (r.state.number(), r.docked_to))
                .collect(),
            visited: 0,
            cleared: vec![false; world.robots().len()],
        };
        recorder.observe(world);
        recorder
    }

    /// Takes in the world after a step: its events, and a frame and a field when due.
    pub fn observe(&mut self, world: &World) {
        let t = world.time();
        for (i, r) in world.robots().iter().enumerate() {
            let (state, docked) = (r.state.number(), r.docked_to);
            let (last_state, last_docked) = self.last[i];
            if state != last_state {
                self.header.events.push(Event::State {
                    t,
                    robot: i,
                    from: last_state,
                    to: state,
                });
            }
            if docked != last_docked {
                if let Some(from) = last_docked {
                    self.header.events.push(Event::Undock { t, robot: i, from });
                }
                if let Some(to) = docked {
                    self.header.events.push(Event::Dock { t, robot: i, to });
                }
            }
            self.last[i] = (state, docked);
        }
        let m = world.metrics();
        if m.checkpoints_visited() != self.visited {
            let mut new: Vec<(f64, usize)> = m
                .visited_at
                .iter()
                .enumerate()
                .filter_map(|(index, v)| v.filter(|&at| at >= t - 1e-9).map(|at| (at, index)))
                .collect();
            new.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for (at, index) in new {
                self.header.events.push(Event::Checkpoint { t: at, index });
            }
            self.visited = m.checkpoints_visited();
        }
        for (robot, at) in m.cleared_at.iter().enumerate() {
            if at.is_some() && !self.cleared[robot] {
                self.cleared[robot] = true;
                self.header.events.push(Event::Clear { t, robot });
            }
        }
        let steps = world.steps();
        if steps.is_multiple_of(self.frame_steps) {
            self.push_frame(world);
        }
        if steps.is_multiple_of(self.field_steps) {
            self.field_times.push(t);
            let tenths = |v: &f32| (v / FIELD_SCALE).round().clamp(0.0, f32::from(u16::MAX)) as u16;
            self.fields
                .extend(world.pheromone().values().iter().map(tenths));
        }
    }

    fn push_frame(&mut self, world: &World) {
        self.frame_times.push(world.time());
        for (i, r) in world.robots().iter().enumerate() {
            let next = self.activities.len() as u8;
            let activity = *self.activities.entry(r.activity).or_insert(next);
            let p = r.pose.position;
            self.robots.push(RobotFrame {
                position: [p[0] as f32, p[1] as f32, p[2] as f32],
                heading: r.pose.heading as f32,
                impatience: world.hormone_of(i).map(|h| h.impatience as f32),
                state: r.state.number(),
                activity,
                docked_to: r.docked_to.map(|d| d as u16),
                head: r.module.is_some_and(|(_, id)| id == 0),
            });
        }
    }

    /// The replay of the trial so far, with `world`'s outcome; its last frame is
    /// the world as it is now.
    pub fn finish(mut self, world: &World) -> Replay {
        if self.frame_times.last().is_some_and(|&t| t < world.time()) {
            self.push_frame(world);
        }
        let mut header = self.header;
        header.frames = self.frame_times.len();
        header.fields = self.field_times.len();
        let mut names: Vec<(&str, u8)> = self.activities.into_iter().collect();
        names.sort_by_key(|n| n.1);
        header.activities = names.into_iter().map(|(n, _)| n.to_string()).collect();
        header.outcome =
            serde_json::to_value(world.outcome()).expect("an outcome always serialises");
        Replay {
            header,
            frame_times: self.frame_times,
            robots: self.robots,
            field_times: self.field_times,
            fields: self.fields,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::Scenario;

    fn recorded(seconds: f64) -> (Replay, World) {
        let mut world = World::new(Arc::new(Scenario::corridor()), 3);
        let mut rec = Recorder::new(&world);
        let end = world.scenario().steps_for(seconds);
        while world.steps() < end {
            world.step();
            rec.observe(&world);
        }
        (rec.finish(&world), world)
    }

    #[test]
    fn a_replay_reads_back_as_written_and_refuses_damage_by_offset() {
        let (replay, world) = recorded(3.0);
        assert!(replay.header.frames as f64 >= 3.0 * FRAMES_PER_SECOND);
        assert_eq!(replay.header.fields, 4, "at 0, 1, 2 and 3 s");
        let bytes = replay.to_bytes();
        let path = Path::new("r.ssr");
        let back = Replay::from_bytes(&bytes, path).unwrap();
        assert_eq!(back.robots, replay.robots);
        assert_eq!(back.fields, replay.fields);
        assert_eq!(back.header.events, replay.header.events);
        let last = back.frame(back.header.frames - 1);
        for (r, v) in last.iter().zip(world.robots()) {
            assert_eq!(r.position[0], v.pose.position[0] as f32);
            assert_eq!(r.state, v.state.number());
        }

        let err = Replay::from_bytes(&bytes[..bytes.len() - 10], path).unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("r.ssr: truncated at byte "), "{msg}");
        assert!(msg.contains("pheromone fields"), "{msg}");

        let mut other = bytes.clone();
        other[8] = 9;
        let msg = Replay::from_bytes(&other, path).unwrap_err().to_string();
        assert!(
            msg.contains("version 9") && msg.contains("version 1 only"),
            "{msg}"
        );

        let mut bad = bytes.clone();
        let h = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        let first_record = binary_start(h) + 8 * back.header.frames;
        bad[first_record + 20] = 7;
        let msg = Replay::from_bytes(&bad, path).unwrap_err().to_string();
        assert!(
            msg.contains(&format!("at byte {first_record}")) && msg.contains("state 7"),
            "{msg}"
        );
        assert!(
            Replay::from_bytes(b"PK\x03\x04", path)
                .unwrap_err()
                .to_string()
                .contains("not a snakeswarm replay")
        );
    }
}
