//! XML genomes, in the spirit of XGP: one element per node, checked against
//! the primitive set on reading.
//!
//! # Format
//!
//! ```xml
//! <?xml version="1.0" encoding="UTF-8"?>
//! <genome xmlns="urn:snakeswarm:gp:genome:1" trees="2">
//!   <tree name="state0">
//!     <add>
//!       <var name="lowestPH"/>
//!       <const type="float">0.25</const>
//!     </add>
//!   </tree>
//!   <tree name="state1">
//!     <random/>
//!   </tree>
//! </genome>
//! ```
//!
//! * `<genome>` is the root; `xmlns` and `trees` are optional on reading but
//!   must be right when present.
//! * One `<tree name="…">` per tree, in configuration order, holding exactly
//!   one node element.
//! * A function is an element named after it, its children in order
//!   (`<move/>` for an arity-0 function).
//! * A variable is `<var name="…"/>`, the random terminal `<random/>`.
//! * A constant is `<const type="ERC name">value</const>`; reals are written
//!   with Rust's shortest round-trip formatting, so reading gives back the
//!   very same `f64`; integers are written as whole numbers.
//!
//! The reader parses with roxmltree, which refuses a DOCTYPE, and then checks
//! the document against this format and the primitive set. Its recursion is
//! bounded by the depth limit, not by the document, and it never panics on
//! input: every problem comes back as an [`XmlError`] with the 1-based line
//! it was found on. The writer is plain string building, which keeps the
//! format's indentation and constants exactly as documented here.

use std::fmt::Write as _;

use thiserror::Error;

use crate::primitives::{ErcKind, PrimitiveSet};
use crate::tree::{Genome, Limits, Node, Tree};

/// The namespace written on `<genome>`.
pub const NAMESPACE: &str = "urn:snakeswarm:gp:genome:1";

/// What is wrong with an XML genome.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum XmlErrorKind {
    /// Not well-formed XML (or a construct this reader does not accept).
    #[error("malformed XML: {0}")]
    Syntax(String),
    /// An element that is neither part of the format nor a function of the set.
    #[error("unknown element <{0}>")]
    UnknownElement(String),
    /// A `<var>` naming no variable of the set.
    #[error("unknown variable `{0}`")]
    UnknownVariable(String),
    /// A `<const>` whose `type` is no constant kind of the set.
    #[error("unknown constant type `{0}`")]
    UnknownConstantType(String),
    /// A function with the wrong number of children.
    #[error("<{name}> takes {expected} children, found {found}")]
    WrongArity {
        /// Element name.
        name: String,
        /// Its arity.
        expected: usize,
        /// Children present.
        found: usize,
    },
    /// A constant whose text is not a finite number of its kind.
    #[error("`{0}` is not a valid constant value")]
    BadConstant(String),
    /// A constant outside its kind's range.
    #[error("constant {value} is outside [{min}, {max}]")]
    ConstantOutOfRange {
        /// The value read.
        value: f64,
        /// Range minimum.
        min: f64,
        /// Range maximum.
        max: f64,
    },
    /// A tree deeper than the depth limit.
    #[error("tree deeper than the limit of {0}")]
    TooDeep(usize),
    /// A tree with more nodes than the node limit.
    #[error("tree has more than the limit of {0} nodes")]
    TooManyNodes(usize),
    /// A required attribute is absent.
    #[error("<{element}> needs attribute `{attribute}`")]
    MissingAttribute {
        /// Element name.
        element: String,
        /// Attribute name.
        attribute: String,
    },
    /// An attribute the format does not define.
    #[error("<{element}> has unexpected attribute `{attribute}`")]
    UnexpectedAttribute {
        /// Element name.
        element: String,
        /// Attribute name.
        attribute: String,
    },
    /// Non-blank text where only elements may appear.
    #[error("unexpected text `{0}`")]
    UnexpectedText(String),
    /// Tree names or count differ from what was expected.
    #[error("{0}")]
    TreeMismatch(String),
    /// The `xmlns` on `<genome>` is not ours.
    #[error("unknown namespace `{0}`")]
    Namespace(String),
}

