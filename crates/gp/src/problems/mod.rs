//! Standard GP benchmark problems, and a runner that reports success rates.
//!
//! Each problem expresses fitness so that higher is better and has its own
//! success predicate:
//!
//! | problem   | fitness                                   | success           |
//! |-----------|-------------------------------------------|-------------------|
//! | `quartic` | −Σ\|error\| over 20 points                | all 20 within 0.01 |
//! | `ant`     | pellets eaten in 400 steps                | all 89            |
//! | `mux6`    | correct cases of 64                       | 64                |
//! | `parity4` | correct cases of 16                       | 16                |
//!
//! The benchmarks run with the paper's Table 3 operators
//! ([`Config::default`]), only population and generations changed. A run
//! stops at its first success.

pub mod ant;
pub mod boolean;
pub mod quartic;

use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;
use thiserror::Error;

use crate::evaluator::{Evaluation, Fitness, SerialEvaluator};
use crate::evolve::{Config, Run};
use crate::primitives::PrimitiveSet;
use crate::seed::run_seed;

pub use ant::SantaFeAnt;
pub use boolean::{EvenParity4, Multiplexer6};
pub use quartic::Quartic;

/// A benchmark problem: a fitness, its primitive set and its success test.
pub trait BenchmarkProblem: Fitness {
    /// The primitives trees are built from.
    fn primitives(&self) -> &PrimitiveSet;
    /// Whether an evaluation counts as solving the problem.
    fn is_success(&self, evaluation: &Evaluation) -> bool;
}

/// The benchmark problems by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Problem {
    /// Koza's quartic symbolic regression, x⁴ + x³ + x² + x.
    Quartic,
    /// The Santa Fe artificial ant trail.
    Ant,
    /// The 6-multiplexer.
    Mux6,
    /// Even-4 parity.
    Parity4,
}

impl Problem {
    /// Every problem, in a fixed order.
    pub const ALL: [Problem; 4] = [
        Problem::Quartic,
        Problem::Ant,
        Problem::Mux6,
        Problem::Parity4,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Problem::Quartic => "quartic",
            Problem::Ant => "ant",
            Problem::Mux6 => "mux6",
            Problem::Parity4 => "parity4",
        }
    }

    /// A fresh instance of the problem.
    pub fn instance(self) -> Box<dyn BenchmarkProblem> {
        match self {
            Problem::Quartic => Box::new(Quartic::new()),
            Problem::Ant => Box::new(SantaFeAnt::new()),
            Problem::Mux6 => Box::new(Multiplexer6::new()),
            Problem::Parity4 => Box::new(EvenParity4::new()),
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A problem name that is not one of `quartic`, `ant`, `mux6`, `parity4`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown problem `{0}` (expected quartic, ant, mux6 or parity4)")]
pub struct UnknownProblem(pub String);

impl FromStr for Problem {
    type Err = UnknownProblem;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Problem::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| UnknownProblem(s.to_string()))
    }
}

/// One benchmark run's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// The run's seed.
    pub seed: u64,
    /// Best fitness reached.
    pub best: f64,
    /// Generation of the first success, if any.
    pub success_generation: Option<usize>,
    /// Generations evaluated.
    pub generations: usize,
    /// Fitness calls made.
    pub evaluations: u64,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

/// What [`run_benchmark`] reports; serialises with at least the keys
/// `problem`, `runs`, `successes`, `median_best`, `mean_wall_s`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchmarkReport {
    /// Problem name.
    pub problem: String,
    /// Number of independent runs.
    pub runs: usize,
    /// Runs that found a solution.
    pub successes: usize,
    /// Median over runs of the best fitness reached.
    pub median_best: f64,
    /// Mean wall-clock seconds per run.
    pub mean_wall_s: f64,
    /// Population size used.
    pub population: usize,
    /// Generations allowed (initial included).
    pub generations: usize,
    /// Batch seed; run `i` used [`run_seed`]`(seed, i)`.
    pub seed: u64,
    /// Runs executed concurrently.
    pub threads: usize,
    /// Mean fitness calls per run.
    pub mean_evaluations: f64,
    /// Each run, in order.
    pub per_run: Vec<RunSummary>,
}

impl fmt::Display for BenchmarkReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: {} runs, population {}, {} generations",
            self.problem, self.runs, self.population, self.generations
        )?;
        writeln!(f, "  successes    {} / {}", self.successes, self.runs)?;
        writeln!(f, "  median best  {:?}", self.median_best)?;
        write!(f, "  mean wall    {:.3} s per run", self.mean_wall_s)
    }
}

/// Failure to run a benchmark.
#[derive(Debug, Error)]
pub enum BenchmarkError {
    /// The thread pool could not start.
    #[error("cannot start the thread pool: {0}")]
    Pool(#[from] rayon::ThreadPoolBuildError),
    /// A run failed.
    #[error(transparent)]
    Run(#[from] crate::evolve::RunError),
}

/// One run of `problem` with `config`, stopping at the first success.
pub fn run_once(
    problem: &dyn BenchmarkProblem,
    config: Config,
) -> Result<RunSummary, crate::evolve::RunError> {
    let start = Instant::now();
    let seed = config.seed;
    let mut run = Run::new(config, problem.primitives().clone(), None)?;
    let evaluator = SerialEvaluator::new(|g: &crate::tree::Genome, s: u64| problem.evaluate(g, s));
    let mut success_generation = None;
    while !run.is_finished() {
        let row = run.step_generation(&evaluator, &|_| {})?;
        if run.evaluations().iter().any(|e| problem.is_success(e)) {
            success_generation = Some(row.generation);
            break;
        }
    }
    Ok(RunSummary {
        seed,
        best: run.best().map_or(f64::MIN, |b| b.evaluation.fitness),
        success_generation,
        generations: run.generation(),
        evaluations: run.total_evaluations(),
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Runs `runs` independent runs of `problem` with the Table 3 operators,
/// `threads` runs at a time (0: one per core); each run evaluates serially,
/// which for these cheap problems beats parallel evaluation. Results do not
/// depend on `threads`, only the wall times do.
pub fn run_benchmark(
    problem: Problem,
    runs: usize,
    seed: u64,
    population: usize,
    generations: usize,
    threads: usize,
) -> Result<BenchmarkReport, BenchmarkError> {
    let instance = problem.instance();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let per_run: Vec<RunSummary> = pool.install(|| {
        (0..runs)
            .into_par_iter()
            .with_max_len(1)
            .map(|r| {
                let config = Config {
                    population,
                    generations,
                    seed: run_seed(seed, r as u64),
                    elites: Config::default().elites.min(population),
                    ..Config::default()
                };
                run_once(instance.as_ref(), config)
            })
            .collect::<Result<Vec<_>, _>>()
    })?;
    let mut bests: Vec<f64> = per_run.iter().map(|r| r.best).collect();
    bests.sort_by(f64::total_cmp);
    let median_best = match bests.len() {
        0 => 0.0,
        n if n % 2 == 1 => bests[n / 2],
        n => bests[n / 2 - 1] / 2.0 + bests[n / 2] / 2.0,
    };
    let n = runs.max(1) as f64;
    Ok(BenchmarkReport {
        problem: problem.name().to_string(),
        runs,
        successes: per_run
            .iter()
            .filter(|r| r.success_generation.is_some())
            .count(),
        median_best,
        mean_wall_s: per_run.iter().map(|r| r.wall_s).sum::<f64>() / n,
        population,
        generations,
        seed,
        threads: pool.current_num_threads(),
        mean_evaluations: per_run.iter().map(|r| r.evaluations as f64).sum::<f64>() / n,
        per_run,
    })
}
