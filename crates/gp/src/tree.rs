//! Flat prefix trees and multi-tree genomes.
//!
//! A tree is a `Vec<Node>` in prefix order: each function is followed by its
//! children's subtrees, first child first. Function nodes carry their arity,
//! so sizes, depths and subtree bounds are computed from the array alone,
//! without the primitive set.
//!
//! Depth counts edges: a lone leaf has depth 0, `add(x, y)` has depth 1
//! (Koza's convention, which the default limit of 17 assumes).

use std::hash::{Hash, Hasher};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::primitives::PrimitiveSet;

/// One node of a prefix tree.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub enum Node {
    /// Function `id` of the primitive set, with `arity` children following.
    Func {
        /// Index into [`PrimitiveSet::functions`].
        id: u16,
        /// Copy of the function's arity, so tree shape needs no lookup.
        arity: u8,
    },
    /// Variable bound at evaluation time, by index.
    Var(u16),
    /// Ephemeral random constant of kind `erc`, fixed at `value`.
    Const {
        /// Index into [`PrimitiveSet::ercs`].
        erc: u16,
        /// The constant's value.
        value: f64,
    },
    /// The per-evaluation random terminal.
    Random,
}

impl Node {
    /// Number of children.
    #[inline]
    pub fn arity(&self) -> usize {
        match *self {
            Node::Func { arity, .. } => arity as usize,
            _ => 0,
        }
    }

    /// Whether the node has children (crossover's "internal" nodes).
    #[inline]
    pub fn is_internal(&self) -> bool {
        self.arity() > 0
    }

    fn key(&self) -> (u8, u16, u64) {
        match *self {
            Node::Func { id, arity } => (0, id, arity as u64),
            Node::Var(i) => (1, i, 0),
            Node::Const { erc, value } => (2, erc, value.to_bits()),
            Node::Random => (3, 0, 0),
        }
    }
}

// Constants compare by bit pattern so that equality agrees with hashing and
// with "identical genome" for the cache; no NaN constant can exist anyway.
impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}
impl Eq for Node {}
impl Hash for Node {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.key().hash(state);
    }
}

/// Size and depth bounds every tree produced by the operators respects.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Limits {
    /// Maximum depth of each tree (edges from root to deepest leaf).
    pub max_depth: usize,
    /// Maximum number of nodes in each tree.
    pub max_nodes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_depth: 17,
            max_nodes: 512,
        }
    }
}

/// Why a node array is not a valid tree.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TreeError {
    /// The array is empty.
    #[error("empty tree")]
    Empty,
    /// The array ends before every function has its children.
    #[error("incomplete tree: children missing")]
    Incomplete,
    /// The array continues after the root's subtree is complete.
    #[error("trailing nodes after the tree is complete")]
    Trailing,
    /// A node names a primitive the set lacks, or a constant out of range.
    #[error("node {0} is not in the primitive set")]
    Foreign(usize),
    /// Deeper than allowed.
    #[error("depth {depth} exceeds the limit {limit}")]
    TooDeep {
        /// The tree's depth.
        depth: usize,
        /// The limit.
        limit: usize,
    },
    /// Larger than allowed.
    #[error("{nodes} nodes exceed the limit {limit}")]
    TooLarge {
        /// The tree's size.
        nodes: usize,
        /// The limit.
        limit: usize,
    },
}

/// An expression tree stored as a prefix node array.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "Vec<Node>", into = "Vec<Node>")]
pub struct Tree {
    nodes: Vec<Node>,
}

impl TryFrom<Vec<Node>> for Tree {
    type Error = TreeError;
    fn try_from(nodes: Vec<Node>) -> Result<Self, TreeError> {
        Tree::from_nodes(nodes)
    }
}

impl From<Tree> for Vec<Node> {
    fn from(t: Tree) -> Self {
        t.nodes
    }
}

impl Tree {
    /// Wraps a prefix array after checking it is exactly one complete tree.
    pub fn from_nodes(nodes: Vec<Node>) -> Result<Self, TreeError> {
        if nodes.is_empty() {
            return Err(TreeError::Empty);
        }
        let mut need = 1usize;
        for n in &nodes {
            if need == 0 {
                return Err(TreeError::Trailing);
            }
            need = need - 1 + n.arity();
        }
        if need != 0 {
            return Err(TreeError::Incomplete);
        }
        Ok(Self { nodes })
    }

    /// Internal constructor for arrays the operators built correctly by construction.
    pub(crate) fn from_nodes_unchecked(nodes: Vec<Node>) -> Self {
        debug_assert!(Tree::from_nodes(nodes.clone()).is_ok());
        Self { nodes }
    }

