//! The timeline of a trial: one row per robot per sample (the CLI samples once a
//! simulated second), so that any robot's hormone can be plotted against what it
//! sensed. Kept as columns, which is how plotting tools and numpy want it; the
//! CLI writes it as `timeline.csv`.

use std::fmt::Write;

use crate::World;

/// The columns, in the order `timeline.csv` gives them.
pub const COLUMNS: [&str; 12] = [
    "time_s",
    "robot",
    "state",
    "impatience",
    "x",
    "y",
    "z",
    "lowestPH",
    "requests",
    "largestModuleSize",
    "moduleImpact",
    "activity",
];

/// The samples of a trial so far, a vector per column of [`COLUMNS`].
#[derive(Clone, Debug, Default)]
pub struct Timeline {
    /// Simulated time of the sample, s.
    pub time_s: Vec<f64>,
    /// The robot's index.
    pub robot: Vec<u32>,
    /// The robot's state, 0 to 4 (§4).
    pub state: Vec<u8>,
    /// Its impatience.
    pub impatience: Vec<f64>,
    /// Its shell's centre, m.
    pub x: Vec<f64>,
    /// Its shell's centre, m.
    pub y: Vec<f64>,
    /// Its shell's centre, m.
    pub z: Vec<f64>,
    /// Table 2's `lowestPH`.
    pub lowest_ph: Vec<f64>,
    /// Table 2's `requests`.
    pub requests: Vec<f64>,
    /// Table 2's `largestModuleSize`.
    pub largest_module_size: Vec<f64>,
    /// Table 2's `moduleImpact`.
    pub module_impact: Vec<f64>,
    /// The protocol phase: available, approaching, waiting, ...
    pub activity: Vec<&'static str>,
}

impl Timeline {
    /// An empty timeline.
    pub fn new() -> Self {
        Self::default()
    }

    /// Samples rows.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Whether nothing has been sampled.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Adds one row per robot, as the world stands now.
    pub fn record(&mut self, world: &World) {
        for (i, r) in world.robots().iter().enumerate() {
            let [x, y, z] = r.pose.position;
            let h = world.hormone_of(i).unwrap_or_default();
            let p = h.perception;
            self.time_s.push(world.time());
            self.robot.push(i as u32);
            self.state.push(r.state.number());
            self.impatience.push(h.impatience);
            self.x.push(x);
            self.y.push(y);
            self.z.push(z);
            self.lowest_ph.push(p.lowest_ph);
            self.requests.push(p.requests);
            self.largest_module_size.push(p.largest_module_size);
            self.module_impact.push(p.module_impact);
            self.activity.push(r.activity);
        }
    }

    /// The timeline as `timeline.csv`: a header of [`COLUMNS`], then a line per row.
    pub fn to_csv(&self) -> String {
        let mut csv = COLUMNS.join(",");
        csv.push('\n');
        for i in 0..self.len() {
            // Writing to a String cannot fail.
            let _ = writeln!(
                csv,
                "{:.3},{},{},{:.4},{:.4},{:.4},{:.4},{:.2},{},{},{},{}",
                self.time_s[i],
                self.robot[i],
                self.state[i],
                self.impatience[i],
                self.x[i],
                self.y[i],
                self.z[i],
                self.lowest_ph[i],
                self.requests[i],
                self.largest_module_size[i],
                self.module_impact[i],
                self.activity[i]
            );
        }
        csv
    }
}
