//! `snakeswarm evolve`: the paper's GP experiment (§5, Table 3). Each individual is
//! an impatience increment rule, scored by Equation 2 over a trial of 15 robots
//! all running it. A run can be stopped at any time and resumed, bit for bit.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use serde::{Deserialize, Serialize};
use snakeswarm_gp::evolve::CHECKPOINT_FILE;
use snakeswarm_gp::{
    Config, Evaluation, Evaluator, Genome, ParallelEvaluator, PrimitiveSet, Progress, Run,
};
use snakeswarm_sim::engine::FlatCalibration;
use snakeswarm_sim::robot::Rule;
use snakeswarm_sim::robot::evolved::{self, GenomeRule, SINGLE_TREE, STATE_TREES};
use snakeswarm_sim::scenario::EngineKind;
use snakeswarm_sim::{Scenario, World};

use crate::cluster::{Cluster, Remote, TrialTime};
use crate::output::{ensure_dir, load_scenario_on, progress_bar, write_atomic};

/// How many trees a genome has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Trees {
    /// One tree per robot state (DESIGN §2).
    PerState,
    /// One tree for all states, as the paper's single parse tree.
    Single,
}

/// Arguments of `snakeswarm evolve`.
#[derive(Args)]
pub struct EvolveArgs {
    /// Folder for the logbook, the genomes, the checkpoint and run.json.
    #[arg(long, required_unless_present = "resume")]
    out: Option<PathBuf>,
    /// Continue the run in this folder where it stopped.
    #[arg(long, conflicts_with = "out")]
    resume: Option<PathBuf>,
    /// Start afresh in a folder that holds an earlier run, replacing it.
    #[arg(long)]
    force: bool,
    /// Trials at once (0: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// The evolution's settings.
    #[command(flatten)]
    settings: Settings,
}

/// The settings of one evolution (Table 3's defaults).
#[derive(Args, Clone)]
pub struct Settings {
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// The engine: 3d (rigid-body physics) or flat (discs, calibrated from 3D);
    /// default: the scenario's.
    #[arg(long)]
    engine: Option<EngineKind>,
    /// Individuals per generation (Table 3: 200).
    #[arg(long, default_value_t = 200)]
    population: usize,
    /// Generations, the initial one included (Table 3: 40).
    #[arg(long, default_value_t = 40)]
    generations: usize,
    /// Individuals copied unchanged (Table 3: 10).
    #[arg(long, default_value_t = 10)]
    elite: usize,
    /// Simulated seconds of one trial (Table 3: 1000; default: the scenario's).
    #[arg(long)]
    trial_seconds: Option<f64>,
    /// Trials per individual, on different seeds; the fitness is their mean.
    #[arg(long, default_value_t = 1)]
    repeats: usize,
    /// The run's seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// One tree per state, or a single tree.
    #[arg(long, value_enum, default_value = "per-state")]
    trees: Trees,
    /// Give the rules a random input in [0, 1] (the paper's Discussion).
    #[arg(long)]
    random: bool,
    /// Evaluate every individual afresh each generation, elites and copies
    /// too, on new seeds: a lucky trial cannot carry a genome, but the best
    /// fitness of a generation may fall. Without it, as in the paper, a genome
    /// keeps the fitness of its first trial.
    #[arg(long)]
    reevaluate: bool,
}

/// What `run.json` holds: the settings a resumed run needs, and the results.
#[derive(Clone, Serialize, Deserialize)]
pub struct RunFile {
    version: String,
    scenario: String,
    trial_seconds: f64,
    trees: Trees,
    random: bool,
    threads_hint: usize,
    gp: Config,
    results: Option<Results>,
}

#[derive(Clone, Serialize, Deserialize)]
struct Results {
    generations_done: usize,
    evaluations: u64,
    best_fitness: Option<f64>,
    best_genome: String,
    wall_s: f64,
    finished: bool,
    /// Each generation's best, with the trial seeds of its fitness, so that
    /// `best/gen-NNNNN.xml` can be replayed to exactly that fitness.
    best_per_generation: Vec<GenerationBest>,
}

#[derive(Clone, Serialize, Deserialize)]
struct GenerationBest {
    generation: usize,
    genome: String,
    fitness: f64,
    seeds: Vec<u64>,
}

const RUN_FILE: &str = "run.json";
const SCENARIO_FILE: &str = "scenario.toml";
const FLAT_TABLE_FILE: &str = "flat_calibration.toml";
const CLUSTER_TRIALS_FILE: &str = "cluster_trials.csv";

/// The fitness of Equation 2: one trial of the scenario with every robot's
/// hormone secreting by the genome.
pub struct TrialFitness {
    scenario: Arc<Scenario>,
    primitives: PrimitiveSet,
    seconds: f64,
}

/// What a run's trials are, as rank 0 sends it to the other ranks under MPI: the
/// scenario with its flat table, the trial length and the primitive set's inputs.
#[derive(Serialize, Deserialize)]
pub struct TrialSetup {
    scenario: Scenario,
    // Not part of the scenario's own serialised form, which names it by file.
    flat: Option<FlatCalibration>,
    seconds: f64,
    random: bool,
}