/// An error reading an XML genome, with the line where it was found.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("line {line}: {kind}")]
pub struct XmlError {
    /// 1-based line number.
    pub line: usize,
    /// What went wrong.
    pub kind: XmlErrorKind,
}

fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Formats a constant so that parsing it gives back the same `f64`.
fn format_value(kind: ErcKind, v: f64) -> String {
    match kind {
        ErcKind::Int if v.fract() == 0.0 && v.abs() < 9.0e15 => format!("{}", v as i64),
        // `{:?}` is Rust's shortest representation that round-trips exactly.
        _ => format!("{v:?}"),
    }
}

/// Writes `genome` as an indented XML document. Trees beyond `tree_names`
/// are named `tree<i>`.
pub fn write_genome(genome: &Genome, primitives: &PrimitiveSet, tree_names: &[String]) -> String {
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<genome xmlns=\"{NAMESPACE}\" trees=\"{}\">",
        genome.trees.len()
    );
    for (t, tree) in genome.trees.iter().enumerate() {
        let name = tree_names
            .get(t)
            .cloned()
            .unwrap_or_else(|| format!("tree{t}"));
        let _ = writeln!(out, "  <tree name=\"{}\">", escape(&name));
        write_tree(&mut out, tree, primitives, 2);
        out.push_str("  </tree>\n");
    }
    out.push_str("</genome>\n");
    out
}

fn write_tree(out: &mut String, tree: &Tree, primitives: &PrimitiveSet, base: usize) {
    // Open functions and how many of their children are still to come.
    let mut open: Vec<(&str, usize)> = Vec::new();
    let indent = |out: &mut String, level: usize| {
        for _ in 0..level {
            out.push_str("  ");
        }
    };
    for node in tree.nodes() {
        indent(out, base + open.len());
        match *node {
            Node::Func { id, arity } => {
                let name = primitives
                    .functions()
                    .get(id as usize)
                    .map_or("unknown-function", |f| f.name.as_str());
                if arity == 0 {
                    let _ = writeln!(out, "<{name}/>");
                } else {
                    let _ = writeln!(out, "<{name}>");
                    open.push((name, arity as usize));
                    continue;
                }
            }
            Node::Var(i) => {
                let name = primitives
                    .variables()
                    .get(i as usize)
                    .map_or("unknown-variable", String::as_str);
                let _ = writeln!(out, "<var name=\"{}\"/>", escape(name));
            }
            Node::Const { erc, value } => {
                let (name, kind) = primitives
                    .ercs()
                    .get(erc as usize)
                    .map_or(("unknown-constant", ErcKind::Float), |e| {
                        (e.name.as_str(), e.kind)
                    });
                let _ = writeln!(
                    out,
                    "<const type=\"{}\">{}</const>",
                    escape(name),
                    format_value(kind, value)
                );
            }
            Node::Random => out.push_str("<random/>\n"),
        }
        // A leaf completes its parent's child; close every function it finishes.
        while let Some(top) = open.last_mut() {
            top.1 -= 1;
            if top.1 > 0 {
                break;
            }
            let name = top.0;
            open.pop();
            indent(out, base + open.len());
            let _ = writeln!(out, "</{name}>");
        }
    }
}

// ---------------------------------------------------------------------------
// Reading

fn err(line: usize, kind: XmlErrorKind) -> XmlError {
    XmlError { line, kind }
}

fn syntax(line: usize, msg: impl Into<String>) -> XmlError {
    err(line, XmlErrorKind::Syntax(msg.into()))
}

/// Most XML nodes (elements, text, comments) a genome document may hold: far
/// above any genome within the limits, low enough that a huge document is
/// refused before it fills memory.
const DOCUMENT_NODES_LIMIT: u32 = 1 << 20;