    /// The prefix node array.
    #[inline]
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// Number of nodes.
    #[inline]
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a tree has at least one node. Present for API symmetry.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// One past the last node of the subtree rooted at `start`.
    pub fn subtree_end(&self, start: usize) -> usize {
        subtree_end(&self.nodes, start)
    }

    /// For every node, one past the end of its subtree (see [`subtree_ends`]).
    pub fn subtree_ends(&self) -> Vec<usize> {
        subtree_ends(&self.nodes)
    }

    /// Depth of the whole tree (a lone leaf is 0).
    pub fn depth(&self) -> usize {
        depth_of(&self.nodes)
    }

    /// Depth of every node from the root, in prefix order.
    pub fn node_depths(&self) -> Vec<usize> {
        let mut out = Vec::with_capacity(self.nodes.len());
        // Stack of (depth of the parent, children still to place).
        let mut stack: Vec<(usize, usize)> = Vec::new();
        for n in &self.nodes {
            let d = match stack.last_mut() {
                None => 0,
                Some((pd, left)) => {
                    *left -= 1;
                    *pd + 1
                }
            };
            out.push(d);
            while stack.last().is_some_and(|&(_, l)| l == 0) {
                stack.pop();
            }
            if n.arity() > 0 {
                stack.push((d, n.arity()));
            }
        }
        out
    }

    /// Checks primitives and limits.
    pub fn validate(&self, primitives: &PrimitiveSet, limits: &Limits) -> Result<(), TreeError> {
        if let Some(i) = self.nodes.iter().position(|n| !primitives.accepts(n)) {
            return Err(TreeError::Foreign(i));
        }
        if self.nodes.len() > limits.max_nodes {
            return Err(TreeError::TooLarge {
                nodes: self.nodes.len(),
                limit: limits.max_nodes,
            });
        }
        let depth = self.depth();
        if depth > limits.max_depth {
            return Err(TreeError::TooDeep {
                depth,
                limit: limits.max_depth,
            });
        }
        Ok(())
    }

    /// Whether the tree is within `limits` (shape only).
    pub fn within(&self, limits: &Limits) -> bool {
        self.nodes.len() <= limits.max_nodes && self.depth() <= limits.max_depth
    }

    /// A copy with the subtree at `start` replaced by `with` (a complete subtree).
    pub fn replace_subtree(&self, start: usize, with: &[Node]) -> Tree {
        let end = self.subtree_end(start);
        let mut nodes = Vec::with_capacity(self.nodes.len() - (end - start) + with.len());
        nodes.extend_from_slice(&self.nodes[..start]);
        nodes.extend_from_slice(with);
        nodes.extend_from_slice(&self.nodes[end..]);
        Tree::from_nodes_unchecked(nodes)
    }

    /// Mutable access for in-place node changes that keep the shape (point and constant mutation).
    pub(crate) fn nodes_mut(&mut self) -> &mut [Node] {
        &mut self.nodes
    }
}

/// One past the last node of the subtree rooted at `start` in a prefix array.
pub fn subtree_end(nodes: &[Node], start: usize) -> usize {
    let mut need = 1usize;
    let mut i = start;
    while need > 0 {
        need = need - 1 + nodes[i].arity();
        i += 1;
    }
    i
}

/// Depth of a complete prefix array.
pub fn depth_of(nodes: &[Node]) -> usize {
    // Forward scan keeping (depth, children still to start) for each open
    // function; the stack is never deeper than the tree, so ordinary trees
    // fit the fixed array and the scan allocates nothing.
    const INLINE: usize = 48;
    let mut stack = [(0u32, 0u32); INLINE];
    let mut top = 0usize;
    let mut max = 0u32;
    for n in nodes {
        let d = if top == 0 {
            0
        } else {
            let parent = &mut stack[top - 1];
            let d = parent.0 + 1;
            parent.1 -= 1;
            if parent.1 == 0 {
                top -= 1;
            }
            d
        };
        max = max.max(d);
        let a = n.arity();
        if a > 0 {
            if top == INLINE {
                return depth_of_deep(nodes);
            }
            stack[top] = (d, a as u32);
            top += 1;
        }
    }
    max as usize
}

/// [`depth_of`] for trees deeper than its fixed stack.
fn depth_of_deep(nodes: &[Node]) -> usize {
    // Reverse scan: each function's depth is one more than its deepest child.
    let mut stack: Vec<usize> = Vec::with_capacity(64);
    for n in nodes.iter().rev() {
        let a = n.arity();
        if a == 0 {
            stack.push(0);
        } else {
            let mut m = 0;
            for _ in 0..a {
                m = m.max(stack.pop().unwrap_or(0));
            }
            stack.push(m + 1);
        }
    }
    stack.pop().unwrap_or(0)
}

