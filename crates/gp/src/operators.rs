//! Variation and selection operators.
//!
//! Every operator returns trees within the configured [`Limits`]. The
//! fallback when a child would break them: the operator retries with freshly
//! chosen points up to [`OperatorConfig::retries`] times, and if every try
//! breaks a limit the child is an unchanged copy of its parent (Koza's rule,
//! with retries first so that large parents still get varied).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::init::{Method, random_subtree};
use crate::primitives::PrimitiveSet;
use crate::tree::{Genome, Limits, Node, Tree};

/// Parameters of the variation operators.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OperatorConfig {
    /// Depth and size bounds on every tree.
    pub limits: Limits,
    /// Probability that a crossover point is an internal (function) node
    /// rather than a leaf, when the tree has one.
    pub internal_node_prob: f64,
    /// Maximum depth of the random subtree grown by subtree mutation.
    pub mutation_depth: usize,
    /// Tries before an operator falls back to copying the parent.
    pub retries: usize,
    /// Standard deviation of constant mutation, as a fraction of the
    /// constant's range (integers move by at least 1).
    pub constant_sigma: f64,
}

impl Default for OperatorConfig {
    fn default() -> Self {
        Self {
            limits: Limits::default(),
            internal_node_prob: 0.9,
            mutation_depth: 4,
            retries: 5,
            constant_sigma: 0.1,
        }
    }
}

/// Picks a node: internal with probability `internal_prob` (if there is one),
/// otherwise a leaf, uniformly within the chosen class.
fn pick_point<R: Rng + ?Sized>(tree: &Tree, internal_prob: f64, rng: &mut R) -> usize {
    let nodes = tree.nodes();
    let internal = nodes.iter().filter(|n| n.is_internal()).count();
    let leaves = nodes.len() - internal;
    let want_internal = internal > 0 && (leaves == 0 || rng.random_bool(internal_prob));
    let k = rng.random_range(0..if want_internal { internal } else { leaves });
    nodes
        .iter()
        .enumerate()
        .filter(|(_, n)| n.is_internal() == want_internal)
        .nth(k)
        .map(|(i, _)| i)
        .expect("k is below the class size")
}

/// Subtree crossover: the same tree (by position, hence by name) is chosen in
/// both parents, and a subtree of each is swapped. Returns two children.
pub fn crossover<R: Rng + ?Sized>(
    a: &Genome,
    b: &Genome,
    config: &OperatorConfig,
    rng: &mut R,
) -> (Genome, Genome) {
    let t = rng.random_range(0..a.trees.len().min(b.trees.len()));
    let (ta, tb) = (&a.trees[t], &b.trees[t]);
    let mut first: Option<Tree> = None;
    let mut second: Option<Tree> = None;
    for _ in 0..=config.retries {
        let pa = pick_point(ta, config.internal_node_prob, rng);
        let pb = pick_point(tb, config.internal_node_prob, rng);
        let sa = &ta.nodes()[pa..ta.subtree_end(pa)];
        let sb = &tb.nodes()[pb..tb.subtree_end(pb)];
        if first.is_none() {
            let c = ta.replace_subtree(pa, sb);
            if c.within(&config.limits) {
                first = Some(c);
            }
        }
        if second.is_none() {
            let c = tb.replace_subtree(pb, sa);
            if c.within(&config.limits) {
                second = Some(c);
            }
        }
        if first.is_some() && second.is_some() {
            break;
        }
    }
    let mut ca = a.clone();
    let mut cb = b.clone();
    if let Some(c) = first {
        ca.trees[t] = c;
    }
    if let Some(c) = second {
        cb.trees[t] = c;
    }
    (ca, cb)
}

/// Subtree mutation: a uniformly chosen node of a uniformly chosen tree is
/// replaced by a grown random subtree of depth up to `mutation_depth`.
pub fn subtree_mutation<R: Rng + ?Sized>(
    g: &Genome,
    primitives: &PrimitiveSet,
    config: &OperatorConfig,
    rng: &mut R,
) -> Genome {
    let t = rng.random_range(0..g.trees.len());
    let tree = &g.trees[t];
    let mut out = g.clone();
    let mut fresh = Vec::new();
    for _ in 0..=config.retries {
        let p = rng.random_range(0..tree.len());
        let depth = rng.random_range(0..=config.mutation_depth);
        fresh.clear();
        random_subtree(primitives, rng, 0, depth, Method::Grow, &mut fresh);
        let c = tree.replace_subtree(p, &fresh);
        if c.within(&config.limits) {
            out.trees[t] = c;
            break;
        }
    }
    out
}

