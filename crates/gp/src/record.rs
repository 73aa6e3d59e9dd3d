//! Records of a run: the logbook, the hall of fame, atomic file writes and
//! checkpoint errors.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::evaluator::{Evaluation, sanitize};
use crate::tree::Genome;

/// One logbook line: statistics of one evaluated generation.
///
/// Every field is a pure function of the run's seed and configuration except
/// `wall_seconds`, the only figure that differs between otherwise identical
/// runs (and the only one the reproducibility tests ignore).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogRow {
    /// Generation number, from 0 (the random initial population).
    pub generation: usize,
    /// Highest fitness in the generation.
    pub best: f64,
    /// Mean fitness.
    pub mean: f64,
    /// Median fitness (mean of the middle two for an even population).
    pub median: f64,
    /// Lowest fitness.
    pub worst: f64,
    /// Population standard deviation of fitness.
    pub std: f64,
    /// Mean genome size (nodes over all trees).
    pub mean_size: f64,
    /// Largest genome size.
    pub max_size: usize,
    /// Mean genome depth (deepest tree of each genome).
    pub mean_depth: f64,
    /// Deepest genome.
    pub max_depth: usize,
    /// Number of distinct genomes.
    pub distinct: usize,
    /// Fitness calls made in this generation (cache hits excluded, repeats included).
    pub evaluations: u64,
    /// Fitness calls made since the run began.
    pub total_evaluations: u64,
    /// Wall-clock seconds since the run began, summed over resumed sessions.
    pub wall_seconds: f64,
    /// The extra figures of the generation's best individual.
    pub best_extras: Vec<(String, f64)>,
}

impl LogRow {
    /// Computes a row from a generation's genomes and evaluations.
    pub fn from_population(
        generation: usize,
        genomes: &[Genome],
        evals: &[Evaluation],
        evaluations: u64,
        total_evaluations: u64,
        wall_seconds: f64,
    ) -> LogRow {
        let n = evals.len().max(1) as f64;
        let mut fit: Vec<f64> = evals.iter().map(|e| e.fitness).collect();
        let best_i = best_index(evals);
        fit.sort_by(f64::total_cmp);
        let median = if fit.is_empty() {
            0.0
        } else if fit.len() % 2 == 1 {
            fit[fit.len() / 2]
        } else {
            // Halve before adding so that two huge values cannot overflow.
            fit[fit.len() / 2 - 1] / 2.0 + fit[fit.len() / 2] / 2.0
        };
        let mean = fit.iter().map(|f| f / n).sum::<f64>();
        let var = fit.iter().map(|f| (f - mean) * (f - mean) / n).sum::<f64>();
        let sizes: Vec<usize> = genomes.iter().map(Genome::size).collect();
        let depths: Vec<usize> = genomes.iter().map(Genome::depth).collect();
        let distinct = genomes
            .iter()
            .collect::<std::collections::HashSet<_>>()
            .len();
        LogRow {
            generation,
            best: fit.last().copied().unwrap_or(0.0),
            mean: sanitize(mean),
            median: sanitize(median),
            worst: fit.first().copied().unwrap_or(0.0),
            std: sanitize(var.sqrt()),
            mean_size: sizes.iter().sum::<usize>() as f64 / n,
            max_size: sizes.iter().copied().max().unwrap_or(0),
            mean_depth: depths.iter().sum::<usize>() as f64 / n,
            max_depth: depths.iter().copied().max().unwrap_or(0),
            distinct,
            evaluations,
            total_evaluations,
            wall_seconds,
            best_extras: best_i.map(|i| evals[i].extras.clone()).unwrap_or_default(),
        }
    }

    /// The row with `wall_seconds` zeroed, for comparing runs.
    pub fn without_wall_time(&self) -> LogRow {
        LogRow {
            wall_seconds: 0.0,
            ..self.clone()
        }
    }
}

/// Index of the highest fitness, the lowest index on ties.
pub fn best_index(evals: &[Evaluation]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, e) in evals.iter().enumerate() {
        if best.is_none_or(|b| e.fitness > evals[b].fitness) {
            best = Some(i);
        }
    }
    best
}

/// The fixed logbook columns, before the best individual's extras.
pub const CSV_COLUMNS: [&str; 14] = [
    "generation",
    "best",
    "mean",
    "median",
    "worst",
    "std",
    "mean_size",
    "max_size",
    "mean_depth",
    "max_depth",
    "distinct",
    "evaluations",
    "total_evaluations",
    "wall_seconds",
];