/// A parsed document and what the reader needs of it: lines, and the limits.
struct Reader<'a, 'input> {
    doc: &'a roxmltree::Document<'input>,
    primitives: &'a PrimitiveSet,
    limits: &'a Limits,
    namespace: Option<&'a str>,
}

impl<'a, 'input> Reader<'a, 'input> {
    /// The 1-based line where `node` starts.
    fn line(&self, node: roxmltree::Node<'_, '_>) -> usize {
        self.doc.text_pos_at(node.range().start).row as usize
    }

    /// `node`'s element children; text between them must be blank, and
    /// comments and processing instructions are skipped.
    fn elements(
        &self,
        node: roxmltree::Node<'a, 'input>,
    ) -> Result<Vec<roxmltree::Node<'a, 'input>>, XmlError> {
        let mut out = Vec::new();
        for child in node.children() {
            if child.is_element() {
                out.push(self.in_namespace(child)?);
            } else if let Some(text) = child.text().filter(|_| child.is_text()) {
                let t = text.trim();
                if !t.is_empty() {
                    let shown: String = t.chars().take(40).collect();
                    return Err(err(self.line(child), XmlErrorKind::UnexpectedText(shown)));
                }
            }
        }
        Ok(out)
    }

    /// `node`, an element, once its namespace is checked to be the genome's.
    fn in_namespace(
        &self,
        node: roxmltree::Node<'a, 'input>,
    ) -> Result<roxmltree::Node<'a, 'input>, XmlError> {
        match node.tag_name().namespace() {
            ns if ns == self.namespace => Ok(node),
            ns => Err(err(
                self.line(node),
                XmlErrorKind::Namespace(ns.unwrap_or("").to_string()),
            )),
        }
    }

    /// Checks that `node` has only `allowed` attributes.
    fn allow_attributes(
        &self,
        node: roxmltree::Node<'_, '_>,
        allowed: &[&str],
    ) -> Result<(), XmlError> {
        match node.attributes().find(|a| !allowed.contains(&a.name())) {
            None => Ok(()),
            Some(a) => Err(err(
                self.line(node),
                XmlErrorKind::UnexpectedAttribute {
                    element: node.tag_name().name().to_string(),
                    attribute: a.name().to_string(),
                },
            )),
        }
    }

    /// The value of `node`'s attribute `name`, which it must have, and no other.
    fn only_attribute(
        &self,
        node: roxmltree::Node<'_, '_>,
        name: &str,
    ) -> Result<String, XmlError> {
        self.allow_attributes(node, &[name])?;
        node.attribute(name).map(str::to_string).ok_or_else(|| {
            err(
                self.line(node),
                XmlErrorKind::MissingAttribute {
                    element: node.tag_name().name().to_string(),
                    attribute: name.to_string(),
                },
            )
        })
    }

    /// Checks that a terminal has no element children (and, unless it is a
    /// constant, whose text is its value, no text).
    fn terminal(&self, el: roxmltree::Node<'_, '_>, text_allowed: bool) -> Result<(), XmlError> {
        if let Some(first) = el.children().find(|c| c.is_element()) {
            return Err(err(
                self.line(first),
                XmlErrorKind::WrongArity {
                    name: el.tag_name().name().to_string(),
                    expected: 0,
                    found: el.children().filter(|c| c.is_element()).count(),
                },
            ));
        }
        if !text_allowed {
            self.elements(el)?;
        }
        Ok(())
    }

