//! Typed tree genetic programming with XML genomes and reproducible parallel
//! evolution, after the XGP system of Kuyucu, Tanev & Shimohara (2013).
//!
//! The engine knows nothing of robots. A problem supplies a
//! [`PrimitiveSet`] (what trees are made of) and a [`Fitness`] (how good a
//! [`Genome`] is, to be **maximised**); the engine does the rest:
//!
//! * **Representation** ([`tree`], [`primitives`]): a genome is one or more
//!   named trees, each a flat prefix array of [`Node`]s. One value type per
//!   primitive set; functions of any arity (0 included, for actions),
//!   variables bound by index, ephemeral random constants
//!   ([`Erc`]) and an optional per-evaluation random terminal.
//! * **Evaluation** ([`eval`]): the built-in arithmetic set compiles to a
//!   [`Program`] with protected division and finite outputs; other value
//!   types plug in through [`Semantics`].
//! * **XML genomes** ([`xml`]): readable, exact round trip, checked on
//!   reading with line-numbered [`XmlError`]s.
//! * **Operators** ([`init`], [`operators`]): ramped half-and-half, subtree
//!   crossover (90% internal points), subtree, point and constant mutation,
//!   depth limit 17 and a node limit, with a copy-the-parent fallback.
//! * **The loop** ([`evolve`]): the paper's Table 3 as [`Config::default`];
//!   termination by generations, target fitness, evaluation budget or wall
//!   time; per-generation checkpoints and bit-exact [`Run::resume`].
//! * **Evaluators** ([`evaluator`]): [`SerialEvaluator`] and
//!   [`ParallelEvaluator`]; each evaluation's seed comes from
//!   [`seed::eval_seed`], so results do not depend on the thread count.
//! * **Reading** ([`show`]): a tree as a simplified infix formula.
//! * **Records** ([`record`]): CSV logbook, per-generation best XML, hall of
//!   fame.
//! * **Benchmarks** ([`problems`]): quartic regression, Santa Fe ant,
//!   6-multiplexer, even-4 parity, and [`problems::run_benchmark`].
//!
//! ```
//! use snakeswarm_gp::{Config, Evaluation, Genome, PrimitiveSet, Program, Run, SerialEvaluator};
//!
//! let set = PrimitiveSet::arithmetic(&["x"], vec![], false).unwrap();
//! let fitness = |g: &Genome, _seed: u64| {
//!     let p = Program::compile(&g.trees[0], &set).unwrap();
//!     let err: f64 = (0..10).map(|i| i as f64 / 10.0)
//!         .map(|x| (p.eval(&[x]) - (x * x + 1.0)).abs()).sum();
//!     Evaluation::new(-err)
//! };
//! let config = Config { population: 30, generations: 3, seed: 7, ..Config::default() };
//! let mut run = Run::new(config, set.clone(), None).unwrap();
//! run.run_to_end(&SerialEvaluator::new(fitness), &|_| {}, &mut |_| snakeswarm_gp::Control::Continue)
//!     .unwrap();
//! assert_eq!(run.logbook().len(), 3);
//! ```

#![warn(missing_docs)]

pub mod eval;
pub mod evaluator;
pub mod evolve;
pub mod init;
pub mod operators;
pub mod primitives;
pub mod problems;
pub mod record;
pub mod seed;
pub mod show;
pub mod tree;
pub mod xml;

pub use eval::{EvalError, Program, Semantics, interpret};
pub use evaluator::{Evaluation, Evaluator, Fitness, Job, ParallelEvaluator, SerialEvaluator};
pub use evolve::{Config, Control, Outcome, Progress, Run, RunError, StopReason};
pub use operators::{MutationWeights, OperatorConfig};
pub use primitives::{Erc, ErcKind, Function, PrimitiveError, PrimitiveSet};
pub use record::{CheckpointError, HallEntry, HallOfFame, LogRow};
pub use show::infix;
pub use tree::{Genome, Limits, Node, Tree, TreeError};
pub use xml::{XmlError, XmlErrorKind, read_genome, write_genome};
