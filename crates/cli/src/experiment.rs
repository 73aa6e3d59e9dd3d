//! `snakeswarm experiment`: the paper's experiments, many seeds at once.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use serde::Serialize;
use snakeswarm_sim::scenario::ControllerKind;
use snakeswarm_sim::scenario::EngineKind;
use snakeswarm_sim::{Outcome, World};

use crate::cluster::{Cluster, Remote};
use crate::output::{KeptTrials, TrialKey, load_scenario_on, run_kept_trials, trial_identity};

/// `snakeswarm experiment` subcommands.
#[derive(Subcommand)]
pub enum ExperimentCommand {
    /// §5's hand-coded experiment: Algorithm 1 with NHEADMODULES = 1, 2, 3, ...
    Heads(HeadsArgs),
    /// §5's evolutionary experiment: independent evolutions, then each best
    /// re-run on fresh seeds beside Algorithm 1.
    Evolve(EvolveRunsArgs),
}

/// Arguments of `snakeswarm experiment evolve`.
#[derive(Args)]
pub struct EvolveRunsArgs {
    /// Folder for the runs (`run-00`, `run-01`, ...) and, in `judged/`, every
    /// finished judging trial; an interrupted experiment picks up where it stopped.
    #[arg(long)]
    out: std::path::PathBuf,
    /// Independent evolutions; each one's seed is derived from `--seed`.
    #[arg(long, default_value_t = 20)]
    runs: u64,
    /// Fresh seeds each best genome (and Algorithm 1) is re-run on.
    #[arg(long, default_value_t = 10)]
    rerun_seeds: u64,
    /// A best genome is robust when it clears on at least this share of the re-runs.
    #[arg(long, default_value_t = 0.5)]
    robust_share: f64,
    /// The engine the best genomes and Algorithm 1 are re-run on; default: the
    /// one they evolved on. `--engine flat --rerun-engine 3d` evolves on the fast
    /// engine and confirms in full physics; a finished experiment is re-run
    /// without evolving again.
    #[arg(long)]
    rerun_engine: Option<EngineKind>,
    /// Trials at once (0: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Each evolution's settings.
    #[command(flatten)]
    settings: crate::evolve::Settings,
}

/// One evolution's result, its best genome's re-runs, and those of the hall of
/// fame's pick.
#[derive(Serialize)]
struct EvolvedRun {
    run: u64,
    seed: u64,
    best_fitness: f64,
    cleared_in_evolution: bool,
    rerun_seeds_cleared: usize,
    robust: bool,
    rerun_median_fitness: f64,
    rerun_median_first_cleared_s: Option<f64>,
    rerun_robots_cleared_in_chain: usize,
    rerun_median_snakebots_formed: f64,
    rerun_median_snakebots_at_once: f64,
    /// The rank in the hall of fame of the genome that cleared most often on the
    /// selection seeds (0 is the best).
    pick_rank: usize,
    pick_selection_seeds_cleared: usize,
    pick_rerun_seeds_cleared: usize,
    pick_robust: bool,
    pick_rerun_median_fitness: f64,
    pick_rerun_median_first_cleared_s: Option<f64>,
    pick_rerun_robots_cleared_in_chain: usize,
    pick_rerun_median_snakebots_formed: f64,
    pick_rerun_median_snakebots_at_once: f64,
}

/// The first of the seeds the hall of fame is re-run on to pick from it, clear of
/// the fresh seeds (from 1,000,000) that then judge the pick.
const SELECTION_SEEDS: u64 = 2_000_000;

