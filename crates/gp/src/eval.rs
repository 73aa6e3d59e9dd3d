//! Evaluating trees: the built-in arithmetic interpreter and a generic one.
//!
//! # Arithmetic
//!
//! [`Program::compile`] turns a tree over the arithmetic set
//! (`add`, `sub`, `mul`, `div`, each of arity 2) into a flat instruction list
//! in reverse prefix order whose stack slots are fixed at compile time, so
//! evaluation is one pass over a small array with no pointer chasing and no
//! allocation. [`Program::eval`] evaluates one row of inputs;
//! [`Program::eval_batch`] evaluates many rows a block at a time, which lets
//! the compiler vectorise each instruction across the block.
//!
//! **Protected division:** `div(a, b)` is `a / b` unless `|b| < 1e-10`, when it
//! is `1` (Koza's rule, widened from exact zero to tiny denominators so that a
//! near-zero divisor cannot blow a value up to ±∞ on its own).
//!
//! **Finite outputs:** overflow can still produce ±∞ (and ∞ − ∞ a NaN) inside
//! a tree, so every result is passed through [`finite`] on the way out: NaN
//! becomes 0 and ±∞ becomes ±`f64::MAX`. No NaN or infinity ever leaves an
//! evaluation.
//!
//! # Other value types
//!
//! A problem whose primitives are not arithmetic implements [`Semantics`]
//! (a value type, how leaves read, how functions apply) and calls
//! [`interpret`]; the boolean benchmarks do this with 64 fitness cases packed
//! into one `u64`. Problems with side effects or lazy branches (the ant)
//! walk the prefix array themselves.

use thiserror::Error;

use crate::primitives::PrimitiveSet;
use crate::tree::{Node, Tree};

/// Denominators smaller than this in magnitude make `div` return 1.
pub const DIV_EPSILON: f64 = 1e-10;

/// Protected division: `a / b`, or 1 when `|b| < DIV_EPSILON`.
#[inline(always)]
pub fn protected_div(a: f64, b: f64) -> f64 {
    if b.abs() < DIV_EPSILON { 1.0 } else { a / b }
}

/// Maps NaN to 0 and ±∞ to ±`f64::MAX`; finite values pass unchanged.
#[inline(always)]
pub fn finite(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(-f64::MAX, f64::MAX)
    }
}

/// Why a tree cannot be compiled by the arithmetic interpreter.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum EvalError {
    /// A function the arithmetic interpreter does not know.
    #[error("function `{0}` is not an arithmetic primitive (add, sub, mul, div)")]
    UnsupportedFunction(String),
    /// A function with an arity other than 2.
    #[error("function `{name}` has arity {arity}, the arithmetic interpreter needs 2")]
    WrongArity {
        /// Function name.
        name: String,
        /// Its arity.
        arity: u8,
    },
    /// A node refers to a primitive the set lacks.
    #[error("node refers to a primitive outside the set")]
    Foreign,
}

/// One instruction. `Xv`/`Xc` are fused forms for the common case where a
/// function's first child is a variable or constant: the operand is read
/// directly instead of being stored to the stack first, which removes about
/// a third of the dispatches on typical trees.
#[derive(Clone, Copy, Debug)]
enum Op {
    Load { dst: u16, input: u16 },
    Const { dst: u16, value: f64 },
    Add { dst: u16 },
    Sub { dst: u16 },
    Mul { dst: u16 },
    Div { dst: u16 },
    AddV { dst: u16, input: u16 },
    SubV { dst: u16, input: u16 },
    MulV { dst: u16, input: u16 },
    DivV { dst: u16, input: u16 },
    AddC { dst: u16, value: f64 },
    SubC { dst: u16, value: f64 },
    MulC { dst: u16, value: f64 },
    DivC { dst: u16, value: f64 },
}

/// A tree compiled for fast arithmetic evaluation.
///
/// Inputs are bound by index: `inputs[i]` is variable `i` of the primitive
/// set, and, when the set has the random terminal, `inputs[variables.len()]`
/// is the random value the caller drew for this evaluation.
#[derive(Clone, Debug)]
pub struct Program {
    ops: Vec<Op>,
    slots: usize,
    inputs: usize,
    nodes: usize,
}

/// Rows per block in [`Program::eval_batch`]; a power of two that keeps a
/// block's stack in L1 for trees of ordinary depth.
const LANES: usize = 32;

/// Stack slots kept on the machine stack; deeper programs use a heap buffer.
const INLINE_SLOTS: usize = 32;

