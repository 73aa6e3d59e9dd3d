//! The generational loop, its configuration, checkpoints and resumption.
//!
//! # One generation
//!
//! Generation 0 is ramped half-and-half. Each later generation is bred from
//! the previous one: the `elites` fittest are copied unchanged; the rest are
//! filled by binary (`tournament_size`) tournaments, with probability
//! `crossover_rate` two parents giving two children by subtree crossover,
//! otherwise the tournament winner copied; each non-elite newcomer is then
//! mutated with probability `mutation_rate`. All randomness of breeding comes
//! from one ChaCha8 generator held in the run state, on the calling thread.
//!
//! Each individual is then evaluated `repeats` times with seeds from
//! [`crate::seed::eval_seed`]`(seed, generation, index, repeat)`,
//! and the mean taken. With `cache` on (for deterministic fitness), a genome
//! identical to one of the previous generation (elites, copies) reuses that
//! evaluation, and duplicates within a generation are evaluated once, under
//! the seed of their first index.
//!
//! # Files (when the run has a directory)
//!
//! * `logbook.csv`: one row per generation, appended as the run goes.
//! * `best/gen-NNNNN.xml`: the best genome of each generation.
//! * `best.xml`, `hall_of_fame.json`: the best-so-far and the hall of fame.
//! * `checkpoint.json`: the whole run state, RNG included, rewritten
//!   atomically after every generation. [`Run::resume`] continues from it
//!   and produces exactly the logbook and population an uninterrupted run
//!   would have (wall-clock seconds aside).
//!
//! `generations` counts every evaluated generation including the initial
//! one: 40 means generations 0 to 39.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::evaluator::{Evaluation, Evaluator, Job};
use crate::init::ramped_half_and_half;
use crate::operators::{MutationWeights, OperatorConfig, crossover, mutate, tournament};
use crate::primitives::{PrimitiveError, PrimitiveSet};
use crate::record::{
    CheckpointError, HallEntry, HallOfFame, LogRow, append, csv_header, csv_line, extra_names,
    io_err, logbook_csv, write_atomic,
};
use crate::seed::eval_seed;
use crate::tree::Genome;
use crate::xml::write_genome;

/// Everything that shapes a run. Defaults are the paper's Table 3.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Name of each tree of a genome (one per robot state for the simulator).
    pub tree_names: Vec<String>,
    /// Individuals per generation.
    pub population: usize,
    /// Fittest individuals copied unchanged into the next generation.
    pub elites: usize,
    /// Contestants per tournament.
    pub tournament_size: usize,
    /// Probability that a breeding step is crossover rather than a copy.
    pub crossover_rate: f64,
    /// Probability that a newly bred individual is then mutated.
    pub mutation_rate: f64,
    /// Which mutation operator a mutated individual gets.
    pub mutation: MutationWeights,
    /// Limits and operator parameters.
    pub operators: OperatorConfig,
    /// Smallest initial tree depth.
    pub init_min_depth: usize,
    /// Largest initial tree depth.
    pub init_max_depth: usize,
    /// Generations to evaluate, the initial one included.
    pub generations: usize,
    /// Stop once the best fitness reaches this.
    pub target_fitness: Option<f64>,
    /// Stop once this many fitness calls have been made (checked between generations).
    pub max_evaluations: Option<u64>,
    /// Stop once this much wall time has passed (checked between generations).
    pub max_wall_seconds: Option<f64>,
    /// Evaluations per individual (different seeds); the fitness is their mean.
    pub repeats: usize,
    /// Reuse evaluations of identical genomes; turn off for noisy fitness.
    pub cache: bool,
    /// Genomes kept in the hall of fame.
    pub hall_of_fame: usize,
    /// The run's seed.
    pub seed: u64,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            tree_names: vec!["main".to_string()],
            population: 200,
            elites: 10,
            tournament_size: 2,
            crossover_rate: 0.9,
            mutation_rate: 0.02,
            mutation: MutationWeights::default(),
            operators: OperatorConfig::default(),
            init_min_depth: 2,
            init_max_depth: 6,
            generations: 40,
            target_fitness: None,
            max_evaluations: None,
            max_wall_seconds: None,
            repeats: 1,
            cache: true,
            hall_of_fame: 10,
            seed: 0,
        }
    }
}