/// Arguments of `snakeswarm experiment heads`.
#[derive(Args)]
pub struct HeadsArgs {
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// The engine: 3d (rigid-body physics) or flat (discs, calibrated from 3D);
    /// default: the scenario's.
    #[arg(long)]
    engine: Option<EngineKind>,
    /// NHEADMODULES values to compare.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    heads: Vec<usize>,
    /// Seeds per value.
    #[arg(long, default_value_t = 10)]
    seeds: u64,
    /// The first seed: the trials run seeds N..N+seeds-1, so a range nobody tuned
    /// on can be checked.
    #[arg(long, default_value_t = 1)]
    first_seed: u64,
    /// Simulated seconds per trial (default: the scenario's trial length).
    #[arg(long)]
    seconds: Option<f64>,
    /// Trials at once (0: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print one JSON object with a `rows` list; each row carries its figures and,
    /// in `trials`, every seed's summary, for statistics of one's own.
    #[arg(long)]
    json: bool,
    /// Write one replay per trial into DIR, to watch with `snakeswarm view`.
    #[arg(long, value_name = "DIR")]
    record_dir: Option<PathBuf>,
    /// Keep each finished trial's summary in DIR, one JSON file each; run again with
    /// the same DIR, an interrupted experiment picks up where it stopped (trials
    /// taken from DIR are not recorded again).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// One NHEADMODULES value's figures over its seeds, and the trials they come from.
#[derive(Serialize)]
struct Row<'a> {
    heads: usize,
    #[serde(flatten)]
    figures: SeedFigures,
    trials: &'a [Outcome],
}

/// The mission's figures over a set of seeds: what each row of `experiment heads`
/// and `sweep` reports.
#[derive(Serialize)]
pub struct SeedFigures {
    seeds: u64,
    seeds_cleared: usize,
    median_first_cleared_s: Option<f64>,
    median_robots_cleared: f64,
    median_checkpoints_visited: f64,
    median_between_walls_visited: f64,
    median_fitness: f64,
    median_first_snakebot_s: Option<f64>,
    median_reconfiguration_s: Option<f64>,
    median_max_snakebot_size: f64,
    median_snakebots_at_once: f64,
    robots_cleared_in_chain: usize,
    max_dock_yaw_deg: f64,
    seeds_toppled: usize,
}

impl SeedFigures {
    /// The figures of these trials, one per seed.
    pub fn of(o: &[Outcome]) -> Self {
        let med = |v: Vec<f64>| median(v).unwrap_or(0.0);
        SeedFigures {
            seeds: o.len() as u64,
            seeds_cleared: o.iter().filter(|o| o.robots_cleared > 0).count(),
            median_first_cleared_s: median(o.iter().filter_map(|o| o.first_cleared_s).collect()),
            median_robots_cleared: med(o.iter().map(|o| o.robots_cleared as f64).collect()),
            median_checkpoints_visited: med(o
                .iter()
                .map(|o| o.checkpoints_visited as f64)
                .collect()),
            median_between_walls_visited: med(o
                .iter()
                .map(|o| o.between_walls_visited.unwrap_or(0) as f64)
                .collect()),
            median_fitness: med(o.iter().map(|o| o.fitness).collect()),
            median_first_snakebot_s: median(o.iter().filter_map(|o| o.first_snakebot_s).collect()),
            median_reconfiguration_s: median(
                o.iter().filter_map(|o| o.reconfiguration_s).collect(),
            ),
            median_max_snakebot_size: med(o.iter().map(|o| o.max_snakebot_size as f64).collect()),
            median_snakebots_at_once: med(o
                .iter()
                .map(|o| o.max_snakebots_at_once as f64)
                .collect()),
            robots_cleared_in_chain: o.iter().map(|o| o.robots_cleared_in_chain).sum(),
            max_dock_yaw_deg: o.iter().map(|o| o.max_dock_yaw_deg).fold(0.0, f64::max),
            seeds_toppled: o.iter().filter(|o| o.modules_toppled > 0).count(),
        }
    }