impl TrialSetup {
    /// The fitness these trials are scored by.
    pub fn into_fitness(self) -> TrialFitness {
        let mut scenario = self.scenario;
        scenario.flat = self.flat;
        TrialFitness {
            scenario: Arc::new(scenario),
            primitives: evolved::primitive_set(self.random),
            seconds: self.seconds,
        }
    }
}

impl snakeswarm_gp::Fitness for TrialFitness {
    fn evaluate(&self, genome: &Genome, seed: u64) -> Evaluation {
        // Every genome the engine breeds compiles against its own set; a failure
        // here would be a bug, scored as nothing rather than a crash.
        let Ok(rule) = GenomeRule::new(genome, &self.primitives, "genome") else {
            return Evaluation::new(0.0);
        };
        let mut world = World::with_rule(self.scenario.clone(), seed, Rule::Custom(Arc::new(rule)));
        world.run_until(self.seconds, |_| {});
        let o = world.outcome();
        Evaluation::new(o.fitness)
            .with("robots_cleared", o.robots_cleared as f64)
            .with("checkpoints_visited", o.checkpoints_visited as f64)
            .with("max_snakebot_size", o.max_snakebot_size as f64)
    }
}

/// Runs `snakeswarm evolve`.
pub fn evolve(a: EvolveArgs, cluster: Option<&Cluster>) -> Result<()> {
    let dir = match (&a.resume, &a.out) {
        (Some(dir), _) => dir.clone(),
        (None, Some(dir)) => {
            refuse_or_clear(dir, a.force)?;
            dir.clone()
        }
        (None, None) => unreachable!("clap requires --out without --resume"),
    };
    let settings = a.resume.is_none().then_some(&a.settings);
    let run = match cluster {
        Some(cluster) => cluster
            .share(vec![()], |(), remote| {
                evolve_in(&dir, settings, a.threads, true, Some(remote))
            })?
            .remove(0),
        None => evolve_in(&dir, settings, a.threads, true, None)?,
    };
    let best = run.best().map(|b| b.evaluation.fitness);
    println!(
        "{} generations, {} evaluations; best fitness {}; {}",
        run.logbook().len(),
        run.total_evaluations(),
        best.map_or("none".into(), |b| b.to_string()),
        dir.join("best.xml").display()
    );
    Ok(())
}

/// Runs an evolution in `dir` to its end: a new one with `settings`, or, with
/// none, the one already there, resumed. `lines` prints a line per generation.
/// Under MPI (`remote`) the trials go to the other ranks, and `threads` is unused.
pub fn evolve_in(
    dir: &Path,
    settings: Option<&Settings>,
    threads: usize,
    lines: bool,
    remote: Option<&Remote>,
) -> Result<Run> {
    let (mut run, file, scenario) = match settings {
        Some(s) => start(dir, s, threads)?,
        None => resume(dir)?,
    };
    let setup = TrialSetup {
        flat: scenario.flat.clone(),
        scenario,
        seconds: file.trial_seconds,
        random: file.random,
    };
    let local;
    let evaluator: &dyn Evaluator = match remote {
        Some(remote) => {
            remote.set_up(&setup)?;
            remote
        }
        None => {
            local = ParallelEvaluator::new(setup.into_fitness(), threads)?;
            &local
        }
    };

    let per_generation = (file.gp.population * file.gp.repeats) as u64;
    let done = run.logbook().len() as u64 * per_generation;
    let bar = progress_bar(file.gp.generations as u64 * per_generation, "trials");
    bar.set_position(done);
    bar.reset_eta();
    let progress =
        |p: Progress| bar.set_position(p.generation as u64 * per_generation + p.done as u64);
    // run.json is rewritten after every generation, so a stopped run still
    // tells how far it got.
    while !run.is_finished() {
        let row = run.step_generation(evaluator, &progress)?;
        write_run_file(dir, &file, &run)?;
        if let Some(remote) = remote {
            log_trial_times(dir, row.generation, &remote.take_trial_times())?;
        }
        let line = format!(
            "{}: generation {:>3}: best {:.1}, mean {:.1}, {} evaluations",
            dir.display(),
            row.generation,
            row.best,
            row.mean,
            row.evaluations
        );
        // Without a terminal the bar is hidden; a log still gets a line a generation.
        match (lines, bar.is_hidden()) {
            (false, _) => {}
            (true, true) => eprintln!("{line}"),
            (true, false) => bar.println(line),
        }
    }
    bar.finish_and_clear();
    // A run killed after its last checkpoint but before run.json finishes here.
    write_run_file(dir, &file, &run)?;
    Ok(run)
}

