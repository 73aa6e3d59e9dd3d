//! Fitness functions and the evaluators that run them, serially or on a
//! thread pool, with results always in job order.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::tree::Genome;

/// The result of evaluating one genome: a fitness to **maximise** and any
/// number of named extra figures (logged for the best individual).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Evaluation {
    /// Higher is better.
    pub fitness: f64,
    /// Named figures, in a fixed order chosen by the fitness function.
    pub extras: Vec<(String, f64)>,
    /// The seeds of the trials this evaluation was made from, one per repeat.
    /// A [`crate::Run`] fills them in, so that a genome whose evaluation is
    /// carried over from an earlier generation can still be replayed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seeds: Vec<u64>,
}

impl Evaluation {
    /// An evaluation with no extras.
    pub fn new(fitness: f64) -> Self {
        Self {
            fitness,
            ..Self::default()
        }
    }

    /// Adds a named extra figure.
    pub fn with(mut self, name: impl Into<String>, value: f64) -> Self {
        self.extras.push((name.into(), value));
        self
    }

    /// The extra called `name`, if present.
    pub fn extra(&self, name: &str) -> Option<f64> {
        self.extras.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }

    /// Replaces non-finite numbers, which JSON cannot hold and which would
    /// poison statistics: NaN becomes `f64::MIN` (the worst fitness), ±∞ the
    /// largest finite value of that sign.
    pub fn sanitized(mut self) -> Self {
        self.fitness = sanitize(self.fitness);
        for (_, v) in &mut self.extras {
            *v = sanitize(*v);
        }
        self
    }

    /// The mean of several evaluations: fitness and each extra (extras in
    /// first-seen order, each averaged over the evaluations that have it).
    pub fn mean(evals: &[Evaluation]) -> Evaluation {
        if evals.len() == 1 {
            return evals[0].clone();
        }
        let n = evals.len().max(1) as f64;
        let fitness = evals.iter().map(|e| e.fitness).sum::<f64>() / n;
        let mut extras: Vec<(String, f64, usize)> = Vec::new();
        for e in evals {
            for (name, v) in &e.extras {
                match extras.iter_mut().find(|(n, _, _)| n == name) {
                    Some(slot) => {
                        slot.1 += v;
                        slot.2 += 1;
                    }
                    None => extras.push((name.clone(), *v, 1)),
                }
            }
        }
        Evaluation {
            fitness,
            extras: extras
                .into_iter()
                .map(|(n, s, c)| (n, s / c as f64))
                .collect(),
            seeds: evals.iter().flat_map(|e| e.seeds.iter().copied()).collect(),
        }
        .sanitized()
    }
}

/// NaN to `f64::MIN`; infinities to the extreme finite values.
pub fn sanitize(x: f64) -> f64 {
    if x.is_nan() {
        f64::MIN
    } else {
        x.clamp(f64::MIN, f64::MAX)
    }
}

/// A fitness function. `seed` is the evaluation's own seed (see
/// [`crate::seed::eval_seed`]); a noisy fitness must draw all its randomness
/// from it so that runs are reproducible.
pub trait Fitness: Sync {
    /// Evaluates `genome`. Higher fitness is better.
    fn evaluate(&self, genome: &Genome, seed: u64) -> Evaluation;
}

impl<F> Fitness for F
where
    F: Fn(&Genome, u64) -> Evaluation + Sync,
{
    fn evaluate(&self, genome: &Genome, seed: u64) -> Evaluation {
        self(genome, seed)
    }
}

/// One evaluation to perform.
#[derive(Clone, Copy, Debug)]
pub struct Job<'a> {
    /// The genome.
    pub genome: &'a Genome,
    /// Its evaluation seed.
    pub seed: u64,
}

/// Runs a batch of evaluations. Implementations must return results in job
/// order, whatever order they compute them in.
pub trait Evaluator {
    /// Evaluates every job; `progress` is called with the number of jobs
    /// finished so far, from whichever thread finished one.
    fn evaluate(&self, jobs: &[Job<'_>], progress: &(dyn Fn(usize) + Sync)) -> Vec<Evaluation>;
}

/// Evaluates on the calling thread.
pub struct SerialEvaluator<F> {
    /// The fitness function.
    pub fitness: F,
}

impl<F: Fitness> SerialEvaluator<F> {
    /// Wraps a fitness function.
    pub fn new(fitness: F) -> Self {
        Self { fitness }
    }
}

impl<F: Fitness> Evaluator for SerialEvaluator<F> {
    fn evaluate(&self, jobs: &[Job<'_>], progress: &(dyn Fn(usize) + Sync)) -> Vec<Evaluation> {
        jobs.iter()
            .enumerate()
            .map(|(i, j)| {
                let e = self.fitness.evaluate(j.genome, j.seed).sanitized();
                progress(i + 1);
                e
            })
            .collect()
    }
}

/// Failure to start an evaluator's thread pool.
#[derive(Debug, Error)]
#[error("cannot start the evaluation thread pool: {0}")]
pub struct EvaluatorError(#[from] rayon::ThreadPoolBuildError);

/// Evaluates on its own rayon pool. Results are collected in job order, and
/// each job's seed is fixed beforehand, so the outcome is the same for any
/// number of threads.
pub struct ParallelEvaluator<F> {
    fitness: F,
    pool: rayon::ThreadPool,
}

impl<F: Fitness> ParallelEvaluator<F> {
    /// A pool of `threads` workers (0: one per available core).
    pub fn new(fitness: F, threads: usize) -> Result<Self, EvaluatorError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("gp-eval-{i}"))
            .build()?;
        Ok(Self { fitness, pool })
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// The wrapped fitness function.
    pub fn fitness(&self) -> &F {
        &self.fitness
    }
}

impl<F: Fitness> Evaluator for ParallelEvaluator<F> {
    fn evaluate(&self, jobs: &[Job<'_>], progress: &(dyn Fn(usize) + Sync)) -> Vec<Evaluation> {
        let done = AtomicUsize::new(0);
        self.pool.install(|| {
            jobs.par_iter()
                // Expensive fitness (the simulator) wants one job per task;
                // cheap fitness loses little to it.
                .with_max_len(1)
                .map(|j| {
                    let e = self.fitness.evaluate(j.genome, j.seed).sanitized();
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                    e
                })
                .collect()
        })
    }
}