    /// Prints rows as a table whose first column, headed `first`, names each row.
    pub fn print_table(first: &str, rows: &[(String, &SeedFigures)]) {
        let width = rows
            .iter()
            .map(|(name, _)| name.chars().count())
            .chain([first.len(), 5])
            .max()
            .unwrap_or(5);
        let opt = |v: Option<f64>| v.map_or(String::from("-"), |v| format!("{v:.0}"));
        println!(
            "{first:>width$} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7} {:>9} {:>8} {:>7} {:>7} {:>8} {:>9} {:>8}",
            "cleared",
            "first",
            "robots",
            "visited",
            "between",
            "fitness",
            "Snakebot",
            "reconfig",
            "largest",
            "at once",
            "in chain",
            "yaw, deg",
            "toppled"
        );
        for (name, r) in rows {
            println!(
                "{name:>width$} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7} {:>9} {:>8} {:>7} {:>7} {:>8} {:>9.1} {:>8}",
                format!("{}/{}", r.seeds_cleared, r.seeds),
                opt(r.median_first_cleared_s),
                r.median_robots_cleared,
                r.median_checkpoints_visited,
                r.median_between_walls_visited,
                r.median_fitness,
                opt(r.median_first_snakebot_s),
                opt(r.median_reconfiguration_s),
                r.median_max_snakebot_size,
                r.median_snakebots_at_once,
                r.robots_cleared_in_chain,
                r.max_dock_yaw_deg,
                format!("{}/{}", r.seeds_toppled, r.seeds)
            );
        }
        println!(
            "cleared: seeds where a robot cleared all obstacles; first: first clear, s; robots: robots \
             cleared; visited: checkpoints visited; between: checkpoints between the low walls; Snakebot: first moving Snakebot, s; \
             reconfig: first dock request to first moving Snakebot, s; largest: modules of the \
             largest; at once: the most Snakebots moving at one time; in chain: robots, summed over seeds, that cleared while docked; yaw: the \
             largest yaw between docked modules, over seeds; toppled: seeds where a moving \
             Snakebot fell onto its side. Medians over seeds, times over the seeds where they \
             happened."
        );
    }
}

/// The median of `v`, `None` when it is empty.
pub fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some((v[n / 2 - 1] + v[n / 2]) / 2.0),
    }
}

/// How one controller did over a set of seeds: §5's re-run figures.
#[derive(Serialize)]
pub struct Figures {
    /// Seeds on which at least one robot cleared all obstacles.
    pub seeds_cleared: usize,
    /// Median fitness (Equation 2).
    pub median_fitness: f64,
    /// Every seed's fitness, in seed order.
    pub fitnesses: Vec<f64>,
    /// Median time of the first robot clearing, over the seeds that cleared.
    pub median_first_cleared_s: Option<f64>,
    /// Robots, summed over the seeds, that cleared the high walls while docked:
    /// the walls should let only single robots through.
    pub robots_cleared_in_chain: usize,
    /// Median number of Snakebots that started moving in a trial: how many the
    /// rule builds.
    pub median_snakebots_formed: f64,
    /// Median of the most Snakebots moving at one time in a trial.
    pub median_snakebots_at_once: f64,
}

impl Figures {
    /// The figures of these trials.
    pub fn of(outcomes: &[Outcome]) -> Self {
        let fitnesses: Vec<f64> = outcomes.iter().map(|o| o.fitness).collect();
        Figures {
            seeds_cleared: outcomes.iter().filter(|o| o.robots_cleared > 0).count(),
            median_fitness: median(fitnesses.clone()).unwrap_or(0.0),
            median_first_cleared_s: median(
                outcomes.iter().filter_map(|o| o.first_cleared_s).collect(),
            ),
            robots_cleared_in_chain: outcomes.iter().map(|o| o.robots_cleared_in_chain).sum(),
            median_snakebots_formed: median(
                outcomes.iter().map(|o| o.snakebots_formed as f64).collect(),
            )
            .unwrap_or(0.0),
            median_snakebots_at_once: median(
                outcomes
                    .iter()
                    .map(|o| o.max_snakebots_at_once as f64)
                    .collect(),
            )
            .unwrap_or(0.0),
            fitnesses,
        }
    }

    /// Prints the figures under the heading `who`.
    pub fn print(&self, who: &str) {
        let min = self.fitnesses.iter().copied().fold(f64::INFINITY, f64::min);
        let max = self
            .fitnesses
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        println!("  {who}");
        println!(
            "    seeds with a robot clearing all obstacles  {}/{}",
            self.seeds_cleared,
            self.fitnesses.len()
        );
        println!(
            "    fitness (Eq. 2)  median {}, min {min}, max {max}",
            self.median_fitness
        );
        if let Some(t) = self.median_first_cleared_s {
            println!("    first robot clear  median {t:.0} s over the seeds that cleared");
        }
        println!(
            "    robots cleared inside a chain  {}",
            self.robots_cleared_in_chain
        );
        println!(
            "    Snakebots that moved  median {} a trial, {} at once",
            self.median_snakebots_formed, self.median_snakebots_at_once
        );
    }
}

