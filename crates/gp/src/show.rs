//! Trees as formulas a person can read: infix arithmetic, constants folded.
//!
//! Evolved trees are full of dead weight (`x * 0`, `3 - 3`, `(2 + 5) / 7`).
//! [`infix`] prints a tree of the arithmetic set as one formula, folding every
//! subtree that reads no input into its value and dropping the identities that
//! hold for every finite input under protected division (`x + 0`, `x * 1`,
//! `x / 1`, `x - x`, `x / x`, `x * 0`, `x / 0`). Functions outside the
//! arithmetic set print as calls, `name(a, b)`. The printed formula is for
//! reading; the tree is what runs.

use crate::eval::{finite, protected_div};
use crate::primitives::PrimitiveSet;
use crate::tree::{Node, Tree, subtree_end};

/// A subtree on its way to text: a known value, or a formula and how tightly it binds.
enum Expr {
    Num(f64),
    Text {
        text: String,
        binding: u8,
        quotient: bool,
    },
}

/// Binding strengths: sums bind loosest, then products, then atoms.
const SUM: u8 = 1;
const PRODUCT: u8 = 2;
const ATOM: u8 = 3;

impl Expr {
    fn text(&self) -> String {
        match self {
            Expr::Num(v) => number(*v),
            Expr::Text { text, .. } => text.clone(),
        }
    }

    fn binding(&self) -> u8 {
        match self {
            // A negative number reads as a unary minus: bracket it as an operand.
            Expr::Num(v) if *v < 0.0 => 0,
            Expr::Num(_) => ATOM,
            Expr::Text { binding, .. } => *binding,
        }
    }

    /// The text, bracketed when it binds looser than `at_least`.
    fn operand(&self, at_least: u8) -> String {
        if self.binding() < at_least {
            format!("({})", self.text())
        } else {
            self.text()
        }
    }

    /// A product or quotient with a division at its top level.
    fn is_quotient(&self) -> bool {
        matches!(self, Expr::Text { quotient: true, .. })
    }

    fn is(&self, value: f64) -> bool {
        matches!(self, Expr::Num(v) if *v == value)
    }
}

/// A constant as short as it can be while still saying what it is.
fn number(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0');
        // Too small for four decimals ("0.", "-0."): scientific notation.
        if s.ends_with('.') {
            format!("{v:.3e}")
        } else {
            s.to_owned()
        }
    }
}

/// Prints `tree` as one infix formula, simplified (see the module's doc).
pub fn infix(tree: &Tree, primitives: &PrimitiveSet) -> String {
    expr(tree.nodes(), 0, primitives).text()
}

fn expr(nodes: &[Node], at: usize, set: &PrimitiveSet) -> Expr {
    match nodes[at] {
        Node::Var(i) => Expr::Text {
            text: set.variables()[i as usize].clone(),
            binding: ATOM,
            quotient: false,
        },
        Node::Random => Expr::Text {
            text: "random".into(),
            binding: ATOM,
            quotient: false,
        },
        Node::Const { value, .. } => Expr::Num(value),
        Node::Func { id, arity } => {
            let mut args = Vec::with_capacity(arity as usize);
            let mut child = at + 1;
            for _ in 0..arity {
                args.push(expr(nodes, child, set));
                child = subtree_end(nodes, child);
            }
            let name = set.functions()[id as usize].name.as_str();
            match (name, <[Expr; 2]>::try_from(args)) {
                ("add" | "sub" | "mul" | "div", Ok([a, b])) => arithmetic(name, a, b),
                (_, Ok(args)) => call(name, &args),
                (_, Err(args)) => call(name, &args),
            }
        }
    }
}

fn call(name: &str, args: &[Expr]) -> Expr {
    let args: Vec<String> = args.iter().map(Expr::text).collect();
    Expr::Text {
        text: format!("{name}({})", args.join(", ")),
        binding: ATOM,
        quotient: false,
    }
}

