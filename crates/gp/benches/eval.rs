//! Raw evaluation speed of the arithmetic interpreter, in node evaluations
//! per second: 1000 random trees of up to 64 nodes over 4 inputs, each
//! evaluated on many input rows, one thread and all threads.
//!
//! `cargo bench -p snakeswarm-gp --bench eval` (plain timing, no harness).

use std::hint::black_box;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use snakeswarm_gp::init::ramped_half_and_half;
use snakeswarm_gp::{Erc, Limits, PrimitiveSet, Program};

const TREES: usize = 1000;
const ROWS: usize = 4096;

fn main() {
    let set =
        PrimitiveSet::arithmetic(&["a", "b", "c", "d"], Erc::paper_defaults(), false).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let limits = Limits {
        max_depth: 17,
        max_nodes: 64,
    };
    let trees: Vec<_> = ramped_half_and_half(&set, &mut rng, TREES, 1, 2, 6, &limits)
        .into_iter()
        .map(|g| g.trees.into_iter().next().unwrap())
        .collect();
    let programs: Vec<Program> = trees
        .iter()
        .map(|t| Program::compile(t, &set).unwrap())
        .collect();
    let nodes: usize = programs.iter().map(Program::len).sum();
    let cols: Vec<Vec<f64>> = (0..4)
        .map(|_| (0..ROWS).map(|_| rng.random_range(-10.0..10.0)).collect())
        .collect();
    let rows: Vec<[f64; 4]> = (0..ROWS)
        .map(|r| [cols[0][r], cols[1][r], cols[2][r], cols[3][r]])
        .collect();
    let per_pass = (nodes * ROWS) as f64;
    println!(
        "{TREES} trees, {:.1} nodes on average (max {}), {ROWS} rows: {:.3e} node evaluations per pass",
        nodes as f64 / TREES as f64,
        programs.iter().map(Program::len).max().unwrap(),
        per_pass
    );

    let single_row = |p: &Program| {
        let mut s = 0.0;
        for r in &rows {
            s += p.eval(black_box(r));
        }
        s
    };
    let batch = |p: &Program, out: &mut Vec<f64>| {
        let c: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        p.eval_batch(&c, out);
        out.iter().sum::<f64>()
    };

    let time = |name: &str, f: &dyn Fn() -> f64| {
        black_box(f()); // warm up
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            black_box(f());
            best = best.min(t.elapsed().as_secs_f64());
        }
        println!(
            "{name:<34} {:>8.3} ms/pass {:>8.1} M node-evals/s",
            best * 1e3,
            per_pass / best / 1e6
        );
    };

    let threads = rayon::current_num_threads();
    time("row at a time, 1 thread", &|| {
        programs.iter().map(single_row).sum()
    });
    time(&format!("row at a time, {threads} threads"), &|| {
        programs.par_iter().map(single_row).sum()
    });
    time("batched, 1 thread", &|| {
        let mut out = vec![0.0; ROWS];
        programs.iter().map(|p| batch(p, &mut out)).sum()
    });
    time(&format!("batched, {threads} threads"), &|| {
        programs
            .par_iter()
            .map_init(|| vec![0.0; ROWS], |out, p| batch(p, out))
            .sum()
    });
}