/// Point mutation: one uniformly chosen node is replaced by a primitive of
/// the same arity (a different function, or any leaf, a constant getting a
/// fresh value). The shape is unchanged, so limits always hold. A function
/// with no same-arity alternative leaves the genome unchanged.
pub fn point_mutation<R: Rng + ?Sized>(
    g: &Genome,
    primitives: &PrimitiveSet,
    rng: &mut R,
) -> Genome {
    let t = rng.random_range(0..g.trees.len());
    let mut out = g.clone();
    let nodes = out.trees[t].nodes_mut();
    let p = rng.random_range(0..nodes.len());
    match nodes[p] {
        Node::Func { id, arity } if arity > 0 => {
            let alts = primitives.same_arity_alternatives(id as usize);
            if !alts.is_empty() {
                let k = alts[rng.random_range(0..alts.len())];
                nodes[p] = primitives.function_node(k);
            }
        }
        _ => nodes[p] = primitives.random_leaf(rng),
    }
    out
}

/// A standard normal draw (Box–Muller), so no distribution crate is needed.
fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // in (0, 1], so ln is finite
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Constant mutation: one uniformly chosen constant is moved by a Gaussian
/// step (`constant_sigma` of its range; integers by at least one) and clamped
/// to its range. A genome without constants gets a point mutation instead.
pub fn constant_mutation<R: Rng + ?Sized>(
    g: &Genome,
    primitives: &PrimitiveSet,
    config: &OperatorConfig,
    rng: &mut R,
) -> Genome {
    let total: usize = g
        .trees
        .iter()
        .map(|t| {
            t.nodes()
                .iter()
                .filter(|n| matches!(n, Node::Const { .. }))
                .count()
        })
        .sum();
    if total == 0 {
        return point_mutation(g, primitives, rng);
    }
    let mut k = rng.random_range(0..total);
    let mut out = g.clone();
    for tree in &mut out.trees {
        for node in tree.nodes_mut() {
            if let Node::Const { erc, value } = *node {
                if k == 0 {
                    let e = &primitives.ercs()[erc as usize];
                    let sigma = config.constant_sigma * (e.max - e.min);
                    let step = standard_normal(rng) * sigma;
                    let step = match e.kind {
                        crate::primitives::ErcKind::Float => step,
                        crate::primitives::ErcKind::Int => {
                            let s = step.round();
                            if s == 0.0 {
                                if rng.random_bool(0.5) { 1.0 } else { -1.0 }
                            } else {
                                s
                            }
                        }
                    };
                    *node = Node::Const {
                        erc,
                        value: e.clamp(value + step),
                    };
                    return out;
                }
                k -= 1;
            }
        }
    }
    out
}

/// Relative weights of the three mutation operators when an individual is mutated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MutationWeights {
    /// Weight of [`subtree_mutation`].
    pub subtree: f64,
    /// Weight of [`point_mutation`].
    pub point: f64,
    /// Weight of [`constant_mutation`].
    pub constant: f64,
}

impl Default for MutationWeights {
    fn default() -> Self {
        Self {
            subtree: 0.5,
            point: 0.25,
            constant: 0.25,
        }
    }
}

/// Applies one mutation operator chosen by `weights`.
pub fn mutate<R: Rng + ?Sized>(
    g: &Genome,
    primitives: &PrimitiveSet,
    config: &OperatorConfig,
    weights: &MutationWeights,
    rng: &mut R,
) -> Genome {
    let total = weights.subtree + weights.point + weights.constant;
    let r = rng.random::<f64>() * total;
    if r < weights.subtree {
        subtree_mutation(g, primitives, config, rng)
    } else if r < weights.subtree + weights.point {
        point_mutation(g, primitives, rng)
    } else {
        constant_mutation(g, primitives, config, rng)
    }
}

/// Tournament selection: `size` uniformly drawn contestants (with
/// replacement); the highest fitness wins, the earlier draw on ties.
pub fn tournament<R: Rng + ?Sized>(fitness: &[f64], size: usize, rng: &mut R) -> usize {
    let mut best = rng.random_range(0..fitness.len());
    for _ in 1..size {
        let c = rng.random_range(0..fitness.len());
        if fitness[c] > fitness[best] {
            best = c;
        }
    }
    best
}