    /// Reads the node element `el` at `depth`, and then its children, into
    /// `nodes` in prefix order. Recursion is bounded by the depth limit.
    fn node(
        &self,
        el: roxmltree::Node<'a, 'input>,
        depth: usize,
        nodes: &mut Vec<Node>,
    ) -> Result<(), XmlError> {
        let line = self.line(el);
        if depth > self.limits.max_depth {
            return Err(err(line, XmlErrorKind::TooDeep(self.limits.max_depth)));
        }
        if nodes.len() >= self.limits.max_nodes {
            return Err(err(line, XmlErrorKind::TooManyNodes(self.limits.max_nodes)));
        }
        let name = el.tag_name().name();
        let p = self.primitives;
        let node = match name {
            "var" => {
                let v = self.only_attribute(el, "name")?;
                let i = p
                    .variable_index(&v)
                    .ok_or_else(|| err(line, XmlErrorKind::UnknownVariable(v.clone())))?;
                self.terminal(el, false)?;
                Node::Var(i as u16)
            }
            "const" => {
                let t = self.only_attribute(el, "type")?;
                let e = p
                    .erc_index(&t)
                    .ok_or_else(|| err(line, XmlErrorKind::UnknownConstantType(t.clone())))?;
                self.terminal(el, true)?;
                let text: String = el
                    .children()
                    .filter(|c| c.is_text())
                    .filter_map(|c| c.text())
                    .collect();
                let value = parse_constant(&text, &p.ercs()[e], line)?;
                Node::Const {
                    erc: e as u16,
                    value,
                }
            }
            "random" if p.has_random_terminal() => {
                self.allow_attributes(el, &[])?;
                self.terminal(el, false)?;
                Node::Random
            }
            other => {
                let id = p
                    .function_index(other)
                    .ok_or_else(|| err(line, XmlErrorKind::UnknownElement(other.to_string())))?;
                self.allow_attributes(el, &[])?;
                let arity = p.functions()[id].arity;
                nodes.push(Node::Func {
                    id: id as u16,
                    arity,
                });
                let children = self.elements(el)?;
                for child in &children {
                    self.node(*child, depth + 1, nodes)?;
                }
                if children.len() != arity as usize {
                    return Err(err(
                        line,
                        XmlErrorKind::WrongArity {
                            name: other.to_string(),
                            expected: arity as usize,
                            found: children.len(),
                        },
                    ));
                }
                return Ok(());
            }
        };
        nodes.push(node);
        Ok(())
    }
}

fn parse_constant(text: &str, erc: &crate::primitives::Erc, line: usize) -> Result<f64, XmlError> {
    let t = text.trim();
    let value = match erc.kind {
        ErcKind::Int => t
            .parse::<i64>()
            .map(|v| v as f64)
            .or_else(|_| t.parse::<f64>())
            .map_err(|_| err(line, XmlErrorKind::BadConstant(t.to_string())))?,
        ErcKind::Float => t
            .parse::<f64>()
            .map_err(|_| err(line, XmlErrorKind::BadConstant(t.to_string())))?,
    };
    if !value.is_finite() || (erc.kind == ErcKind::Int && value.fract() != 0.0) {
        return Err(err(line, XmlErrorKind::BadConstant(t.to_string())));
    }
    if value < erc.min || value > erc.max {
        return Err(err(
            line,
            XmlErrorKind::ConstantOutOfRange {
                value,
                min: erc.min,
                max: erc.max,
            },
        ));
    }
    Ok(value)
}

/// Reads a genome and checks it against the primitive set and limits, and
/// that its trees are exactly `tree_names`, in order.
pub fn read_genome(
    xml: &str,
    primitives: &PrimitiveSet,
    tree_names: &[String],
    limits: &Limits,
) -> Result<Genome, XmlError> {
    let (names, lines, genome) = read_genome_named(xml, primitives, limits)?;
    if names.len() != tree_names.len() {
        return Err(err(
            lines.first().copied().unwrap_or(1),
            XmlErrorKind::TreeMismatch(format!(
                "expected {} trees, found {}",
                tree_names.len(),
                names.len()
            )),
        ));
    }
    for ((got, want), line) in names.iter().zip(tree_names).zip(&lines) {
        if got != want {
            return Err(err(
                *line,
                XmlErrorKind::TreeMismatch(format!("expected tree `{want}`, found `{got}`")),
            ));
        }
    }
    Ok(genome)
}

