//! The primitive set: which functions and terminals a tree may be built from.
//!
//! A primitive set carries names and arities only; what a function *means* is
//! supplied by whoever evaluates a tree (the built-in arithmetic
//! [`Program`](crate::eval::Program), or a problem's own interpreter through
//! [`Semantics`](crate::eval::Semantics)). That split is what lets one engine
//! evolve arithmetic expressions, boolean circuits and side-effecting ant
//! programs alike: one value type per primitive set.

use rand::Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Names of the built-in arithmetic functions, all of arity 2.
pub const ARITHMETIC_FUNCTIONS: [&str; 4] = ["add", "sub", "mul", "div"];

/// Element names the XML genome format reserves for its own structure.
pub const RESERVED_NAMES: [&str; 5] = ["genome", "tree", "var", "const", "random"];

/// A function primitive: a name (also its XML element name) and an arity.
///
/// Arity 0 is allowed and makes the function a leaf, as the ant's `move`,
/// `left` and `right` are: actions taken at evaluation time rather than
/// values bound beforehand.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Function {
    /// Name used in XML and looked up by interpreters.
    pub name: String,
    /// Number of children.
    pub arity: u8,
}

impl Function {
    /// A function with the given name and arity.
    pub fn new(name: impl Into<String>, arity: u8) -> Self {
        Self {
            name: name.into(),
            arity,
        }
    }
}

/// Whether an ephemeral random constant takes real or whole values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ErcKind {
    /// Uniform real in `[min, max]`.
    Float,
    /// Uniform integer in `[min, max]`, stored as an integral `f64`.
    Int,
}

/// An ephemeral random constant: drawn once when the node is created, then
/// fixed (until constant or point mutation changes it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Erc {
    /// Name written as the `type` attribute of `<const>`.
    pub name: String,
    /// Real or integer.
    pub kind: ErcKind,
    /// Smallest value, inclusive.
    pub min: f64,
    /// Largest value, inclusive.
    pub max: f64,
}

impl Erc {
    /// A real-valued constant in `[min, max]`.
    pub fn float(name: impl Into<String>, min: f64, max: f64) -> Self {
        Self {
            name: name.into(),
            kind: ErcKind::Float,
            min,
            max,
        }
    }

    /// An integer-valued constant in `[min, max]`.
    pub fn int(name: impl Into<String>, min: i64, max: i64) -> Self {
        Self {
            name: name.into(),
            kind: ErcKind::Int,
            min: min as f64,
            max: max as f64,
        }
    }

    /// The constants the paper's XGP uses: `float` in [0, 1] and `int` in [0, 100].
    pub fn paper_defaults() -> Vec<Erc> {
        vec![Erc::float("float", 0.0, 1.0), Erc::int("int", 0, 100)]
    }

    /// Draws a fresh value.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match self.kind {
            ErcKind::Float => {
                if self.min == self.max {
                    self.min
                } else {
                    rng.random_range(self.min..=self.max)
                }
            }
            ErcKind::Int => rng.random_range(self.min as i64..=self.max as i64) as f64,
        }
    }

    /// Whether `value` is one this constant could hold.
    pub fn contains(&self, value: f64) -> bool {
        value.is_finite()
            && value >= self.min
            && value <= self.max
            && (self.kind == ErcKind::Float || value.fract() == 0.0)
    }

    /// Brings a perturbed value back into the range (and to a whole number for
    /// integers), so mutation can never create a constant reading would reject.
    pub fn clamp(&self, value: f64) -> f64 {
        let v = if value.is_finite() { value } else { self.min };
        let v = v.clamp(self.min, self.max);
        match self.kind {
            ErcKind::Float => v,
            ErcKind::Int => v.round().clamp(self.min, self.max),
        }
    }
}

/// Why a primitive set was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PrimitiveError {
    /// A name is not a plain XML name (letters, digits, `_`, `-`, `.`, not starting with a digit, `-` or `.`).
    #[error(
        "`{0}` is not a valid primitive name (use letters, digits, `_`, `-`, `.`; start with a letter or `_`)"
    )]
    InvalidName(String),
    /// A function name collides with the genome format's own elements.
    #[error("`{0}` is reserved by the XML genome format")]
    Reserved(String),
    /// Two primitives of the same kind share a name.
    #[error("duplicate name `{0}`")]
    Duplicate(String),
    /// A constant's range is empty, infinite, or (for integers) not whole.
    #[error("constant `{0}` has an invalid range")]
    BadRange(String),
    /// Nothing can end a branch, so no finite tree exists.
    #[error("the primitive set has no leaves (terminals, constants or arity-0 functions)")]
    NoLeaves,
    /// More primitives than a node can index.
    #[error("too many primitives of one kind (at most 65535)")]
    TooMany,
}

/// Functions, variables, constants and the optional random terminal that trees are built from.
///
/// Variables are bound by index at evaluation time, in the order given here.
/// When the random terminal is on, it reads the slot just after the last
/// variable (see [`PrimitiveSet::random_slot`]), so a caller binds it like one
/// more variable whose value it draws afresh for each evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrimitiveSet {
    functions: Vec<Function>,
    variables: Vec<String>,
    ercs: Vec<Erc>,
    random_terminal: bool,
}

