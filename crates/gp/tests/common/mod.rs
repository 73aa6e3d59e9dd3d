//! Helpers shared by the integration tests.
#![allow(dead_code)]

use snakeswarm_gp::problems::{BenchmarkProblem, Quartic};
use std::sync::LazyLock;

use snakeswarm_gp::{Erc, Evaluation, Fitness, Function, Genome, Node, PrimitiveSet, Tree};

static QUARTIC: LazyLock<Quartic> = LazyLock::new(Quartic::new);

/// Parses a tiny s-expression: `(add x (mul x float:0.5))`, `random`,
/// `move`. Atoms are variables, arity-0 functions, `random`, or `erc:value`.
pub fn sexpr(set: &PrimitiveSet, text: &str) -> Tree {
    let spaced = text.replace('(', " ( ").replace(')', " ) ");
    let tokens: Vec<&str> = spaced.split_whitespace().collect();
    let mut nodes = Vec::new();
    let mut pos = 0;
    parse(set, &tokens, &mut pos, &mut nodes);
    assert_eq!(pos, tokens.len(), "trailing tokens in {text}");
    Tree::from_nodes(nodes).expect("well-formed s-expression")
}

fn parse(set: &PrimitiveSet, t: &[&str], pos: &mut usize, out: &mut Vec<Node>) {
    let tok = t[*pos];
    *pos += 1;
    if tok == "(" {
        let name = t[*pos];
        *pos += 1;
        let id = set
            .function_index(name)
            .unwrap_or_else(|| panic!("no function {name}"));
        out.push(set.function_node(id));
        while t[*pos] != ")" {
            parse(set, t, pos, out);
        }
        *pos += 1;
    } else if tok == "random" {
        out.push(Node::Random);
    } else if let Some((erc, v)) = tok.split_once(':') {
        let e = set.erc_index(erc).unwrap_or_else(|| panic!("no erc {erc}"));
        out.push(Node::Const {
            erc: e as u16,
            value: v.parse().unwrap(),
        });
    } else if let Some(i) = set.variable_index(tok) {
        out.push(Node::Var(i as u16));
    } else {
        let id = set
            .function_index(tok)
            .unwrap_or_else(|| panic!("no primitive {tok}"));
        out.push(set.function_node(id));
    }
}

/// The simulator-style arithmetic set: four variables, both paper constants, random.
pub fn robot_set() -> PrimitiveSet {
    PrimitiveSet::arithmetic(
        &["lowestPH", "requests", "largestModuleSize", "moduleImpact"],
        Erc::paper_defaults(),
        true,
    )
    .unwrap()
}

/// A set with functions of arities 0 to 3 and every kind of leaf.
pub fn mixed_set() -> PrimitiveSet {
    PrimitiveSet::new(
        vec![
            Function::new("neg", 1),
            Function::new("add", 2),
            Function::new("if3", 3),
            Function::new("tick", 0),
        ],
        vec!["a".into(), "b".into()],
        Erc::paper_defaults(),
        true,
    )
    .unwrap()
}

/// Quartic fitness as a plain closure-compatible function.
pub fn quartic_fitness(g: &Genome, seed: u64) -> Evaluation {
    QUARTIC.evaluate(g, seed)
}

/// A noisy fitness: quartic plus noise drawn from the seed, so it exercises
/// seed derivation, repeats and cache-off.
pub fn noisy_quartic(g: &Genome, seed: u64) -> Evaluation {
    let e = QUARTIC.evaluate(g, seed);
    let noise = (snakeswarm_gp::seed::splitmix64(seed) >> 11) as f64 / (1u64 << 53) as f64;
    Evaluation::new(e.fitness + noise).with("noise", noise)
}

/// Whether the quartic problem counts `e` as solved.
pub fn quartic_success(e: &Evaluation) -> bool {
    QUARTIC.is_success(e)
}