impl Config {
    /// Checks that the numbers make sense together.
    pub fn validate(&self) -> Result<(), RunError> {
        let bad = |m: &str| Err(RunError::InvalidConfig(m.to_string()));
        if self.tree_names.is_empty() {
            return bad("at least one tree name is needed");
        }
        let mut names = self.tree_names.clone();
        names.sort();
        names.dedup();
        if names.len() != self.tree_names.len() {
            return bad("tree names must be distinct");
        }
        if self.population == 0 {
            return bad("population must be at least 1");
        }
        if self.elites > self.population {
            return bad("elites cannot exceed the population");
        }
        if self.tournament_size == 0 {
            return bad("tournament size must be at least 1");
        }
        let p = |x: f64| (0.0..=1.0).contains(&x);
        if !p(self.crossover_rate)
            || !p(self.mutation_rate)
            || !p(self.operators.internal_node_prob)
        {
            return bad("probabilities must lie in [0, 1]");
        }
        let w = &self.mutation;
        let ws = [w.subtree, w.point, w.constant];
        if ws.iter().any(|x| !x.is_finite() || *x < 0.0) || ws.iter().sum::<f64>() <= 0.0 {
            return bad("mutation weights must be non-negative with a positive sum");
        }
        if self.init_min_depth > self.init_max_depth {
            return bad("init_min_depth exceeds init_max_depth");
        }
        if self.init_min_depth > self.operators.limits.max_depth {
            return bad("initial depth exceeds the depth limit");
        }
        if self.operators.limits.max_nodes == 0 {
            return bad("the node limit must be at least 1");
        }
        if self.generations == 0 {
            return bad("generations must be at least 1");
        }
        if self.repeats == 0 {
            return bad("repeats must be at least 1");
        }
        if !self.operators.constant_sigma.is_finite() || self.operators.constant_sigma < 0.0 {
            return bad("constant_sigma must be a non-negative number");
        }
        Ok(())
    }
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// All configured generations were evaluated.
    Generations,
    /// The best fitness reached `target_fitness`.
    TargetFitness,
    /// `max_evaluations` fitness calls were made.
    EvaluationBudget,
    /// `max_wall_seconds` elapsed.
    WallTime,
}

/// What a per-generation callback tells [`Run::run_to_end`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Go on to the next generation.
    Continue,
    /// Stop now; the checkpoint already written lets the run be resumed.
    Stop,
}

/// How [`Run::run_to_end`] returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The run met a termination criterion.
    Finished(StopReason),
    /// The callback asked to stop; the run can be resumed.
    Interrupted,
}

/// Evaluation progress within a generation, for progress bars.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Generation being evaluated.
    pub generation: usize,
    /// Fitness calls finished in this generation.
    pub done: usize,
    /// Fitness calls this generation needs.
    pub total: usize,
}

/// Errors of a run.
#[derive(Debug, Error)]
pub enum RunError {
    /// The configuration is unusable.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// The primitive set is unusable.
    #[error("invalid primitive set: {0}")]
    Primitives(#[from] PrimitiveError),
    /// Reading or writing records failed.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The directory already holds a run.
    #[error("{0} already holds a run (checkpoint.json); resume it or choose another directory")]
    AlreadyExists(PathBuf),
    /// The run has already met a termination criterion.
    #[error("the run has finished ({0:?})")]
    Finished(StopReason),
}

/// Version of the checkpoint layout.
pub const CHECKPOINT_FORMAT: u32 = 1;

/// Name of the checkpoint file in a run directory.
pub const CHECKPOINT_FILE: &str = "checkpoint.json";
/// Name of the logbook file in a run directory.
pub const LOGBOOK_FILE: &str = "logbook.csv";

/// The best genome of one generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationBest {
    /// Generation number.
    pub generation: usize,
    /// Index in that generation's population.
    pub index: usize,
    /// The genome.
    pub genome: Genome,
    /// Its evaluation.
    pub evaluation: Evaluation,
}