/// Reads a genome without checking tree names; returns the names found, the
/// line of each `<tree>`, and the genome.
#[allow(clippy::type_complexity)]
pub fn read_genome_named(
    xml: &str,
    primitives: &PrimitiveSet,
    limits: &Limits,
) -> Result<(Vec<String>, Vec<usize>, Genome), XmlError> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: DOCUMENT_NODES_LIMIT,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(xml, options).map_err(|e| {
        // roxmltree places these at the start; the line is where they show.
        let line_of = |at: usize| 1 + xml[..at].matches('\n').count();
        match e {
            roxmltree::Error::UnclosedRootNode | roxmltree::Error::UnexpectedEndOfStream => syntax(
                line_of(xml.len()),
                "the document ends inside an element that is never closed",
            ),
            roxmltree::Error::NoRootNode => syntax(line_of(xml.len()), "no <genome> element"),
            roxmltree::Error::DtdDetected => syntax(
                line_of(xml.find("<!DOCTYPE").unwrap_or(0)),
                "a DOCTYPE is not allowed in a genome",
            ),
            e => syntax(e.pos().row as usize, e.to_string()),
        }
    })?;
    let root = doc.root_element();
    let reader = Reader {
        doc: &doc,
        primitives,
        limits,
        namespace: root.tag_name().namespace(),
    };
    let root_line = reader.line(root);
    if root.tag_name().name() != "genome" {
        return Err(err(
            root_line,
            XmlErrorKind::UnknownElement(root.tag_name().name().to_string()),
        ));
    }
    if let Some(ns) = reader.namespace
        && ns != NAMESPACE
    {
        return Err(err(root_line, XmlErrorKind::Namespace(ns.to_string())));
    }
    // Namespace declarations are not attributes to roxmltree, so `xmlns` needs no allowing.
    reader.allow_attributes(root, &["trees"])?;
    let declared_trees = match root.attribute("trees") {
        None => None,
        Some(v) => Some(v.trim().parse::<usize>().map_err(|_| {
            err(
                root_line,
                XmlErrorKind::Syntax(format!("`trees` must be a count, found `{v}`")),
            )
        })?),
    };
    let tree_elements = reader.elements(root)?;
    if tree_elements.is_empty() {
        return Err(err(
            root_line,
            XmlErrorKind::TreeMismatch("genome has no trees".into()),
        ));
    }
    let mut names = Vec::new();
    let mut lines = Vec::new();
    let mut trees = Vec::new();
    for el in tree_elements {
        let line = reader.line(el);
        if el.tag_name().name() != "tree" {
            return Err(err(
                line,
                XmlErrorKind::UnknownElement(el.tag_name().name().to_string()),
            ));
        }
        let tree_name = reader.only_attribute(el, "name")?;
        let root_nodes = reader.elements(el)?;
        let root_node = match root_nodes.as_slice() {
            [] => {
                return Err(err(
                    line,
                    XmlErrorKind::TreeMismatch(format!("tree `{tree_name}` is empty")),
                ));
            }
            [one] => *one,
            [_, second, ..] => {
                return Err(err(
                    reader.line(*second),
                    XmlErrorKind::TreeMismatch("a <tree> holds exactly one root node".into()),
                ));
            }
        };
        let mut nodes = Vec::new();
        reader.node(root_node, 0, &mut nodes)?;
        let tree = Tree::from_nodes(nodes).map_err(|e| syntax(line, e.to_string()))?;
        names.push(tree_name);
        lines.push(line);
        trees.push(tree);
    }
    if let Some(n) = declared_trees
        && n != trees.len()
    {
        return Err(err(
            root_line,
            XmlErrorKind::TreeMismatch(format!("trees=\"{n}\" but {} trees found", trees.len())),
        ));
    }
    Ok((names, lines, Genome::new(trees)))
}
