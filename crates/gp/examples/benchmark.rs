//! Runs a benchmark problem without the CLI:
//! `cargo run --release -p snakeswarm-gp --example benchmark -- PROBLEM RUNS SEED [POPULATION GENERATIONS THREADS]`
//! and prints the human summary and the JSON report.

use snakeswarm_gp::problems::{Problem, run_benchmark};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: usize| {
        args.get(i)
            .map_or(default, |a| a.parse().expect("a number"))
    };
    let problem: Problem = match args.first().map(|s| s.parse()) {
        Some(Ok(p)) => p,
        Some(Err(e)) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
        None => {
            eprintln!(
                "usage: benchmark quartic|ant|mux6|parity4 [RUNS SEED POPULATION GENERATIONS THREADS]"
            );
            std::process::exit(2);
        }
    };
    let report = run_benchmark(
        problem,
        arg(1, 30),
        arg(2, 1) as u64,
        arg(3, 200),
        arg(4, 40),
        arg(5, 0),
    )
    .expect("benchmark runs");
    println!("{report}");
    let mut json = serde_json::to_value(&report).unwrap();
    json.as_object_mut().unwrap().remove("per_run");
    println!("{json}");
}
