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
//! The reader is a small, strict parser of this subset of XML (declaration,
//! comments, elements, attributes, text, the five predefined entities and
//! character references); DOCTYPE and CDATA are refused. It never recurses
//! on document depth and never panics on input: every problem comes back as
//! an [`XmlError`] with the 1-based line it was found on.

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

enum Event {
    Start {
        name: String,
        attrs: Vec<(String, String)>,
        empty: bool,
        line: usize,
    },
    End {
        name: String,
        line: usize,
    },
    Text {
        text: String,
        line: usize,
    },
}

struct Lexer<'a> {
    src: &'a str,
    pos: usize,
    line: usize,
}

fn err(line: usize, kind: XmlErrorKind) -> XmlError {
    XmlError { line, kind }
}

fn syntax(line: usize, msg: impl Into<String>) -> XmlError {
    err(line, XmlErrorKind::Syntax(msg.into()))
}

impl<'a> Lexer<'a> {
    fn new(src: &'a str) -> Self {
        let src = src.strip_prefix('\u{feff}').unwrap_or(src);
        Self {
            src,
            pos: 0,
            line: 1,
        }
    }

    fn bytes(&self) -> &'a [u8] {
        self.src.as_bytes()
    }

    fn peek(&self) -> Option<u8> {
        self.bytes().get(self.pos).copied()
    }

    fn starts_with(&self, s: &str) -> bool {
        self.src[self.pos..].starts_with(s)
    }

    fn advance(&mut self, n: usize) {
        let end = (self.pos + n).min(self.src.len());
        self.line += self.bytes()[self.pos..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.pos = end;
    }

    fn skip_ws(&mut self) {
        while let Some(b) = self.peek() {
            if b.is_ascii_whitespace() {
                self.advance(1);
            } else {
                break;
            }
        }
    }

    /// Skips past `terminator`, or fails with `what` if the input ends first.
    fn skip_past(&mut self, terminator: &str, what: &str) -> Result<(), XmlError> {
        match self.src[self.pos..].find(terminator) {
            Some(i) => {
                self.advance(i + terminator.len());
                Ok(())
            }
            None => Err(syntax(self.line, format!("unterminated {what}"))),
        }
    }

    fn name(&mut self) -> Result<String, XmlError> {
        let start = self.pos;
        while let Some(b) = self.peek() {
            if b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.' | b':') || b >= 0x80 {
                self.advance(1);
            } else {
                break;
            }
        }
        if start == self.pos {
            return Err(syntax(self.line, "expected a name"));
        }
        Ok(self.src[start..self.pos].to_string())
    }

    fn next(&mut self) -> Result<Option<Event>, XmlError> {
        loop {
            let Some(b) = self.peek() else {
                return Ok(None);
            };
            if b != b'<' {
                let line = self.line;
                let start = self.pos;
                let end = self.src[start..]
                    .find('<')
                    .map_or(self.src.len(), |i| start + i);
                let raw = &self.src[start..end];
                let text = unescape(raw, line)?;
                self.advance(end - start);
                return Ok(Some(Event::Text { text, line }));
            }
            if self.starts_with("<?") {
                self.skip_past("?>", "processing instruction")?;
                continue;
            }
            if self.starts_with("<!--") {
                self.skip_past("-->", "comment")?;
                continue;
            }
            if self.starts_with("<!") {
                return Err(syntax(self.line, "DOCTYPE and CDATA are not supported"));
            }
            let line = self.line;
            if self.starts_with("</") {
                self.advance(2);
                let name = self.name()?;
                self.skip_ws();
                if self.peek() != Some(b'>') {
                    return Err(syntax(self.line, format!("expected `>` to close </{name}")));
                }
                self.advance(1);
                return Ok(Some(Event::End { name, line }));
            }
            self.advance(1);
            let name = self.name()?;
            let mut attrs: Vec<(String, String)> = Vec::new();
            loop {
                let had_ws = self.peek().is_some_and(|b| b.is_ascii_whitespace());
                self.skip_ws();
                match self.peek() {
                    None => return Err(syntax(self.line, format!("unterminated <{name}>"))),
                    Some(b'>') => {
                        self.advance(1);
                        return Ok(Some(Event::Start {
                            name,
                            attrs,
                            empty: false,
                            line,
                        }));
                    }
                    Some(b'/') => {
                        self.advance(1);
                        if self.peek() != Some(b'>') {
                            return Err(syntax(self.line, "expected `>` after `/`"));
                        }
                        self.advance(1);
                        return Ok(Some(Event::Start {
                            name,
                            attrs,
                            empty: true,
                            line,
                        }));
                    }
                    Some(_) => {
                        if !had_ws {
                            return Err(syntax(self.line, "expected whitespace before attribute"));
                        }
                        let attr = self.name()?;
                        self.skip_ws();
                        if self.peek() != Some(b'=') {
                            return Err(syntax(self.line, format!("expected `=` after `{attr}`")));
                        }
                        self.advance(1);
                        self.skip_ws();
                        let quote = match self.peek() {
                            Some(q @ (b'"' | b'\'')) => q,
                            _ => {
                                return Err(syntax(self.line, "expected a quoted attribute value"));
                            }
                        };
                        self.advance(1);
                        let start = self.pos;
                        let Some(len) = self.src[start..].find(quote as char) else {
                            return Err(syntax(self.line, "unterminated attribute value"));
                        };
                        let raw = &self.src[start..start + len];
                        if raw.contains('<') {
                            return Err(syntax(self.line, "`<` inside an attribute value"));
                        }
                        let value = unescape(raw, self.line)?;
                        self.advance(len + 1);
                        if attrs.iter().any(|(a, _)| *a == attr) {
                            return Err(syntax(line, format!("duplicate attribute `{attr}`")));
                        }
                        attrs.push((attr, value));
                    }
                }
            }
        }
    }
}