/// Everything a checkpoint holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct State {
    format: u32,
    config: Config,
    primitives: PrimitiveSet,
    /// Generations evaluated so far.
    generation: usize,
    population: Vec<Genome>,
    evaluations: Vec<Evaluation>,
    rng: ChaCha8Rng,
    hall_of_fame: HallOfFame,
    logbook: Vec<LogRow>,
    best_per_generation: Vec<GenerationBest>,
    total_evaluations: u64,
    wall_seconds: f64,
    stop: Option<StopReason>,
}

/// An evolutionary run: create with [`Run::new`] or [`Run::resume`], then
/// drive with [`Run::step_generation`] or [`Run::run_to_end`].
pub struct Run {
    state: State,
    dir: Option<PathBuf>,
    session_start: Instant,
    wall_at_session_start: f64,
}

impl Run {
    /// Starts a run. With a directory, records and checkpoints go there (it
    /// is created if needed and must not already hold a checkpoint); without
    /// one, records stay in memory.
    pub fn new(
        config: Config,
        primitives: PrimitiveSet,
        dir: Option<&Path>,
    ) -> Result<Run, RunError> {
        config.validate()?;
        primitives.validate()?;
        if let Some(d) = dir {
            if d.join(CHECKPOINT_FILE).exists() {
                return Err(RunError::AlreadyExists(d.to_path_buf()));
            }
            fs::create_dir_all(d.join("best")).map_err(io_err(d))?;
        }
        let state = State {
            format: CHECKPOINT_FORMAT,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            hall_of_fame: HallOfFame::new(config.hall_of_fame),
            config,
            primitives,
            generation: 0,
            population: Vec::new(),
            evaluations: Vec::new(),
            logbook: Vec::new(),
            best_per_generation: Vec::new(),
            total_evaluations: 0,
            wall_seconds: 0.0,
            stop: None,
        };
        Ok(Run {
            state,
            dir: dir.map(Path::to_path_buf),
            session_start: Instant::now(),
            wall_at_session_start: 0.0,
        })
    }

    /// Continues the run whose checkpoint is in `dir`. The logbook file is
    /// rewritten from the checkpoint, dropping any row written after it (a
    /// generation interrupted between its log line and its checkpoint is
    /// simply done again, identically).
    pub fn resume(dir: &Path) -> Result<Run, RunError> {
        let path = dir.join(CHECKPOINT_FILE);
        let bytes = fs::read(&path).map_err(io_err(&path))?;
        let state = read_checkpoint(&bytes, &path)?;
        fs::create_dir_all(dir.join("best")).map_err(io_err(dir))?;
        write_atomic(
            &dir.join(LOGBOOK_FILE),
            logbook_csv(&state.logbook).as_bytes(),
        )?;
        Ok(Run {
            wall_at_session_start: state.wall_seconds,
            state,
            dir: Some(dir.to_path_buf()),
            session_start: Instant::now(),
        })
    }

    /// Checks a checkpoint's bytes as [`Run::resume`] does, without touching the
    /// disk; `path` names it in errors. For tools that vet or fuzz checkpoints.
    pub fn check_checkpoint(bytes: &[u8], path: &Path) -> Result<(), RunError> {
        read_checkpoint(bytes, path).map(|_| ())
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.state.config
    }

    /// The primitive set.
    pub fn primitives(&self) -> &PrimitiveSet {
        &self.state.primitives
    }

    /// The run directory, if any.
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// Generations evaluated so far.
    pub fn generation(&self) -> usize {
        self.state.generation
    }

    /// The latest evaluated population (empty before the first generation).
    pub fn population(&self) -> &[Genome] {
        &self.state.population
    }

    /// Evaluations of [`Run::population`], index for index.
    pub fn evaluations(&self) -> &[Evaluation] {
        &self.state.evaluations
    }

    /// The logbook so far.
    pub fn logbook(&self) -> &[LogRow] {
        &self.state.logbook
    }

    /// The best genome of each generation so far.
    pub fn best_per_generation(&self) -> &[GenerationBest] {
        &self.state.best_per_generation
    }

    /// The hall of fame.
    pub fn hall_of_fame(&self) -> &HallOfFame {
        &self.state.hall_of_fame
    }

    /// The best genome ever evaluated.
    pub fn best(&self) -> Option<&HallEntry> {
        self.state.hall_of_fame.best()
    }

    /// Fitness calls made so far.
    pub fn total_evaluations(&self) -> u64 {
        self.state.total_evaluations
    }