/// Appends one generation's trial times under MPI to `cluster_trials.csv`: which
/// rank ran each trial and for how long, in trial order.
fn log_trial_times(dir: &Path, generation: usize, times: &[TrialTime]) -> Result<()> {
    use std::io::Write;
    let path = dir.join(CLUSTER_TRIALS_FILE);
    let mut text = String::new();
    if !path.exists() {
        text.push_str("generation,rank,seconds\n");
    }
    for t in times {
        text.push_str(&format!("{generation},{},{:.4}\n", t.rank, t.seconds));
    }
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .and_then(|mut f| f.write_all(text.as_bytes()))
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Refuses a non-empty `dir` unless `force`, which clears it.
pub fn refuse_or_clear(dir: &Path, force: bool) -> Result<()> {
    if dir.exists()
        && std::fs::read_dir(dir)
            .map(|mut d| d.next().is_some())
            .unwrap_or(false)
    {
        if !force {
            bail!(
                "{} is not empty: continue that run with --resume {}, or replace it with --force",
                dir.display(),
                dir.display()
            );
        }
        std::fs::remove_dir_all(dir).with_context(|| format!("cannot clear {}", dir.display()))?;
    }
    Ok(())
}

fn start(dir: &Path, a: &Settings, threads: usize) -> Result<(Run, RunFile, Scenario)> {
    let mut scenario = load_scenario_on(&a.scenario, a.engine)?;
    let trial_seconds = a.trial_seconds.unwrap_or(scenario.trial_seconds);
    if !(trial_seconds.is_finite() && trial_seconds > 0.0) {
        bail!("--trial-seconds must be positive");
    }
    scenario.trial_seconds = trial_seconds;
    let tree_names = match a.trees {
        Trees::PerState => STATE_TREES.iter().map(|s| s.to_string()).collect(),
        Trees::Single => vec![SINGLE_TREE.to_string()],
    };
    let gp = Config {
        tree_names,
        population: a.population,
        elites: a.elite,
        generations: a.generations,
        repeats: a.repeats,
        seed: a.seed,
        cache: !a.reevaluate,
        ..Config::default()
    };
    ensure_dir(dir)?;
    // The run folder keeps its own copy of a named flat table, so that a resumed
    // run reads the same table wherever the scenario file was.
    if let Some(table) = &scenario.flat {
        write_atomic(&dir.join(FLAT_TABLE_FILE), table.to_toml().as_bytes())?;
        scenario.flat_calibration = Some(FLAT_TABLE_FILE.to_string());
    }
    write_atomic(&dir.join(SCENARIO_FILE), scenario.to_toml().as_bytes())?;
    let file = RunFile {
        version: env!("CARGO_PKG_VERSION").to_string(),
        scenario: scenario.name.clone(),
        trial_seconds,
        trees: a.trees,
        random: a.random,
        threads_hint: threads,
        gp: gp.clone(),
        results: None,
    };
    write_atomic(
        &dir.join(RUN_FILE),
        serde_json::to_string_pretty(&file)?.as_bytes(),
    )?;
    let run = Run::new(gp, evolved::primitive_set(a.random), Some(dir))?;
    Ok((run, file, scenario))
}

fn resume(dir: &Path) -> Result<(Run, RunFile, Scenario)> {
    let path = dir.join(RUN_FILE);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let file = parse_run_file(&text, &path)?;
    let scenario = Scenario::from_file(&dir.join(SCENARIO_FILE))?;
    // Stopped before its first generation was checkpointed: nothing is lost by
    // starting that run again from its saved settings.
    let run = if dir.join(CHECKPOINT_FILE).exists() {
        Run::resume(dir)?
    } else {
        Run::new(
            file.gp.clone(),
            evolved::primitive_set(file.random),
            Some(dir),
        )?
    };
    Ok((run, file, scenario))
}

/// Parses `run.json` and checks the settings a resumed run would start from;
/// `path` names it in errors.
pub fn parse_run_file(text: &str, path: &Path) -> Result<RunFile> {
    let file: RunFile = serde_json::from_str(text)
        .with_context(|| format!("{}: not a run file", path.display()))?;
    file.gp
        .validate()
        .with_context(|| format!("{}: the `gp` settings", path.display()))?;
    Ok(file)
}

fn write_run_file(dir: &Path, file: &RunFile, run: &Run) -> Result<()> {
    let mut file = file.clone();
    file.results = Some(Results {
        generations_done: run.logbook().len(),
        evaluations: run.total_evaluations(),
        best_fitness: run.best().map(|b| b.evaluation.fitness),
        best_genome: "best.xml".into(),
        wall_s: run.wall_seconds(),
        finished: run.is_finished(),
        best_per_generation: run
            .best_per_generation()
            .iter()
            .map(|b| GenerationBest {
                generation: b.generation,
                genome: format!("best/gen-{:05}.xml", b.generation),
                fitness: b.evaluation.fitness,
                seeds: b.evaluation.seeds.clone(),
            })
            .collect(),
    });
    write_atomic(
        &dir.join(RUN_FILE),
        serde_json::to_string_pretty(&file)?.as_bytes(),
    )
}