/// Runs a `snakeswarm experiment` subcommand.
/// Under MPI (`cluster`), the evolutions' trials go to the other ranks.
pub fn experiment(command: ExperimentCommand, cluster: Option<&Cluster>) -> Result<()> {
    match command {
        ExperimentCommand::Heads(a) => heads(a),
        ExperimentCommand::Evolve(a) => evolve_runs(a, cluster),
    }
}

fn evolve_runs(a: EvolveRunsArgs, cluster: Option<&Cluster>) -> Result<()> {
    use snakeswarm_sim::robot::Rule;
    if a.runs == 0 || a.rerun_seeds == 0 {
        bail!("--runs and --rerun-seeds must be at least 1");
    }
    if a.rerun_seeds > SELECTION_SEEDS - 1_000_000 {
        bail!(
            "--rerun-seeds can be at most 1000000: the fresh seeds would run into the selection seeds"
        );
    }
    // One evolution, started or picked up where it stopped.
    let evolve = |k: u64, remote: Option<&Remote>| -> Result<_> {
        let dir = a.out.join(format!("run-{k:02}"));
        let run = if dir.join("run.json").is_file() {
            crate::evolve::evolve_in(&dir, None, a.threads, !a.json, remote)?
        } else {
            let mut settings = a.settings.clone();
            settings.seed = snakeswarm_sim::seed::derive(a.settings.seed, k);
            crate::evolve::evolve_in(&dir, Some(&settings), a.threads, !a.json, remote)?
        };
        // The run's own seed, which differs from the derived one when a run
        // evolved elsewhere has been put in this folder.
        let seed = run.config().seed;
        let best = run.best().context("an evolution without a best genome")?;
        let cleared = best
            .evaluation
            .extras
            .iter()
            .any(|(name, v)| name == "robots_cleared" && *v > 0.0);
        Ok((k, seed, dir, best.evaluation.fitness, cleared))
    };
    // Under MPI every evolution steps at once, so that ranks idle at the end of one
    // generation take trials of another; each gives what it gives alone.
    let runs = match cluster {
        Some(cluster) => {
            cluster.share((0..a.runs).collect(), |k, remote| evolve(k, Some(remote)))?
        }
        None => (0..a.runs)
            .map(|k| evolve(k, None))
            .collect::<Result<Vec<_>>>()?,
    };
    let evolution = Arc::new(snakeswarm_sim::Scenario::from_file(
        &runs[0].2.join("scenario.toml"),
    )?);
    let mut scenario = (*evolution).clone();
    if let Some(engine) = a.rerun_engine {
        scenario.engine = engine;
    }
    let scenario = Arc::new(scenario);
    let seconds = scenario.trial_seconds;
    let trial = |scenario: &Arc<snakeswarm_sim::Scenario>, rule: Option<&Rule>, seed| {
        let mut w = match rule {
            Some(rule) => World::with_rule(scenario.clone(), seed, rule.clone()),
            None => World::with_controller(scenario.clone(), seed, ControllerKind::Hormone),
        };
        w.run_until(seconds, |_| {});
        Ok(w.outcome())
    };
    // Judging costs hours in 3D, so each trial is kept as it ends. A kept trial is
    // known by its scenario, seed and genome, so runs added to the experiment
    // later, or folders swapped, never take another's.
    let kept = KeptTrials::open(&a.out.join("judged"))?;
    let key = |label: String, scenario: &snakeswarm_sim::Scenario, genome: &str, seed| TrialKey {
        label,
        identity: format!(
            "{}# genome\n{genome}",
            trial_identity(scenario, seed, seconds)
        ),
    };
    let per = a.rerun_seeds as usize;
    // One trial a genome is a lottery, so the best is often a lucky draw. Each
    // run's whole hall of fame is therefore also re-run, on selection seeds in the
    // engine it evolved in, and the genome that clears most often there (then
    // the one with the highest median fitness, then the higher ranked) is judged
    // beside the best on the fresh seeds.
    let halls: Vec<Vec<Genome>> = runs
        .iter()
        .map(|(_, _, dir, _, _)| hall_of_fame(&dir.join("hall_of_fame.json")))
        .collect::<Result<_>>()?;
    let jobs: Vec<(usize, usize, u64)> = (halls.iter().enumerate())
        .flat_map(|(r, hall)| (0..hall.len()).map(move |h| (r, h)))
        .flat_map(|(r, h)| (0..a.rerun_seeds).map(move |s| (r, h, SELECTION_SEEDS + s)))
        .collect();
    let selection = run_kept_trials(
        a.threads,
        &jobs,
        Some(&kept),
        |&(r, h, seed)| {
            let label = format!("run-{:02}-hall-{h}-seed-{seed}", runs[r].0);
            key(label, &evolution, &halls[r][h].xml, seed)
        },
        |&(r, h, seed)| trial(&evolution, Some(&halls[r][h].rule), seed),
    )?;
    let mut tried = selection.chunks(per);
    let picks: Vec<(usize, usize)> = halls
        .iter()
        .map(|hall| {
            let tried: Vec<Figures> = tried.by_ref().take(hall.len()).map(Figures::of).collect();
            let pick = most_robust(&tried);
            (pick, tried[pick].seeds_cleared)
        })
        .collect();
    // Re-run every best, every pick and Algorithm 1 on the same fresh seeds.
    let mut rules: Vec<(String, Genome)> = Vec::new();
    for (r, (k, _, dir, _, _)) in runs.iter().enumerate() {
        let path = dir.join("best.xml");
        let xml = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        rules.push((
            format!("run-{k:02}-best"),
            Genome::from_xml(xml, &path.display().to_string())?,
        ));
        rules.push((format!("run-{k:02}-pick"), halls[r][picks[r].0].clone()));
    }
    let jobs: Vec<(Option<usize>, u64)> = (0..rules.len())
        .map(Some)
        .chain([None])
        .flat_map(|r| (0..a.rerun_seeds).map(move |s| (r, 1_000_000 + s)))
        .collect();
    let outcomes = run_kept_trials(
        a.threads,
        &jobs,
        Some(&kept),
        |&(r, seed)| match r {
            Some(r) => key(
                format!("{}-seed-{seed}", rules[r].0),
                &scenario,
                &rules[r].1.xml,
                seed,
            ),
            None => key(
                format!("algorithm1-seed-{seed}"),
                &scenario,
                "Algorithm 1",
                seed,
            ),
        },
        |&(r, seed)| trial(&scenario, r.map(|r| &rules[r].1.rule), seed),
    )?;
    let robust_on = |f: &Figures| f.seeds_cleared as f64 >= a.robust_share * per as f64;
    let evolved: Vec<EvolvedRun> = (runs.iter().zip(&picks))
        .zip(outcomes.chunks(2 * per))
        .map(|(((k, seed, _, fitness, cleared), (pick, picked)), o)| {
            let (f, p) = (Figures::of(&o[..per]), Figures::of(&o[per..]));
            EvolvedRun {
                run: *k,
                seed: *seed,
                best_fitness: *fitness,
                cleared_in_evolution: *cleared,
                rerun_seeds_cleared: f.seeds_cleared,
                robust: *cleared && robust_on(&f),
                rerun_median_fitness: f.median_fitness,
                rerun_median_first_cleared_s: f.median_first_cleared_s,
                rerun_robots_cleared_in_chain: f.robots_cleared_in_chain,
                rerun_median_snakebots_formed: f.median_snakebots_formed,
                rerun_median_snakebots_at_once: f.median_snakebots_at_once,
                pick_rank: *pick,
                pick_selection_seeds_cleared: *picked,
                pick_rerun_seeds_cleared: p.seeds_cleared,
                pick_robust: robust_on(&p),
                pick_rerun_median_fitness: p.median_fitness,
                pick_rerun_median_first_cleared_s: p.median_first_cleared_s,
                pick_rerun_robots_cleared_in_chain: p.robots_cleared_in_chain,
                pick_rerun_median_snakebots_formed: p.median_snakebots_formed,
                pick_rerun_median_snakebots_at_once: p.median_snakebots_at_once,
            }
        })
        .collect();
    let alg = Figures::of(&outcomes[rules.len() * per..]);
    let runs_cleared = evolved.iter().filter(|r| r.cleared_in_evolution).count();
    let robust = evolved.iter().filter(|r| r.robust).count();
    let picks_robust = evolved.iter().filter(|r| r.pick_robust).count();
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "runs": evolved.len(), "runs_cleared": runs_cleared, "robust": robust,
                "picks_robust": picks_robust, "rerun_seeds": per, "rerun_engine": scenario.engine, "evolved": evolved,
                "algorithm1": { "seeds_cleared": alg.seeds_cleared,
                                "median_fitness": alg.median_fitness,
                                "median_first_cleared_s": alg.median_first_cleared_s,
                                "robots_cleared_in_chain": alg.robots_cleared_in_chain,
                                "median_snakebots_formed": alg.median_snakebots_formed,
                                "median_snakebots_at_once": alg.median_snakebots_at_once },
            })
        );
        return Ok(());
    }
    let opt = |v: Option<f64>| v.map_or(String::from("-"), |v| format!("{v:.0}"));
    println!(
        "{} evolutions; best genomes re-run on {per} fresh seeds, {} engine:",
        evolved.len(),
        scenario.engine.name()
    );
    println!(
        "{:>5} {:>12} {:>9} {:>14} {:>8} {:>16} {:>16} {:>10} {:>8} {:>9} {:>5} {:>12} {:>12} {:>14}",
        "run",
        "best fitness",
        "cleared",
        "re-runs clear",
        "robust",
        "median fitness",
        "first clear, s",
        "Snakebots",
        "at once",
        "in chain",
        "pick",
        "pick clears",
        "pick median",
        "pick in chain"
    );
    for r in &evolved {
        println!(
            "{:>5} {:>12} {:>9} {:>14} {:>8} {:>16} {:>16} {:>10} {:>8} {:>9} {:>5} {:>12} {:>12} {:>14}",
            r.run,
            r.best_fitness,
            r.cleared_in_evolution,
            format!("{}/{per}", r.rerun_seeds_cleared),
            r.robust,
            r.rerun_median_fitness,
            opt(r.rerun_median_first_cleared_s),
            r.rerun_median_snakebots_formed,
            r.rerun_median_snakebots_at_once,
            r.rerun_robots_cleared_in_chain,
            r.pick_rank,
            format!("{}/{per}", r.pick_rerun_seeds_cleared),
            r.pick_rerun_median_fitness,
            r.pick_rerun_robots_cleared_in_chain
        );
    }
    println!(
        "{:>5} {:>12} {:>9} {:>14} {:>8} {:>16} {:>16} {:>10} {:>8} {:>9}",
        "Alg.1",
        "-",
        "-",
        format!("{}/{per}", alg.seeds_cleared),
        "-",
        alg.median_fitness,
        opt(alg.median_first_cleared_s),
        alg.median_snakebots_formed,
        alg.median_snakebots_at_once,
        alg.robots_cleared_in_chain
    );
    println!(
        "Snakebots: the median number that started moving in a re-run; at once: the median of \
         the most moving at one time; in chain: robots, over \
         the re-runs, that crossed the last high wall while docked (the walls should let only \
         single robots through)"
    );
    println!(
        "pick: the hall of fame's genome (by rank) that cleared most often on {per} other seeds, \
         in the engine it evolved in; robust (clears at least the share of the re-runs): \
         {picks_robust}/{}",
        evolved.len()
    );
    println!(
        "runs that cleared all obstacles in evolution: {runs_cleared}/{}; of those robust: {robust}",
        evolved.len()
    );
    Ok(())
}

