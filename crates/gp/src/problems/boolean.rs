//! Boolean benchmarks: the 6-multiplexer and even-4 parity.
//!
//! All fitness cases are evaluated at once: each variable is a bit mask over
//! the cases (bit `c` is the variable's value in case `c`), so a tree is
//! evaluated once with bitwise operations through [`Semantics`].

use crate::eval::{Semantics, interpret};
use crate::evaluator::{Evaluation, Fitness};
use crate::primitives::{Function, PrimitiveSet};
use crate::tree::{Genome, Node};

use super::BenchmarkProblem;

#[derive(Clone, Copy)]
enum Op {
    And,
    Or,
    Not,
    If,
    Nand,
    Nor,
}

struct Masks<'a> {
    vars: &'a [u64],
    ops: &'a [Op],
}

impl Semantics for Masks<'_> {
    type Value = u64;
    fn leaf(&self, node: &Node) -> u64 {
        match *node {
            Node::Var(i) => self.vars[i as usize],
            _ => 0,
        }
    }
    fn apply(&self, id: u16, a: &[u64]) -> u64 {
        match self.ops[id as usize] {
            Op::And => a[0] & a[1],
            Op::Or => a[0] | a[1],
            Op::Not => !a[0],
            Op::If => (a[0] & a[1]) | (!a[0] & a[2]),
            Op::Nand => !(a[0] & a[1]),
            Op::Nor => !(a[0] | a[1]),
        }
    }
}

/// A boolean problem over all `2^inputs` cases.
struct Boolean {
    set: PrimitiveSet,
    ops: Vec<Op>,
    vars: Vec<u64>,
    target: u64,
    cases: u32,
}

impl Boolean {
    fn new(functions: &[(&str, u8, Op)], vars: &[&str], target: impl Fn(u64) -> bool) -> Self {
        let set = PrimitiveSet::new(
            functions
                .iter()
                .map(|(n, a, _)| Function::new(*n, *a))
                .collect(),
            vars.iter().map(|v| v.to_string()).collect(),
            vec![],
            false,
        )
        .expect("a valid set");
        let cases = 1u32 << vars.len();
        let mut masks = vec![0u64; vars.len()];
        let mut t = 0u64;
        for c in 0..cases as u64 {
            for (v, m) in masks.iter_mut().enumerate() {
                if (c >> v) & 1 == 1 {
                    *m |= 1 << c;
                }
            }
            if target(c) {
                t |= 1 << c;
            }
        }
        Self {
            set,
            ops: functions.iter().map(|(_, _, o)| *o).collect(),
            vars: masks,
            target: t,
            cases,
        }
    }

    fn correct(&self, genome: &Genome) -> u32 {
        let sem = Masks {
            vars: &self.vars,
            ops: &self.ops,
        };
        let mut stack = Vec::with_capacity(32);
        let out = interpret(&genome.trees[0], &sem, &mut stack);
        let mask = if self.cases == 64 {
            u64::MAX
        } else {
            (1u64 << self.cases) - 1
        };
        self.cases - ((out ^ self.target) & mask).count_ones()
    }
}

/// The 6-multiplexer: address bits `a0`, `a1` select one of data bits
/// `d0`..`d3` (output `d[a0 + 2·a1]`), with `{and, or, not, if}`. Fitness is
/// the number of the 64 cases answered correctly.
pub struct Multiplexer6(Boolean);

impl Default for Multiplexer6 {
    fn default() -> Self {
        Self::new()
    }
}

impl Multiplexer6 {
    /// The problem.
    pub fn new() -> Self {
        Self(Boolean::new(
            &[
                ("and", 2, Op::And),
                ("or", 2, Op::Or),
                ("not", 1, Op::Not),
                ("if", 3, Op::If),
            ],
            &["a0", "a1", "d0", "d1", "d2", "d3"],
            |c| {
                let addr = (c & 1) + 2 * ((c >> 1) & 1);
                (c >> (2 + addr)) & 1 == 1
            },
        ))
    }

    /// Cases answered correctly, of 64.
    pub fn correct(&self, genome: &Genome) -> u32 {
        self.0.correct(genome)
    }
}

impl Fitness for Multiplexer6 {
    fn evaluate(&self, genome: &Genome, _seed: u64) -> Evaluation {
        Evaluation::new(self.0.correct(genome) as f64)
    }
}

impl BenchmarkProblem for Multiplexer6 {
    fn primitives(&self) -> &PrimitiveSet {
        &self.0.set
    }
    fn is_success(&self, e: &Evaluation) -> bool {
        e.fitness >= 64.0
    }
}

/// Even-4 parity: true when an even number of `d0`..`d3` are true, with
/// `{and, or, nand, nor}`. Fitness is the number of the 16 cases answered
/// correctly.
pub struct EvenParity4(Boolean);

impl Default for EvenParity4 {
    fn default() -> Self {
        Self::new()
    }
}

impl EvenParity4 {
    /// The problem.
    pub fn new() -> Self {
        Self(Boolean::new(
            &[
                ("and", 2, Op::And),
                ("or", 2, Op::Or),
                ("nand", 2, Op::Nand),
                ("nor", 2, Op::Nor),
            ],
            &["d0", "d1", "d2", "d3"],
            |c| c.count_ones() % 2 == 0,
        ))
    }

    /// Cases answered correctly, of 16.
    pub fn correct(&self, genome: &Genome) -> u32 {
        self.0.correct(genome)
    }
}

impl Fitness for EvenParity4 {
    fn evaluate(&self, genome: &Genome, _seed: u64) -> Evaluation {
        Evaluation::new(self.0.correct(genome) as f64)
    }
}

impl BenchmarkProblem for EvenParity4 {
    fn primitives(&self) -> &PrimitiveSet {
        &self.0.set
    }
    fn is_success(&self, e: &Evaluation) -> bool {
        e.fitness >= 16.0
    }
}