impl Program {
    /// Compiles `tree`, whose functions must be the arithmetic ones.
    pub fn compile(tree: &Tree, primitives: &PrimitiveSet) -> Result<Program, EvalError> {
        enum Code {
            Add,
            Sub,
            Mul,
            Div,
        }
        let codes: Vec<Result<Code, EvalError>> = primitives
            .functions()
            .iter()
            .map(|f| {
                if f.arity != 2 {
                    return Err(EvalError::WrongArity {
                        name: f.name.clone(),
                        arity: f.arity,
                    });
                }
                match f.name.as_str() {
                    "add" => Ok(Code::Add),
                    "sub" => Ok(Code::Sub),
                    "mul" => Ok(Code::Mul),
                    "div" => Ok(Code::Div),
                    other => Err(EvalError::UnsupportedFunction(other.to_string())),
                }
            })
            .collect();
        let random_slot = primitives.random_slot();
        let mut ops = Vec::with_capacity(tree.len());
        let mut height = 0usize;
        let mut slots = 0usize;
        for n in tree.nodes().iter().rev() {
            match *n {
                Node::Var(i) => {
                    if i as usize >= primitives.variables().len() {
                        return Err(EvalError::Foreign);
                    }
                    ops.push(Op::Load {
                        dst: height as u16,
                        input: i,
                    });
                    height += 1;
                }
                Node::Random => {
                    let slot = random_slot.ok_or(EvalError::Foreign)?;
                    ops.push(Op::Load {
                        dst: height as u16,
                        input: slot as u16,
                    });
                    height += 1;
                }
                Node::Const { value, .. } => {
                    ops.push(Op::Const {
                        dst: height as u16,
                        value,
                    });
                    height += 1;
                }
                Node::Func { id, .. } => {
                    let code = codes.get(id as usize).ok_or(EvalError::Foreign)?;
                    let code = code.as_ref().map_err(Clone::clone)?;
                    // Operands sit at height-1 (first child) and height-2;
                    // the result overwrites height-2.
                    let dst = (height - 2) as u16;
                    // The first child is the op just emitted; fuse it if a leaf.
                    let fused = match ops.last() {
                        Some(&Op::Load { input, .. }) => Some(match code {
                            Code::Add => Op::AddV { dst, input },
                            Code::Sub => Op::SubV { dst, input },
                            Code::Mul => Op::MulV { dst, input },
                            Code::Div => Op::DivV { dst, input },
                        }),
                        Some(&Op::Const { value, .. }) => Some(match code {
                            Code::Add => Op::AddC { dst, value },
                            Code::Sub => Op::SubC { dst, value },
                            Code::Mul => Op::MulC { dst, value },
                            Code::Div => Op::DivC { dst, value },
                        }),
                        _ => None,
                    };
                    match fused {
                        Some(op) => {
                            ops.pop();
                            ops.push(op);
                        }
                        None => ops.push(match code {
                            Code::Add => Op::Add { dst },
                            Code::Sub => Op::Sub { dst },
                            Code::Mul => Op::Mul { dst },
                            Code::Div => Op::Div { dst },
                        }),
                    }
                    height -= 1;
                }
            }
            slots = slots.max(height);
        }
        Ok(Program {
            ops,
            slots,
            inputs: primitives.input_len(),
            nodes: tree.len(),
        })
    }

    /// Number of tree nodes compiled (fused instructions count their leaf).
    pub fn len(&self) -> usize {
        self.nodes
    }

    /// Always false for a compiled tree. Present for API symmetry.
    pub fn is_empty(&self) -> bool {
        self.nodes == 0
    }

    /// Number of inputs an evaluation must bind.
    pub fn input_len(&self) -> usize {
        self.inputs
    }

    #[inline(always)]
    fn run(&self, inputs: &[f64], s: &mut [f64]) -> f64 {
        for op in &self.ops {
            match *op {
                Op::Load { dst, input } => s[dst as usize] = inputs[input as usize],
                Op::Const { dst, value } => s[dst as usize] = value,
                Op::Add { dst } => {
                    let d = dst as usize;
                    s[d] += s[d + 1];
                }
                Op::Sub { dst } => {
                    let d = dst as usize;
                    s[d] = s[d + 1] - s[d];
                }
                Op::Mul { dst } => {
                    let d = dst as usize;
                    s[d] *= s[d + 1];
                }
                Op::Div { dst } => {
                    let d = dst as usize;
                    s[d] = protected_div(s[d + 1], s[d]);
                }
                Op::AddV { dst, input } => s[dst as usize] += inputs[input as usize],
                Op::SubV { dst, input } => {
                    s[dst as usize] = inputs[input as usize] - s[dst as usize];
                }
                Op::MulV { dst, input } => s[dst as usize] *= inputs[input as usize],
                Op::DivV { dst, input } => {
                    s[dst as usize] = protected_div(inputs[input as usize], s[dst as usize]);
                }
                Op::AddC { dst, value } => s[dst as usize] += value,
                Op::SubC { dst, value } => s[dst as usize] = value - s[dst as usize],
                Op::MulC { dst, value } => s[dst as usize] *= value,
                Op::DivC { dst, value } => s[dst as usize] = protected_div(value, s[dst as usize]),
            }
        }
        finite(s[0])
    }

    /// Evaluates one row. `inputs` must hold at least [`Program::input_len`]
    /// values (panics otherwise, as slice indexing does).
    #[inline]
    pub fn eval(&self, inputs: &[f64]) -> f64 {
        assert!(inputs.len() >= self.inputs, "too few inputs bound");
        if self.slots <= INLINE_SLOTS {
            let mut s = [0.0f64; INLINE_SLOTS];
            self.run(inputs, &mut s)
        } else {
            let mut s = vec![0.0f64; self.slots];
            self.run(inputs, &mut s)
        }
    }