    /// Why the run ended, if it has.
    pub fn stop_reason(&self) -> Option<StopReason> {
        self.state.stop
    }

    /// Whether the run has met a termination criterion.
    pub fn is_finished(&self) -> bool {
        self.state.stop.is_some()
    }

    /// Wall-clock seconds over all sessions of this run.
    pub fn wall_seconds(&self) -> f64 {
        self.wall_at_session_start + self.session_start.elapsed().as_secs_f64()
    }

    /// A genome as an XML document with this run's tree names.
    pub fn genome_xml(&self, genome: &Genome) -> String {
        write_genome(
            genome,
            &self.state.primitives,
            &self.state.config.tree_names,
        )
    }

    /// Changes the number of generations (e.g. to extend a finished run).
    /// A run that had stopped for its generation count is reopened if the
    /// new count lies beyond the generations done.
    pub fn set_generations(&mut self, generations: usize) -> Result<(), RunError> {
        if generations == 0 {
            return Err(RunError::InvalidConfig(
                "generations must be at least 1".into(),
            ));
        }
        self.state.config.generations = generations;
        if self.state.stop == Some(StopReason::Generations) && self.state.generation < generations {
            self.state.stop = None;
        }
        Ok(())
    }

    fn breed(&mut self) -> Vec<Genome> {
        let s = &mut self.state;
        let cfg = &s.config;
        let fit: Vec<f64> = s.evaluations.iter().map(|e| e.fitness).collect();
        let mut order: Vec<usize> = (0..fit.len()).collect();
        // Stable: among equals the lower index is the elite.
        order.sort_by(|&a, &b| fit[b].total_cmp(&fit[a]));
        let mut next: Vec<Genome> = order[..cfg.elites.min(order.len())]
            .iter()
            .map(|&i| s.population[i].clone())
            .collect();
        let rng = &mut s.rng;
        let maybe_mutate = |g: Genome, rng: &mut ChaCha8Rng| {
            if cfg.mutation_rate > 0.0 && rng.random_bool(cfg.mutation_rate) {
                mutate(&g, &s.primitives, &cfg.operators, &cfg.mutation, rng)
            } else {
                g
            }
        };
        while next.len() < cfg.population {
            if rng.random_bool(cfg.crossover_rate) {
                let a = tournament(&fit, cfg.tournament_size, rng);
                let b = tournament(&fit, cfg.tournament_size, rng);
                let (c1, c2) = crossover(&s.population[a], &s.population[b], &cfg.operators, rng);
                let c1 = maybe_mutate(c1, rng);
                next.push(c1);
                if next.len() < cfg.population {
                    let c2 = maybe_mutate(c2, rng);
                    next.push(c2);
                }
            } else {
                let a = tournament(&fit, cfg.tournament_size, rng);
                let c = maybe_mutate(s.population[a].clone(), rng);
                next.push(c);
            }
        }
        next
    }