/// For every node, one past the end of its subtree, in O(n).
pub fn subtree_ends(nodes: &[Node]) -> Vec<usize> {
    let mut ends = vec![0usize; nodes.len()];
    for i in (0..nodes.len()).rev() {
        // Children start at i + 1 and follow one another.
        let mut j = i + 1;
        for _ in 0..nodes[i].arity() {
            j = ends[j];
        }
        ends[i] = j;
    }
    ends
}

/// A genome: one tree per configured tree name, in configuration order.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Genome {
    /// The trees, indexed like the run's `tree_names`.
    pub trees: Vec<Tree>,
}

impl Hash for Genome {
    fn hash<H: Hasher>(&self, state: &mut H) {
        state.write_u64(self.hash64());
    }
}

impl Genome {
    /// Wraps trees.
    pub fn new(trees: Vec<Tree>) -> Self {
        Self { trees }
    }

    /// Total node count over all trees.
    pub fn size(&self) -> usize {
        self.trees.iter().map(Tree::len).sum()
    }

    /// Depth of the deepest tree.
    pub fn depth(&self) -> usize {
        self.trees.iter().map(Tree::depth).max().unwrap_or(0)
    }

    /// A stable 64-bit hash of the genome's content (independent of Rust
    /// version and process, unlike `std`'s hasher), used to key the cache.
    /// One multiply per node keeps it cheap next to a fitness evaluation;
    /// equal hashes are always confirmed by comparing genomes.
    pub fn hash64(&self) -> u64 {
        const K: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut h = 0x243F_6A88_85A3_08D3u64;
        for t in &self.trees {
            h = (h.rotate_left(5) ^ t.len() as u64).wrapping_mul(K);
            for n in t.nodes() {
                let (a, b, c) = n.key();
                let k = ((a as u64) << 56 | (b as u64) << 8) ^ c.rotate_left(17);
                h = (h.rotate_left(5) ^ k).wrapping_mul(K);
            }
        }
        crate::seed::splitmix64(h)
    }

    /// Checks every tree against the primitive set and limits.
    pub fn validate(&self, primitives: &PrimitiveSet, limits: &Limits) -> Result<(), TreeError> {
        self.trees
            .iter()
            .try_for_each(|t| t.validate(primitives, limits))
    }
}

// Here rather than in primitives.rs, so that the primitive set knows nothing of trees.
impl PrimitiveSet {
    /// Whether `node` refers to primitives this set has (with a constant in range).
    pub fn accepts(&self, node: &Node) -> bool {
        match *node {
            Node::Func { id, arity } => self
                .functions()
                .get(id as usize)
                .is_some_and(|f| f.arity == arity),
            Node::Var(i) => (i as usize) < self.variables().len(),
            Node::Const { erc, value } => self
                .ercs()
                .get(erc as usize)
                .is_some_and(|e| e.contains(value)),
            Node::Random => self.has_random_terminal(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(depth: usize) -> Vec<Node> {
        let mut v = vec![Node::Func { id: 0, arity: 1 }; depth];
        v.push(Node::Var(0));
        v
    }

    #[test]
    fn depth_agrees_with_node_depths_deep_and_shallow() {
        for d in [0, 1, 5, 47, 48, 49, 200] {
            let t = Tree::from_nodes(chain(d)).unwrap();
            assert_eq!(t.depth(), d);
            assert_eq!(depth_of_deep(t.nodes()), d);
            assert_eq!(t.node_depths().into_iter().max().unwrap(), d);
        }
        // A wide binary tree: add(add(x, x), x) nested.
        let mut v = Vec::new();
        for _ in 0..60 {
            v.push(Node::Func { id: 1, arity: 2 });
            v.push(Node::Var(1));
        }
        v.push(Node::Var(0));
        let t = Tree::from_nodes(v).unwrap();
        assert_eq!(t.depth(), 60);
        assert_eq!(depth_of_deep(t.nodes()), 60);
        let ends = t.subtree_ends();
        for (i, e) in ends.iter().enumerate() {
            assert_eq!(*e, t.subtree_end(i));
        }
    }

    #[test]
    fn malformed_arrays_are_refused() {
        assert_eq!(Tree::from_nodes(vec![]), Err(TreeError::Empty));
        assert_eq!(
            Tree::from_nodes(vec![Node::Func { id: 0, arity: 2 }, Node::Var(0)]),
            Err(TreeError::Incomplete)
        );
        assert_eq!(
            Tree::from_nodes(vec![Node::Var(0), Node::Var(0)]),
            Err(TreeError::Trailing)
        );
    }
}