/// The CSV header: fixed columns, then `best.<name>` for each extra the
/// first row's best individual reported.
pub fn csv_header(first: Option<&LogRow>) -> String {
    let mut h = CSV_COLUMNS.join(",");
    if let Some(r) = first {
        for (name, _) in &r.best_extras {
            h.push_str(",best.");
            h.push_str(&csv_field(name));
        }
    }
    h.push('\n');
    h
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One CSV line for `row`; extras are matched by name to the header's
/// `extra_names` (blank where absent). Reals use shortest round-trip formatting.
pub fn csv_line(row: &LogRow, extra_names: &[String]) -> String {
    let mut l = format!(
        "{},{:?},{:?},{:?},{:?},{:?},{:?},{},{:?},{},{},{},{},{:?}",
        row.generation,
        row.best,
        row.mean,
        row.median,
        row.worst,
        row.std,
        row.mean_size,
        row.max_size,
        row.mean_depth,
        row.max_depth,
        row.distinct,
        row.evaluations,
        row.total_evaluations,
        row.wall_seconds
    );
    for name in extra_names {
        l.push(',');
        if let Some((_, v)) = row.best_extras.iter().find(|(n, _)| n == name) {
            l.push_str(&format!("{v:?}"));
        }
    }
    l.push('\n');
    l
}

/// The whole logbook as CSV text.
pub fn logbook_csv(rows: &[LogRow]) -> String {
    let names = extra_names(rows);
    let mut s = csv_header(rows.first());
    for r in rows {
        s.push_str(&csv_line(r, &names));
    }
    s
}

/// Extra column names, fixed by the first row.
pub fn extra_names(rows: &[LogRow]) -> Vec<String> {
    rows.first()
        .map(|r| r.best_extras.iter().map(|(n, _)| n.clone()).collect())
        .unwrap_or_default()
}

/// One genome in the hall of fame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HallEntry {
    /// The genome.
    pub genome: Genome,
    /// Its evaluation when it entered.
    pub evaluation: Evaluation,
    /// The generation it entered in.
    pub generation: usize,
}

/// The best distinct genomes ever evaluated, best first. An entry leaves only
/// when a strictly fitter genome pushes it out, so the best-so-far is never
/// lost; ties keep the earlier genome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HallOfFame {
    capacity: usize,
    entries: Vec<HallEntry>,
}

impl HallOfFame {
    /// An empty hall with room for `capacity` genomes (at least one).
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity: capacity.max(1),
            entries: Vec::new(),
        }
    }

    /// Entries, best first.
    pub fn entries(&self) -> &[HallEntry] {
        &self.entries
    }

    /// The best genome ever seen.
    pub fn best(&self) -> Option<&HallEntry> {
        self.entries.first()
    }

    /// Offers a generation's individuals, in index order.
    pub fn update(&mut self, generation: usize, genomes: &[Genome], evals: &[Evaluation]) {
        for (g, e) in genomes.iter().zip(evals) {
            let full = self.entries.len() >= self.capacity;
            if full
                && self
                    .entries
                    .last()
                    .is_some_and(|w| e.fitness <= w.evaluation.fitness)
            {
                continue;
            }
            if self.entries.iter().any(|h| h.genome == *g) {
                continue;
            }
            // After every entry at least as fit, so ties keep the earlier one.
            let at = self
                .entries
                .iter()
                .position(|h| h.evaluation.fitness < e.fitness)
                .unwrap_or(self.entries.len());
            self.entries.insert(
                at,
                HallEntry {
                    genome: g.clone(),
                    evaluation: e.clone(),
                    generation,
                },
            );
            self.entries.truncate(self.capacity);
        }
    }
}

/// Why a checkpoint or record could not be written or read.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// A file operation failed; the cause is its `source`.
    #[error("{}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: io::Error,
    },
    /// The checkpoint is not valid JSON of the expected shape.
    #[error("{path}: invalid checkpoint: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// Written by an incompatible version of the engine.
    #[error("{path}: checkpoint format {found}, this engine reads {expected}")]
    Version {
        /// The file.
        path: PathBuf,
        /// Version in the file.
        found: u32,
        /// Version this engine writes.
        expected: u32,
    },
    /// Parses, but breaks an invariant (hand-edited or corrupted).
    #[error("{path}: inconsistent checkpoint: {reason}")]
    Inconsistent {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

pub(crate) fn io_err(path: &Path) -> impl FnOnce(io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` atomically: a `.tmp` file in the same directory
/// is written and fsynced, then renamed over `path`, so a reader (or a resume
/// after a crash) sees either the old file or the new one, never a torn one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    {
        let mut f = File::create(&tmp).map_err(io_err(&tmp))?;
        f.write_all(bytes).map_err(io_err(&tmp))?;
        f.sync_all().map_err(io_err(&tmp))?;
    }
    fs::rename(&tmp, path).map_err(io_err(path))?;
    // Persist the rename itself; not every platform lets a directory be
    // opened for syncing, and the data is already safe, so failure is ignored.
    if let Some(dir) = path.parent()
        && let Ok(d) = File::open(if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        })
    {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Appends `text` to `path` and syncs it.
pub(crate) fn append(path: &Path, text: &str) -> Result<(), CheckpointError> {
    let mut f = OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(io_err(path))?;
    f.write_all(text.as_bytes()).map_err(io_err(path))?;
    f.sync_data().map_err(io_err(path))
}
