//! Random trees and ramped half-and-half initialisation.

use std::collections::HashSet;

use rand::Rng;

use crate::primitives::PrimitiveSet;
use crate::tree::{Genome, Limits, Node, Tree};

/// How a random tree fills its depth budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Every branch reaches exactly the target depth.
    Full,
    /// Branches may end early: between the minimum and the target depth
    /// every primitive (function or leaf) is equally likely; above the
    /// minimum depth (and at the root) only functions are drawn.
    Grow,
}

/// Appends a random subtree to `out`: for [`Method::Full`] of exactly
/// `depth`; for [`Method::Grow`] every branch reaches at least `min_depth`
/// (functions are forced above it) and at most `depth`. Depths are exact only
/// when the set has functions to build with.
pub fn random_subtree<R: Rng + ?Sized>(
    primitives: &PrimitiveSet,
    rng: &mut R,
    min_depth: usize,
    depth: usize,
    method: Method,
    out: &mut Vec<Node>,
) {
    // Explicit stack of depths still to fill, so generation never recurses.
    let mut pending: Vec<usize> = vec![0];
    while let Some(d) = pending.pop() {
        let node = if d >= depth || !primitives.has_internal() {
            primitives.random_leaf(rng)
        } else {
            match method {
                Method::Full => primitives.random_internal(rng),
                Method::Grow if d < min_depth.max(1) => primitives.random_internal(rng),
                Method::Grow => primitives.random_any(rng),
            }
        };
        out.push(node);
        for _ in 0..node.arity() {
            pending.push(d + 1);
        }
    }
}

/// A random tree of the given depth and method (grow trees no shallower than `min_depth`).
pub fn random_tree<R: Rng + ?Sized>(
    primitives: &PrimitiveSet,
    rng: &mut R,
    min_depth: usize,
    depth: usize,
    method: Method,
) -> Tree {
    let mut nodes = Vec::new();
    random_subtree(primitives, rng, min_depth, depth, method, &mut nodes);
    Tree::from_nodes_unchecked(nodes)
}

/// Attempts at drawing a genome that is within the limits and not yet in the
/// population before settling (see [`ramped_half_and_half`]).
const ATTEMPTS: usize = 20;

/// Koza's ramped half-and-half: individual `i` gets depth
/// `min_depth + i % (max_depth - min_depth + 1)` and alternates full and grow
/// by blocks of that many, so every (depth, method) pair is equally
/// represented. Grow trees reach at least `min_depth` on every branch, so
/// every initial tree's depth lies in `[min_depth, max_depth]`. Each of the
/// genome's `trees` is drawn independently with the individual's depth and
/// method.
///
/// Fallbacks: a draw that breaks `limits` (a full tree of high-arity
/// functions can exceed the node limit) is redrawn, and after
/// `ATTEMPTS` failures the depth is lowered by one and tried again. A
/// duplicate of an earlier individual is redrawn up to `ATTEMPTS` times, then
/// accepted, so small primitive sets still fill the population.
pub fn ramped_half_and_half<R: Rng + ?Sized>(
    primitives: &PrimitiveSet,
    rng: &mut R,
    count: usize,
    trees: usize,
    min_depth: usize,
    max_depth: usize,
    limits: &Limits,
) -> Vec<Genome> {
    let span = max_depth.saturating_sub(min_depth) + 1;
    let mut seen: HashSet<Genome> = HashSet::new();
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let mut depth = min_depth + i % span;
        let method = if (i / span).is_multiple_of(2) {
            Method::Full
        } else {
            Method::Grow
        };
        let mut attempts = 0;
        let genome = loop {
            let g = Genome::new(
                (0..trees)
                    .map(|_| random_tree(primitives, rng, min_depth.min(depth), depth, method))
                    .collect(),
            );
            attempts += 1;
            let fits = g.trees.iter().all(|t| t.within(limits));
            if !fits {
                if attempts >= ATTEMPTS && depth > 0 {
                    depth -= 1;
                    attempts = 0;
                }
                continue;
            }
            if seen.contains(&g) && attempts < ATTEMPTS {
                continue;
            }
            break g;
        };
        seen.insert(genome.clone());
        out.push(genome);
    }
    out
}

// Drawing nodes lives here, with the random trees, so that the primitive set
// stays a description that knows nothing of trees.
impl PrimitiveSet {
    /// The function node for function `id`.
    pub fn function_node(&self, id: usize) -> Node {
        Node::Func {
            id: id as u16,
            arity: self.functions()[id].arity,
        }
    }

    /// A uniformly chosen function with arity > 0. Panics if there is none
    /// (callers check [`PrimitiveSet::has_internal`]).
    pub fn random_internal<R: Rng + ?Sized>(&self, rng: &mut R) -> Node {
        let k = rng.random_range(0..self.internal_count());
        let id = self
            .functions()
            .iter()
            .enumerate()
            .filter(|(_, f)| f.arity > 0)
            .nth(k)
            .map(|(i, _)| i)
            .expect("k < internal count");
        self.function_node(id)
    }

    /// A uniformly chosen leaf; a constant gets a freshly drawn value.
    pub fn random_leaf<R: Rng + ?Sized>(&self, rng: &mut R) -> Node {
        let mut k = rng.random_range(0..self.leaf_count());
        for (i, f) in self.functions().iter().enumerate() {
            if f.arity == 0 {
                if k == 0 {
                    return self.function_node(i);
                }
                k -= 1;
            }
        }
        if k < self.variables().len() {
            return Node::Var(k as u16);
        }
        k -= self.variables().len();
        if k < self.ercs().len() {
            return Node::Const {
                erc: k as u16,
                value: self.ercs()[k].sample(rng),
            };
        }
        Node::Random
    }

    /// Chooses among internal functions and leaves with equal weight per
    /// primitive, as the grow method does.
    pub(crate) fn random_any<R: Rng + ?Sized>(&self, rng: &mut R) -> Node {
        let internal = self.internal_count();
        let k = rng.random_range(0..internal + self.leaf_count());
        if k < internal {
            self.random_internal(rng)
        } else {
            self.random_leaf(rng)
        }
    }
}