fn heads(a: HeadsArgs) -> Result<()> {
    let mut base = load_scenario_on(&a.scenario, a.engine)?;
    base.controller = ControllerKind::Hormone;
    let seconds = a.seconds.unwrap_or(base.trial_seconds);
    if a.heads.is_empty() || a.heads.contains(&0) {
        bail!("--heads takes NHEADMODULES values of at least 1, e.g. 1,2,3");
    }
    if a.seeds == 0 || !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seeds and --seconds must be positive");
    }
    let scenarios: Vec<Arc<_>> = a
        .heads
        .iter()
        .map(|&h| {
            let mut s = base.clone();
            s.hormone.head_modules = h;
            Arc::new(s)
        })
        .collect();
    let trials: Vec<(usize, u64)> = (0..a.heads.len())
        .flat_map(|k| (a.first_seed..a.first_seed + a.seeds).map(move |seed| (k, seed)))
        .collect();
    if let Some(dir) = &a.record_dir {
        crate::output::ensure_dir(dir)?;
    }
    let kept = a.out.as_deref().map(KeptTrials::open).transpose()?;
    let label = |k: usize, seed: u64| format!("heads-{}-seed-{seed}", a.heads[k]);
    let key = |&(k, seed): &(usize, u64)| TrialKey {
        label: label(k, seed),
        identity: trial_identity(&scenarios[k], seed, seconds),
    };
    let outcomes: Vec<Outcome> =
        run_kept_trials(a.threads, &trials, kept.as_ref(), key, |&(k, seed)| {
            let record = a
                .record_dir
                .as_ref()
                .map(|dir| crate::view::replay_path(dir, &label(k, seed)));
            let w = World::new(scenarios[k].clone(), seed);
            crate::view::run_trial(w, seconds, record.as_deref())
        })?;
    let rows: Vec<Row> = a
        .heads
        .iter()
        .zip(outcomes.chunks(a.seeds as usize))
        .map(|(&heads, o)| Row {
            heads,
            figures: SeedFigures::of(o),
            trials: o,
        })
        .collect();
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "scenario": base.name,
                "engine": base.engine,
                "seconds": seconds,
                "first_seed": a.first_seed,
                "rows": rows,
            })
        );
        return Ok(());
    }
    println!(
        "Algorithm 1 on {}, {} engine (seeds {}..={} x {} s):",
        base.name,
        base.engine,
        a.first_seed,
        a.first_seed + a.seeds - 1,
        seconds
    );
    let named: Vec<(String, &SeedFigures)> = rows
        .iter()
        .map(|r| (r.heads.to_string(), &r.figures))
        .collect();
    SeedFigures::print_table("heads", &named);
    Ok(())
}