    /// Evaluates many rows. `columns[i]` holds input `i` for every row (all
    /// the same length as `out`); results go to `out`. Same values as calling
    /// [`Program::eval`] row by row.
    pub fn eval_batch(&self, columns: &[&[f64]], out: &mut [f64]) {
        assert!(columns.len() >= self.inputs, "too few input columns");
        let n = out.len();
        assert!(
            columns[..self.inputs].iter().all(|c| c.len() == n),
            "input columns must match the output length"
        );
        let mut stack = vec![[0.0f64; LANES]; self.slots.max(1)];
        let mut start = 0;
        while start < n {
            let len = LANES.min(n - start);
            for op in &self.ops {
                match *op {
                    Op::Load { dst, input } => {
                        let col = &columns[input as usize][start..start + len];
                        stack[dst as usize][..len].copy_from_slice(col);
                    }
                    Op::Const { dst, value } => stack[dst as usize] = [value; LANES],
                    Op::Add { dst } => {
                        let (lo, hi) = stack.split_at_mut(dst as usize + 1);
                        let (d, a) = (&mut lo[dst as usize], &hi[0]);
                        for k in 0..LANES {
                            d[k] += a[k];
                        }
                    }
                    Op::Sub { dst } => {
                        let (lo, hi) = stack.split_at_mut(dst as usize + 1);
                        let (d, a) = (&mut lo[dst as usize], &hi[0]);
                        for k in 0..LANES {
                            d[k] = a[k] - d[k];
                        }
                    }
                    Op::Mul { dst } => {
                        let (lo, hi) = stack.split_at_mut(dst as usize + 1);
                        let (d, a) = (&mut lo[dst as usize], &hi[0]);
                        for k in 0..LANES {
                            d[k] *= a[k];
                        }
                    }
                    Op::Div { dst } => {
                        let (lo, hi) = stack.split_at_mut(dst as usize + 1);
                        let (d, a) = (&mut lo[dst as usize], &hi[0]);
                        for k in 0..LANES {
                            d[k] = protected_div(a[k], d[k]);
                        }
                    }
                    Op::AddV { dst, input }
                    | Op::SubV { dst, input }
                    | Op::MulV { dst, input }
                    | Op::DivV { dst, input } => {
                        let mut a = [0.0f64; LANES];
                        a[..len].copy_from_slice(&columns[input as usize][start..start + len]);
                        lanes(op, &mut stack[dst as usize], &a);
                    }
                    Op::AddC { dst, value }
                    | Op::SubC { dst, value }
                    | Op::MulC { dst, value }
                    | Op::DivC { dst, value } => {
                        lanes(op, &mut stack[dst as usize], &[value; LANES]);
                    }
                }
            }
            for (o, v) in out[start..start + len].iter_mut().zip(&stack[0][..len]) {
                *o = finite(*v);
            }
            start += len;
        }
    }
}

/// Applies a fused instruction across a block: `d = a op d`.
#[inline(always)]
fn lanes(op: &Op, d: &mut [f64; LANES], a: &[f64; LANES]) {
    match op {
        Op::AddV { .. } | Op::AddC { .. } => {
            for k in 0..LANES {
                d[k] += a[k];
            }
        }
        Op::SubV { .. } | Op::SubC { .. } => {
            for k in 0..LANES {
                d[k] = a[k] - d[k];
            }
        }
        Op::MulV { .. } | Op::MulC { .. } => {
            for k in 0..LANES {
                d[k] *= a[k];
            }
        }
        _ => {
            for k in 0..LANES {
                d[k] = protected_div(a[k], d[k]);
            }
        }
    }
}

/// Meaning of a primitive set over some value type, for [`interpret`].
pub trait Semantics {
    /// The single value type every primitive of the set produces and consumes.
    type Value: Copy;
    /// Value of a leaf: a variable, constant, random terminal or arity-0 function.
    fn leaf(&self, node: &Node) -> Self::Value;
    /// Applies function `id` to its children's values, `args[0]` being the first child.
    fn apply(&self, id: u16, args: &[Self::Value]) -> Self::Value;
}

/// Evaluates a pure (side-effect free, strict) tree under `semantics`.
/// `stack` is scratch space reused across calls to avoid allocation.
pub fn interpret<S: Semantics>(tree: &Tree, semantics: &S, stack: &mut Vec<S::Value>) -> S::Value {
    stack.clear();
    for n in tree.nodes().iter().rev() {
        match *n {
            Node::Func { id, arity } if arity > 0 => {
                let k = arity as usize;
                let base = stack.len() - k;
                // The first child was pushed last; reverse so args[0] is it.
                stack[base..].reverse();
                let v = semantics.apply(id, &stack[base..]);
                stack.truncate(base);
                stack.push(v);
            }
            _ => {
                let v = semantics.leaf(n);
                stack.push(v);
            }
        }
    }
    stack.pop().expect("a tree has a root")
}