    /// Breeds (or, first, initialises) and evaluates one generation, records
    /// it, and writes the checkpoint. Returns the new logbook row.
    pub fn step_generation<E: Evaluator + ?Sized>(
        &mut self,
        evaluator: &E,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<LogRow, RunError> {
        if let Some(r) = self.state.stop {
            return Err(RunError::Finished(r));
        }
        let generation = self.state.generation;
        let population = if generation == 0 {
            let c = &self.state.config;
            ramped_half_and_half(
                &self.state.primitives,
                &mut self.state.rng,
                c.population,
                c.tree_names.len(),
                c.init_min_depth,
                c.init_max_depth,
                &c.operators.limits,
            )
        } else {
            self.breed()
        };
        let (evals, calls) = self.evaluate(generation, &population, evaluator, progress);
        self.record(generation, population, evals, calls)
    }

    /// Evaluates a population, reusing cached results where allowed.
    fn evaluate<E: Evaluator + ?Sized>(
        &self,
        generation: usize,
        population: &[Genome],
        evaluator: &E,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> (Vec<Evaluation>, u64) {
        enum Source {
            Known(Evaluation),
            SameAs(usize),
            Jobs(usize),
        }
        let cfg = &self.state.config;
        let mut previous: HashMap<u64, Vec<usize>> = HashMap::new();
        let mut current: HashMap<u64, Vec<usize>> = HashMap::new();
        if cfg.cache {
            for (i, g) in self.state.population.iter().enumerate() {
                previous.entry(g.hash64()).or_default().push(i);
            }
        }
        let mut sources = Vec::with_capacity(population.len());
        let mut jobs: Vec<Job<'_>> = Vec::new();
        for (i, g) in population.iter().enumerate() {
            if cfg.cache {
                let h = g.hash64();
                if let Some(&j) = previous
                    .get(&h)
                    .and_then(|v| v.iter().find(|&&j| self.state.population[j] == *g))
                {
                    sources.push(Source::Known(self.state.evaluations[j].clone()));
                    continue;
                }
                let same = current.entry(h).or_default();
                if let Some(&j) = same.iter().find(|&&j| population[j] == *g) {
                    sources.push(Source::SameAs(j));
                    continue;
                }
                same.push(i);
            }
            sources.push(Source::Jobs(jobs.len()));
            for r in 0..cfg.repeats {
                jobs.push(Job {
                    genome: g,
                    seed: eval_seed(cfg.seed, generation as u64, i as u64, r as u64),
                });
            }
        }
        let total = jobs.len();
        let seeds: Vec<u64> = jobs.iter().map(|j| j.seed).collect();
        progress(Progress {
            generation,
            done: 0,
            total,
        });
        let results = if jobs.is_empty() {
            Vec::new()
        } else {
            evaluator.evaluate(&jobs, &|done| {
                progress(Progress {
                    generation,
                    done,
                    total,
                })
            })
        };
        assert_eq!(
            results.len(),
            jobs.len(),
            "evaluator returned the wrong number of results"
        );
        let mut evals: Vec<Evaluation> = Vec::with_capacity(population.len());
        for s in sources {
            let e = match s {
                Source::Known(e) => e,
                Source::SameAs(j) => evals[j].clone(),
                // Sanitised again in case a custom evaluator did not.
                Source::Jobs(k) => {
                    let mut e = Evaluation::mean(&results[k..k + cfg.repeats]).sanitized();
                    e.seeds = seeds[k..k + cfg.repeats].to_vec();
                    e
                }
            };
            evals.push(e);
        }
        (evals, total as u64)
    }

    fn record(
        &mut self,
        generation: usize,
        population: Vec<Genome>,
        evals: Vec<Evaluation>,
        calls: u64,
    ) -> Result<LogRow, RunError> {
        let s = &mut self.state;
        s.total_evaluations += calls;
        let wall = self.wall_at_session_start + self.session_start.elapsed().as_secs_f64();
        let row = LogRow::from_population(
            generation,
            &population,
            &evals,
            calls,
            s.total_evaluations,
            wall,
        );
        s.hall_of_fame.update(generation, &population, &evals);
        let bi = crate::record::best_index(&evals).unwrap_or(0);
        let best = GenerationBest {
            generation,
            index: bi,
            genome: population[bi].clone(),
            evaluation: evals[bi].clone(),
        };
        s.population = population;
        s.evaluations = evals;
        s.logbook.push(row.clone());
        s.best_per_generation.push(best);
        s.generation = generation + 1;
        s.wall_seconds = wall;
        let c = &s.config;
        s.stop = if c.target_fitness.is_some_and(|t| row.best >= t) {
            Some(StopReason::TargetFitness)
        } else if c.max_evaluations.is_some_and(|m| s.total_evaluations >= m) {
            Some(StopReason::EvaluationBudget)
        } else if c.max_wall_seconds.is_some_and(|m| wall >= m) {
            Some(StopReason::WallTime)
        } else if s.generation >= c.generations {
            Some(StopReason::Generations)
        } else {
            None
        };
        self.write_records(&row)?;
        Ok(row)
    }

    fn write_records(&self, row: &LogRow) -> Result<(), RunError> {
        let Some(dir) = &self.dir else {
            return Ok(());
        };
        let s = &self.state;
        let names = &s.config.tree_names;
        if let Some(b) = s.best_per_generation.last() {
            let path = dir
                .join("best")
                .join(format!("gen-{:05}.xml", b.generation));
            write_atomic(
                &path,
                write_genome(&b.genome, &s.primitives, names).as_bytes(),
            )?;
        }
        let log = dir.join(LOGBOOK_FILE);
        if row.generation == 0 {
            let mut text = csv_header(Some(row));
            text.push_str(&csv_line(row, &extra_names(&s.logbook)));
            write_atomic(&log, text.as_bytes())?;
        } else {
            append(&log, &csv_line(row, &extra_names(&s.logbook)))?;
        }
        if let Some(b) = s.hall_of_fame.best() {
            write_atomic(
                &dir.join("best.xml"),
                write_genome(&b.genome, &s.primitives, names).as_bytes(),
            )?;
        }
        #[derive(Serialize)]
        struct Famous<'a> {
            rank: usize,
            generation: usize,
            fitness: f64,
            extras: &'a [(String, f64)],
            xml: String,
        }
        let hof: Vec<Famous<'_>> = s
            .hall_of_fame
            .entries()
            .iter()
            .enumerate()
            .map(|(rank, e)| Famous {
                rank,
                generation: e.generation,
                fitness: e.evaluation.fitness,
                extras: &e.evaluation.extras,
                xml: write_genome(&e.genome, &s.primitives, names),
            })
            .collect();
        let path = dir.join("hall_of_fame.json");
        let text = serde_json::to_vec_pretty(&hof).map_err(|source| CheckpointError::Json {
            path: path.clone(),
            source,
        })?;
        write_atomic(&path, &text)?;
        let path = dir.join(CHECKPOINT_FILE);
        let text = serde_json::to_vec(&s).map_err(|source| CheckpointError::Json {
            path: path.clone(),
            source,
        })?;
        write_atomic(&path, &text)?;
        Ok(())
    }

    /// Runs generations until a termination criterion is met or
    /// `on_generation` (called after each generation's checkpoint) returns
    /// [`Control::Stop`].
    pub fn run_to_end<E: Evaluator + ?Sized>(
        &mut self,
        evaluator: &E,
        progress: &(dyn Fn(Progress) + Sync),
        on_generation: &mut dyn FnMut(&LogRow) -> Control,
    ) -> Result<Outcome, RunError> {
        loop {
            if let Some(r) = self.state.stop {
                return Ok(Outcome::Finished(r));
            }
            let row = self.step_generation(evaluator, progress)?;
            if let Some(r) = self.state.stop {
                on_generation(&row);
                return Ok(Outcome::Finished(r));
            }
            if on_generation(&row) == Control::Stop {
                return Ok(Outcome::Interrupted);
            }
        }
    }
}

/// A progress callback that ignores progress.
pub fn no_progress(_: Progress) {}

/// Parses a checkpoint and checks that it is one a run can go on from.
fn read_checkpoint(bytes: &[u8], path: &Path) -> Result<State, RunError> {
    let path = path.to_path_buf();
    #[derive(Deserialize)]
    struct Header {
        format: u32,
    }
    let header: Header = serde_json::from_slice(bytes).map_err(|source| CheckpointError::Json {
        path: path.clone(),
        source,
    })?;
    if header.format != CHECKPOINT_FORMAT {
        return Err(CheckpointError::Version {
            path,
            found: header.format,
            expected: CHECKPOINT_FORMAT,
        }
        .into());
    }
    let state: State = serde_json::from_slice(bytes).map_err(|source| CheckpointError::Json {
        path: path.clone(),
        source,
    })?;
    let inconsistent = |reason: String| CheckpointError::Inconsistent {
        path: path.clone(),
        reason,
    };
    state
        .config
        .validate()
        .map_err(|e| inconsistent(e.to_string()))?;
    state
        .primitives
        .validate()
        .map_err(|e| inconsistent(e.to_string()))?;
    if state.population.len() != state.evaluations.len()
        || state.logbook.len() != state.generation
        || (state.generation > 0 && state.population.len() != state.config.population)
    {
        return Err(inconsistent("population, evaluations and logbook disagree".into()).into());
    }
    for g in &state.population {
        if g.trees.len() != state.config.tree_names.len() {
            return Err(inconsistent("a genome has the wrong number of trees".into()).into());
        }
        g.validate(&state.primitives, &state.config.operators.limits)
            .map_err(|e| inconsistent(e.to_string()))?;
    }
    Ok(state)
}
