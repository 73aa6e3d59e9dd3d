//! `snakeswarm`: the command line of the snakeswarm laboratory.

mod bench;
mod calibrate;
mod check;
mod climb;
mod cluster;
mod evaluate;
mod evolve;
mod experiment;
mod fuzz;
mod genome;
mod gp;
mod output;
mod plot;
mod run;
mod sweep;
mod view;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A laboratory for collective robotic organisms: a swarm that explores, docks into
/// a Snakebot to climb, and splits again (Kuyucu, Tanev, Shimohara 2013).
#[derive(Parser)]
#[command(name = "snakeswarm", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Under MPI: the seconds rank 0 waits for one trial before it ends the job,
    /// taking the rank that holds it for hung.
    #[cfg(feature = "mpi")]
    #[arg(long, global = true, default_value_t = 600.0)]
    rank_timeout: f64,
}

#[derive(Subcommand)]
enum Command {
    /// Run one trial and summarise it.
    Run(run::RunArgs),
    /// Show scenarios.
    #[command(subcommand)]
    Scenario(ScenarioCommand),
    /// Measure simulation speed (simulated seconds per wall second, one thread).
    Bench(bench::BenchArgs),
    /// Measure the pheromone levels robots sense, to tune the pheromone parameters.
    Calibrate(calibrate::CalibrateArgs),
    /// A physics sanity sweep: the mission on many seeds, watched for poses that are
    /// not numbers, shells in walls, robots out of the arena, docks beyond the yaw
    /// limit and panics.
    Check(check::CheckArgs),
    /// The climbing table: which Snakebot lengths cross which low walls.
    Climb(climb::ClimbArgs),
    /// Evolve the impatience rule by genetic programming (§5, Table 3).
    Evolve(evolve::EvolveArgs),
    /// Re-run a genome's evolved rule on fresh seeds (§5's robustness check).
    Evaluate(evaluate::EvaluateArgs),
    /// Print a genome's trees as formulas, to read what an evolved rule does.
    Genome(genome::GenomeArgs),
    /// The mission over a grid of scenario overrides (`--set KEY=V1,V2`), each
    /// point over the same seeds.
    Sweep(sweep::SweepArgs),
    /// The paper's experiments over many seeds.
    #[command(subcommand)]
    Experiment(experiment::ExperimentCommand),
    /// Draw the fitness convergence of an evolution, or of many (Figure 6).
    Plot(plot::PlotArgs),
    /// Watch a replay (`run --record FILE`) in the browser: serves the viewer on
    /// 127.0.0.1 and prints its address.
    View(view::ViewArgs),
    /// Draw PNG snapshots from a replay, as `run --snapshots` draws them.
    Snapshot(view::SnapshotArgs),
    /// Mutate example files and feed them to every reader of user files, counting
    /// panics, slow cases and errors that do not name the file (scripts/fuzz).
    #[command(hide = true)]
    Fuzz(fuzz::FuzzArgs),
    /// The genetic programming engine on standard problems.
    #[command(subcommand)]
    Gp(gp::GpCommand),
}

#[derive(Subcommand)]
enum ScenarioCommand {
    /// Print a scenario, every value resolved, as TOML to start your own from.
    Show {
        /// A built-in scenario's name or a scenario file.
        #[arg(default_value = "corridor")]
        scenario: String,
    },
    /// List the built-in scenarios.
    List,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    #[cfg(feature = "mpi")]
    {
        let cluster = match cluster::Cluster::join(cli.rank_timeout) {
            Ok(cluster) => cluster,
            Err(e) => return fail(e),
        };
        if let Some(cluster) = cluster {
            // Every rank parsed the same command line; only rank 0 runs it.
            let result = if cluster.is_root() {
                let result = command(cli.command, Some(&cluster));
                cluster.release();
                result
            } else {
                cluster.serve()
            };
            return match result {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    fail(e);
                    cluster.abort(1)
                }
            };
        }
    }
    match command(cli.command, None) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(e),
    }
}

fn fail(e: anyhow::Error) -> ExitCode {
    eprintln!("error: {e:#}");
    ExitCode::FAILURE
}

/// Runs one command; under MPI, `cluster` is the job, on rank 0.
fn command(command: Command, cluster: Option<&cluster::Cluster>) -> anyhow::Result<()> {
    match command {
        Command::Run(args) => run::run(args),
        Command::Scenario(ScenarioCommand::Show { scenario }) => {
            // The built-in file already holds every value, with the reasons beside them.
            if scenario == "corridor" {
                print!("{}", snakeswarm_sim::scenario::CORRIDOR_TOML);
                Ok(())
            } else {
                output::load_scenario(&scenario).map(|s| print!("{}", s.to_toml()))
            }
        }
        Command::Scenario(ScenarioCommand::List) => {
            snakeswarm_sim::Scenario::BUILT_IN
                .iter()
                .for_each(|n| println!("{n}"));
            Ok(())
        }
        Command::Bench(args) => bench::bench(args),
        Command::Calibrate(args) => calibrate::calibrate(args),
        Command::Check(args) => check::check(args),
        Command::Climb(args) => climb::climb_table(args),
        Command::Evaluate(args) => evaluate::evaluate(args),
        Command::Evolve(args) => evolve::evolve(args, cluster),
        Command::Experiment(command) => experiment::experiment(command, cluster),
        Command::Fuzz(args) => fuzz::fuzz(args),
        Command::Genome(args) => genome::genome(args),
        Command::Gp(command) => gp::gp(command),
        Command::Plot(args) => plot::plot(args),
        Command::View(args) => view::view(args),
        Command::Sweep(args) => sweep::sweep(args),
        Command::Snapshot(args) => view::snapshot(args),
    }
}