/// Whether `name` is a plain XML name we are happy to use as an element or attribute value.
pub(crate) fn is_xml_name(name: &str) -> bool {
    let mut chars = name.chars();
    match chars.next() {
        Some(c) if c.is_ascii_alphabetic() || c == '_' => {}
        _ => return false,
    }
    chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

impl PrimitiveSet {
    /// Builds and checks a primitive set.
    pub fn new(
        functions: Vec<Function>,
        variables: Vec<String>,
        ercs: Vec<Erc>,
        random_terminal: bool,
    ) -> Result<Self, PrimitiveError> {
        let set = Self {
            functions,
            variables,
            ercs,
            random_terminal,
        };
        set.validate()?;
        Ok(set)
    }

    /// The built-in arithmetic set `{add, sub, mul, div}` (protected division,
    /// see [`crate::eval`]) over the given variables.
    pub fn arithmetic(
        variables: &[&str],
        ercs: Vec<Erc>,
        random_terminal: bool,
    ) -> Result<Self, PrimitiveError> {
        Self::new(
            ARITHMETIC_FUNCTIONS
                .iter()
                .map(|n| Function::new(*n, 2))
                .collect(),
            variables.iter().map(|v| v.to_string()).collect(),
            ercs,
            random_terminal,
        )
    }

    /// Checks the invariants [`PrimitiveSet::new`] promises; also run on sets read from checkpoints.
    pub fn validate(&self) -> Result<(), PrimitiveError> {
        if self.functions.len() > u16::MAX as usize
            || self.variables.len() >= u16::MAX as usize
            || self.ercs.len() > u16::MAX as usize
        {
            return Err(PrimitiveError::TooMany);
        }
        let mut seen = std::collections::HashSet::new();
        for f in &self.functions {
            if !is_xml_name(&f.name) {
                return Err(PrimitiveError::InvalidName(f.name.clone()));
            }
            if RESERVED_NAMES.contains(&f.name.as_str()) {
                return Err(PrimitiveError::Reserved(f.name.clone()));
            }
            if !seen.insert(f.name.as_str()) {
                return Err(PrimitiveError::Duplicate(f.name.clone()));
            }
        }
        let mut seen = std::collections::HashSet::new();
        for v in &self.variables {
            if !is_xml_name(v) {
                return Err(PrimitiveError::InvalidName(v.clone()));
            }
            if !seen.insert(v.as_str()) {
                return Err(PrimitiveError::Duplicate(v.clone()));
            }
        }
        let mut seen = std::collections::HashSet::new();
        for e in &self.ercs {
            if !is_xml_name(&e.name) {
                return Err(PrimitiveError::InvalidName(e.name.clone()));
            }
            if !seen.insert(e.name.as_str()) {
                return Err(PrimitiveError::Duplicate(e.name.clone()));
            }
            let whole = e.kind == ErcKind::Float || (e.min.fract() == 0.0 && e.max.fract() == 0.0);
            if !(e.min.is_finite() && e.max.is_finite() && e.min <= e.max && whole) {
                return Err(PrimitiveError::BadRange(e.name.clone()));
            }
        }
        if self.leaf_count() == 0 {
            return Err(PrimitiveError::NoLeaves);
        }
        Ok(())
    }

    /// All functions, indexed by [`Node::Func`]'s `id`.
    pub fn functions(&self) -> &[Function] {
        &self.functions
    }

    /// Variable names, in binding order.
    pub fn variables(&self) -> &[String] {
        &self.variables
    }

    /// Ephemeral random constant kinds, indexed by [`Node::Const`]'s `erc`.
    pub fn ercs(&self) -> &[Erc] {
        &self.ercs
    }

    /// Whether the per-evaluation random terminal is available.
    pub fn has_random_terminal(&self) -> bool {
        self.random_terminal
    }

    /// The input slot the random terminal reads, if it is on: one past the last variable.
    pub fn random_slot(&self) -> Option<usize> {
        self.random_terminal.then_some(self.variables.len())
    }

    /// How many input values an evaluation binds: the variables plus the random slot.
    pub fn input_len(&self) -> usize {
        self.variables.len() + usize::from(self.random_terminal)
    }

    /// Index of the variable called `name`.
    pub fn variable_index(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v == name)
    }

    /// Index of the function called `name`.
    pub fn function_index(&self, name: &str) -> Option<usize> {
        self.functions.iter().position(|f| f.name == name)
    }

    /// Index of the constant kind called `name`.
    pub fn erc_index(&self, name: &str) -> Option<usize> {
        self.ercs.iter().position(|e| e.name == name)
    }

    pub(crate) fn internal_count(&self) -> usize {
        self.functions.iter().filter(|f| f.arity > 0).count()
    }

    /// Number of distinct leaf choices: arity-0 functions, variables, constant kinds, random.
    pub fn leaf_count(&self) -> usize {
        self.functions.iter().filter(|f| f.arity == 0).count()
            + self.variables.len()
            + self.ercs.len()
            + usize::from(self.random_terminal)
    }

    /// Whether any function has children; without one every tree is a single leaf.
    pub fn has_internal(&self) -> bool {
        self.internal_count() > 0
    }

    /// Ids of functions other than `id` that share its arity (point mutation's choices).
    pub(crate) fn same_arity_alternatives(&self, id: usize) -> Vec<usize> {
        let arity = self.functions[id].arity;
        (0..self.functions.len())
            .filter(|&i| i != id && self.functions[i].arity == arity)
            .collect()
    }
}
