//! Koza's quartic symbolic regression: find x⁴ + x³ + x² + x from 20 samples.
//!
//! Points are evenly spaced on [−1, 1] (x_i = −1 + 2i/19). Primitives are the
//! built-in arithmetic set `{add, sub, mul, div}` over `x`, with no constants
//! (Koza 1992 also had sin, cos, exp and rlog; the arithmetic set alone is
//! enough and is the one the simulator uses). Fitness is the negated sum of
//! absolute errors, each error capped at 1000 so that a wild individual
//! cannot overflow the sum; `hits` (extra) counts points within 0.01, and 20
//! hits is success.

use crate::eval::Program;
use crate::evaluator::{Evaluation, Fitness};
use crate::primitives::PrimitiveSet;
use crate::tree::Genome;

use super::BenchmarkProblem;

/// Number of sample points.
pub const POINTS: usize = 20;
/// A point is a hit when its absolute error is at most this.
pub const HIT_TOLERANCE: f64 = 0.01;
const ERROR_CAP: f64 = 1000.0;

/// The target function.
pub fn quartic(x: f64) -> f64 {
    x * x * x * x + x * x * x + x * x + x
}

/// The quartic regression problem.
pub struct Quartic {
    set: PrimitiveSet,
    xs: Vec<f64>,
    ys: Vec<f64>,
}

impl Default for Quartic {
    fn default() -> Self {
        Self::new()
    }
}

impl Quartic {
    /// The problem with its 20 sample points.
    pub fn new() -> Self {
        let xs: Vec<f64> = (0..POINTS)
            .map(|i| -1.0 + 2.0 * i as f64 / (POINTS - 1) as f64)
            .collect();
        let ys = xs.iter().map(|&x| quartic(x)).collect();
        Self {
            set: PrimitiveSet::arithmetic(&["x"], vec![], false).expect("a valid set"),
            xs,
            ys,
        }
    }
}

impl Fitness for Quartic {
    fn evaluate(&self, genome: &Genome, _seed: u64) -> Evaluation {
        let Ok(p) = Program::compile(&genome.trees[0], &self.set) else {
            return Evaluation::new(f64::MIN);
        };
        let mut out = [0.0; POINTS];
        p.eval_batch(&[&self.xs], &mut out);
        let mut sum = 0.0;
        let mut hits = 0usize;
        for (v, y) in out.iter().zip(&self.ys) {
            let e = (v - y).abs();
            if e <= HIT_TOLERANCE {
                hits += 1;
            }
            sum += e.min(ERROR_CAP);
        }
        Evaluation::new(-sum).with("hits", hits as f64)
    }
}

impl BenchmarkProblem for Quartic {
    fn primitives(&self) -> &PrimitiveSet {
        &self.set
    }
    fn is_success(&self, e: &Evaluation) -> bool {
        e.extra("hits") == Some(POINTS as f64)
    }
}