fn unescape(raw: &str, line: usize) -> Result<String, XmlError> {
    if !raw.contains('&') {
        return Ok(raw.to_string());
    }
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        rest = &rest[i + 1..];
        let Some(j) = rest.find(';') else {
            return Err(syntax(line, "unterminated entity reference"));
        };
        let entity = &rest[..j];
        let c = match entity {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "apos" => '\'',
            _ => {
                let code = if let Some(hex) = entity.strip_prefix("#x") {
                    u32::from_str_radix(hex, 16).ok()
                } else if let Some(dec) = entity.strip_prefix('#') {
                    dec.parse::<u32>().ok()
                } else {
                    None
                };
                code.and_then(char::from_u32)
                    .ok_or_else(|| syntax(line, format!("unknown entity `&{entity};`")))?
            }
        };
        out.push(c);
        rest = &rest[j + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// What an open node element will become.
enum Pending {
    Func { arity: u8 },
    Var,
    Const { erc: u16 },
    Random,
}

struct Frame {
    name: String,
    line: usize,
    /// Index of this element's node in the tree's prefix array.
    slot: usize,
    kind: Pending,
    children: usize,
    text: String,
}

fn take_attrs(
    element: &str,
    attrs: Vec<(String, String)>,
    allowed: &[&str],
    line: usize,
) -> Result<Vec<(String, String)>, XmlError> {
    for (a, _) in &attrs {
        if !allowed.contains(&a.as_str()) {
            return Err(err(
                line,
                XmlErrorKind::UnexpectedAttribute {
                    element: element.to_string(),
                    attribute: a.clone(),
                },
            ));
        }
    }
    Ok(attrs)
}

fn required(
    element: &str,
    attrs: &[(String, String)],
    attribute: &str,
    line: usize,
) -> Result<String, XmlError> {
    attrs
        .iter()
        .find(|(a, _)| a == attribute)
        .map(|(_, v)| v.clone())
        .ok_or_else(|| {
            err(
                line,
                XmlErrorKind::MissingAttribute {
                    element: element.to_string(),
                    attribute: attribute.to_string(),
                },
            )
        })
}

fn blank_or_err(text: &str, line: usize) -> Result<(), XmlError> {
    let t = text.trim();
    if t.is_empty() {
        Ok(())
    } else {
        let shown: String = t.chars().take(40).collect();
        Err(err(line, XmlErrorKind::UnexpectedText(shown)))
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
    let mut lx = Lexer::new(xml);
    // Prologue: blanks and comments up to the root.
    let (root_attrs, root_line) = loop {
        match lx.next()? {
            None => return Err(syntax(lx.line, "no <genome> element")),
            Some(Event::Text { text, line }) => blank_or_err(&text, line)?,
            Some(Event::End { name, line }) => {
                return Err(syntax(line, format!("unexpected </{name}>")));
            }
            Some(Event::Start {
                name,
                attrs,
                empty,
                line,
            }) => {
                if name != "genome" {
                    return Err(err(line, XmlErrorKind::UnknownElement(name)));
                }
                let attrs = take_attrs("genome", attrs, &["xmlns", "trees"], line)?;
                if empty {
                    return Err(err(
                        line,
                        XmlErrorKind::TreeMismatch("genome has no trees".into()),
                    ));
                }
                break (attrs, line);
            }
        }
    };
    if let Some((_, ns)) = root_attrs.iter().find(|(a, _)| a == "xmlns")
        && ns != NAMESPACE
    {
        return Err(err(root_line, XmlErrorKind::Namespace(ns.clone())));
    }
    let declared_trees = match root_attrs.iter().find(|(a, _)| a == "trees") {
        None => None,
        Some((_, v)) => Some(v.trim().parse::<usize>().map_err(|_| {
            err(
                root_line,
                XmlErrorKind::Syntax(format!("`trees` must be a count, found `{v}`")),
            )
        })?),
    };

    let mut names = Vec::new();
    let mut lines = Vec::new();
    let mut trees = Vec::new();
    // Body of <genome>: <tree> elements.
    loop {
        match lx.next()? {
            None => return Err(syntax(lx.line, "document ends inside <genome>")),
            Some(Event::Text { text, line }) => blank_or_err(&text, line)?,
            Some(Event::End { name, line }) => {
                if name != "genome" {
                    return Err(syntax(
                        line,
                        format!("mismatched </{name}>, expected </genome>"),
                    ));
                }
                break;
            }
            Some(Event::Start {
                name,
                attrs,
                empty,
                line,
            }) => {
                if name != "tree" {
                    return Err(err(line, XmlErrorKind::UnknownElement(name)));
                }
                let attrs = take_attrs("tree", attrs, &["name"], line)?;
                let tree_name = required("tree", &attrs, "name", line)?;
                if empty {
                    return Err(err(
                        line,
                        XmlErrorKind::TreeMismatch(format!("tree `{tree_name}` is empty")),
                    ));
                }
                let tree = read_tree(&mut lx, primitives, limits, line)?;
                names.push(tree_name);
                lines.push(line);
                trees.push(tree);
            }
        }
    }
    // Epilogue: nothing but blanks and comments.
    while let Some(ev) = lx.next()? {
        match ev {
            Event::Text { text, line } => blank_or_err(&text, line)?,
            Event::Start { name, line, .. } | Event::End { name, line } => {
                return Err(syntax(line, format!("<{name}> after the end of <genome>")));
            }
        }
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

/// Reads the single node element inside a `<tree>` and the closing `</tree>`.
fn read_tree(
    lx: &mut Lexer<'_>,
    primitives: &PrimitiveSet,
    limits: &Limits,
    tree_line: usize,
) -> Result<Tree, XmlError> {
    let mut nodes: Vec<Node> = Vec::new();
    let mut stack: Vec<Frame> = Vec::new();
    let mut roots = 0usize;
    loop {
        let Some(ev) = lx.next()? else {
            return Err(syntax(lx.line, "document ends inside <tree>"));
        };
        match ev {
            Event::Text { text, line } => match stack.last_mut() {
                Some(f) if matches!(f.kind, Pending::Const { .. }) => f.text.push_str(&text),
                _ => blank_or_err(&text, line)?,
            },
            Event::Start {
                name,
                attrs,
                empty,
                line,
            } => {
                if stack.is_empty() {
                    roots += 1;
                    if roots > 1 {
                        return Err(err(
                            line,
                            XmlErrorKind::TreeMismatch(
                                "a <tree> holds exactly one root node".into(),
                            ),
                        ));
                    }
                }
                if let Some(parent) = stack.last_mut() {
                    match parent.kind {
                        Pending::Func { .. } => parent.children += 1,
                        _ => {
                            return Err(err(
                                line,
                                XmlErrorKind::WrongArity {
                                    name: parent.name.clone(),
                                    expected: 0,
                                    found: parent.children + 1,
                                },
                            ));
                        }
                    }
                }
                if stack.len() > limits.max_depth {
                    return Err(err(line, XmlErrorKind::TooDeep(limits.max_depth)));
                }
                if nodes.len() >= limits.max_nodes {
                    return Err(err(line, XmlErrorKind::TooManyNodes(limits.max_nodes)));
                }
                let (kind, node) = match name.as_str() {
                    "var" => {
                        let attrs = take_attrs("var", attrs, &["name"], line)?;
                        let v = required("var", &attrs, "name", line)?;
                        let i = primitives
                            .variable_index(&v)
                            .ok_or_else(|| err(line, XmlErrorKind::UnknownVariable(v.clone())))?;
                        (Pending::Var, Node::Var(i as u16))
                    }
                    "const" => {
                        let attrs = take_attrs("const", attrs, &["type"], line)?;
                        let t = required("const", &attrs, "type", line)?;
                        let e = primitives.erc_index(&t).ok_or_else(|| {
                            err(line, XmlErrorKind::UnknownConstantType(t.clone()))
                        })?;
                        (
                            Pending::Const { erc: e as u16 },
                            Node::Const {
                                erc: e as u16,
                                value: 0.0,
                            },
                        )
                    }
                    "random" if primitives.has_random_terminal() => {
                        take_attrs("random", attrs, &[], line)?;
                        (Pending::Random, Node::Random)
                    }
                    other => {
                        let id = primitives.function_index(other).ok_or_else(|| {
                            err(line, XmlErrorKind::UnknownElement(other.to_string()))
                        })?;
                        take_attrs(other, attrs, &[], line)?;
                        let arity = primitives.functions()[id].arity;
                        (
                            Pending::Func { arity },
                            Node::Func {
                                id: id as u16,
                                arity,
                            },
                        )
                    }
                };
                nodes.push(node);
                let frame = Frame {
                    name,
                    line,
                    slot: nodes.len() - 1,
                    kind,
                    children: 0,
                    text: String::new(),
                };
                if empty {
                    close(frame, &mut nodes, primitives)?;
                } else {
                    stack.push(frame);
                }
            }
            Event::End { name, line } => match stack.pop() {
                Some(frame) => {
                    if frame.name != name {
                        return Err(syntax(
                            line,
                            format!("mismatched </{name}>, expected </{}>", frame.name),
                        ));
                    }
                    close(frame, &mut nodes, primitives)?;
                }
                None => {
                    if name != "tree" {
                        return Err(syntax(
                            line,
                            format!("mismatched </{name}>, expected </tree>"),
                        ));
                    }
                    if roots == 0 {
                        return Err(err(
                            tree_line,
                            XmlErrorKind::TreeMismatch("empty <tree>".into()),
                        ));
                    }
                    return Tree::from_nodes(nodes).map_err(|e| syntax(tree_line, e.to_string()));
                }
            },
        }
    }
}

/// Finishes an element: checks its children and fills in a constant's value.
fn close(frame: Frame, nodes: &mut [Node], primitives: &PrimitiveSet) -> Result<(), XmlError> {
    match frame.kind {
        Pending::Func { arity, .. } => {
            if frame.children != arity as usize {
                return Err(err(
                    frame.line,
                    XmlErrorKind::WrongArity {
                        name: frame.name,
                        expected: arity as usize,
                        found: frame.children,
                    },
                ));
            }
        }
        Pending::Const { erc } => {
            let e = &primitives.ercs()[erc as usize];
            let value = parse_constant(&frame.text, e, frame.line)?;
            nodes[frame.slot] = Node::Const { erc, value };
        }
        Pending::Var | Pending::Random => {}
    }
    Ok(())
}