fn arithmetic(op: &str, a: Expr, b: Expr) -> Expr {
    if let (Expr::Num(x), Expr::Num(y)) = (&a, &b) {
        let (x, y) = (*x, *y);
        return Expr::Num(finite(match op {
            "add" => x + y,
            "sub" => x - y,
            "mul" => x * y,
            _ => protected_div(x, y),
        }));
    }
    let same = a.text() == b.text();
    match op {
        "add" if a.is(0.0) => return b,
        "add" | "sub" if b.is(0.0) => return a,
        "sub" if same => return Expr::Num(0.0),
        "mul" if a.is(0.0) || b.is(0.0) => return Expr::Num(0.0),
        "mul" if a.is(1.0) => return b,
        "mul" | "div" if b.is(1.0) => return a,
        "div" if same => return Expr::Num(1.0),
        "div" if matches!(b, Expr::Num(y) if y.abs() < crate::eval::DIV_EPSILON) => {
            return Expr::Num(1.0);
        }
        _ => {}
    }
    let (symbol, binding) = match op {
        "add" => ("+", SUM),
        "sub" => ("-", SUM),
        "mul" => ("*", PRODUCT),
        _ => ("/", PRODUCT),
    };
    // The right operand of `-` and `/` needs brackets at equal binding too, and
    // so does a product with a division in it right of `*`: protected division
    // makes `a * (b / c)` and `a * b / c` differ where `c` is near 0.
    let right = if matches!(op, "sub" | "div") || (op == "mul" && b.is_quotient()) {
        binding + 1
    } else {
        binding
    };
    Expr::Text {
        text: format!("{} {symbol} {}", a.operand(binding), b.operand(right)),
        binding,
        quotient: op == "div" || (op == "mul" && (a.is_quotient() || b.is_quotient())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Program;
    use crate::primitives::Erc;

    fn set() -> PrimitiveSet {
        PrimitiveSet::arithmetic(&["x", "y"], Erc::paper_defaults(), true).unwrap()
    }

    fn f(name: &str) -> Node {
        let id = ["add", "sub", "mul", "div"]
            .iter()
            .position(|n| *n == name)
            .unwrap() as u16;
        Node::Func { id, arity: 2 }
    }

    fn c(value: f64) -> Node {
        Node::Const { erc: 0, value }
    }

    fn show(nodes: Vec<Node>) -> String {
        infix(&Tree::from_nodes(nodes).unwrap(), &set())
    }

    #[test]
    fn brackets_follow_precedence_and_the_order_of_minus_and_divide() {
        let (x, y) = (Node::Var(0), Node::Var(1));
        assert_eq!(
            show(vec![f("mul"), f("add"), x, y, f("sub"), x, y]),
            "(x + y) * (x - y)"
        );
        assert_eq!(show(vec![f("sub"), x, f("sub"), y, x]), "x - (y - x)");
        assert_eq!(show(vec![f("add"), f("sub"), x, y, x]), "x - y + x");
        assert_eq!(show(vec![f("div"), x, f("mul"), y, x]), "x / (y * x)");
        assert_eq!(show(vec![f("mul"), x, f("div"), y, x]), "x * (y / x)");
        assert_eq!(show(vec![f("mul"), f("div"), y, x, x]), "y / x * x");
        assert_eq!(
            show(vec![f("mul"), x, f("mul"), f("div"), y, x, x]),
            "x * (y / x * x)"
        );
        assert_eq!(show(vec![f("mul"), x, f("mul"), y, x]), "x * y * x");
        assert_eq!(show(vec![f("mul"), x, c(-2.0)]), "x * (-2)");
        assert_eq!(show(vec![f("add"), Node::Random, c(0.25)]), "random + 0.25");
    }

    #[test]
    fn dead_weight_folds_away_and_the_formula_still_computes_the_tree() {
        let (x, y) = (Node::Var(0), Node::Var(1));
        // (x * (3 - 3)) + ((2 + 6) / 4) * (y / y) + x / 0  ==  2 + 1
        let nodes = vec![
            f("add"),
            f("add"),
            f("mul"),
            x,
            f("sub"),
            c(3.0),
            c(3.0),
            f("mul"),
            f("div"),
            f("add"),
            c(2.0),
            c(6.0),
            c(4.0),
            f("div"),
            y,
            y,
            f("div"),
            x,
            c(0.0),
        ];
        assert_eq!(show(nodes.clone()), "3");
        let tree = Tree::from_nodes(nodes).unwrap();
        let p = Program::compile(&tree, &set()).unwrap();
        for (x, y) in [(0.0, 0.0), (5.0, 7.0), (-3.5, 1e-12)] {
            assert_eq!(p.eval(&[x, y, 0.5]), 3.0, "x={x}, y={y}");
        }
    }
}