/// Which of these genomes' trials (hall of fame order) cleared most often, then
/// had the highest median fitness; the earlier on a tie.
fn most_robust(tried: &[Figures]) -> usize {
    let key = |f: &Figures| (f.seeds_cleared, f.median_fitness);
    let mut pick = 0;
    for (h, f) in tried.iter().enumerate() {
        if key(f) > key(&tried[pick]) {
            pick = h;
        }
    }
    pick
}

/// A genome to judge: its XML, which names its kept trials, and the rule it runs.
#[derive(Clone)]
struct Genome {
    xml: String,
    rule: snakeswarm_sim::robot::Rule,
}

impl Genome {
    /// Compiles `xml`; `origin` names its source in errors.
    fn from_xml(xml: String, origin: &str) -> Result<Self> {
        use snakeswarm_sim::robot::{GenomeRule, Rule};
        let rule = Rule::Custom(Arc::new(GenomeRule::from_xml(&xml, origin)?));
        Ok(Self { xml, rule })
    }
}

/// A run's hall of fame, best first.
fn hall_of_fame(path: &std::path::Path) -> Result<Vec<Genome>> {
    #[derive(serde::Deserialize)]
    struct Entry {
        xml: String,
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let entries: Vec<Entry> = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a hall of fame", path.display()))?;
    if entries.is_empty() {
        bail!("{}: the hall of fame is empty", path.display());
    }
    let origin = path.display().to_string();
    entries
        .into_iter()
        .map(|e| Genome::from_xml(e.xml, &origin))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pick_clears_most_often_then_scores_highest_and_keeps_rank_on_ties() {
        let tried = |seeds_cleared, median_fitness| Figures {
            seeds_cleared,
            median_fitness,
            fitnesses: Vec::new(),
            median_first_cleared_s: None,
            robots_cleared_in_chain: 0,
            median_snakebots_formed: 0.0,
            median_snakebots_at_once: 0.0,
        };
        let hall = [
            tried(2, 400.0),
            tried(5, 80.0),
            tried(5, 90.0),
            tried(5, 90.0),
        ];
        assert_eq!(most_robust(&hall), 2);
        assert_eq!(most_robust(&hall[..1]), 0);
    }
}
