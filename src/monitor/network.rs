//! The streaming network shared by the generated monitors and [`super::stream`]:
//! one node per IR node, in post-order, each emitting its value for step t − d
//! (d = the node's length) once sample t is in. Past operators add no delay: a
//! node of `O`, `H` or `S` emits its step with its children's latest.

use crate::ir::{Formula, Kind, Term};

/// What a node computes at each step.
#[derive(Debug, Clone)]
pub enum Op {
    /// A constant (±∞ for true and false).
    Const(f64),
    /// An affine predicate `coeffs · x + constant`.
    Pred {
        /// Coefficients over the states.
        coeffs: Vec<f64>,
        /// Constant term.
        constant: f64,
    },
    /// A predicate whose term is not affine.
    Term(Term),
    /// The negation of a node.
    Not(usize),
    /// min (`is_min`) or max over children, each with its delay-line length.
    Nary {
        /// min for ∧, max for ∨.
        is_min: bool,
        /// (node, delay-line length) per child.
        children: Vec<(usize, usize)>,
    },
    /// min (`G`) or max (`F`) of a child over the window \[t+a, t+b\].
    Window {
        /// min for G, max for F.
        is_min: bool,
        /// The node aggregated.
        child: usize,
        /// Window start.
        a: u32,
        /// Window end.
        b: u32,
    },
    /// `f U[a,b] g`, each operand with its delay-line length.
    Until {
        /// (node, delay) of the left operand.
        f: (usize, usize),
        /// (node, delay) of the right operand.
        g: (usize, usize),
        /// Window start.
        a: u32,
        /// Window end.
        b: u32,
    },
    /// min (`H`) or max (`O`) of a child over the window \[t−b, t−a\], cut at step 0.
    Past {
        /// min for H, max for O.
        is_min: bool,
        /// The node aggregated.
        child: usize,
        /// The window reaches back from `a`…
        a: u32,
        /// … to `b` steps.
        b: u32,
    },
    /// `f S[a,b] g`, each operand with its delay-line length.
    Since {
        /// (node, delay) of the left operand.
        f: (usize, usize),
        /// (node, delay) of the right operand.
        g: (usize, usize),
        /// Window start (steps back).
        a: u32,
        /// Window end (steps back).
        b: u32,
    },
}

/// A node of the network.
#[derive(Debug, Clone)]
pub struct Node {
    /// What it computes.
    pub op: Op,
    /// Its length: the value for step t − delay comes out with sample t.
    pub delay: usize,
}

/// Nodes in post-order (children first); the last is the root.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The nodes, children before parents.
    pub nodes: Vec<Node>,
}

/// The network of `f`.
pub fn plan(f: &Formula) -> Plan {
    fn go(f: &Formula, out: &mut Vec<Node>) -> usize {
        let node = match &f.kind {
            Kind::True => Node { op: Op::Const(f64::INFINITY), delay: 0 },
            Kind::False => Node { op: Op::Const(f64::NEG_INFINITY), delay: 0 },
            Kind::Pred(p) => Node { op: Op::Pred { coeffs: p.coeffs.clone(), constant: p.constant }, delay: 0 },
            Kind::Term(t) => Node { op: Op::Term(t.clone()), delay: 0 },
            Kind::Not(g) => {
                let c = go(g, out);
                Node { op: Op::Not(c), delay: out[c].delay }
            }
            Kind::And(gs) | Kind::Or(gs) => {
                let cs: Vec<usize> = gs.iter().map(|g| go(g, out)).collect();
                let d = cs.iter().map(|c| out[*c].delay).max().unwrap_or(0);
                Node { op: Op::Nary { is_min: matches!(f.kind, Kind::And(_)), children: cs.iter().map(|c| (*c, d - out[*c].delay)).collect() }, delay: d }
            }
            Kind::Always(i, g) | Kind::Eventually(i, g) => {
                let c = go(g, out);
                Node { op: Op::Window { is_min: matches!(f.kind, Kind::Always(..)), child: c, a: i.a, b: i.b }, delay: out[c].delay + i.b as usize }
            }
            Kind::Until(fa, i, gb) => {
                let (cf, cg) = (go(fa, out), go(gb, out));
                let d = out[cf].delay.max(out[cg].delay);
                Node { op: Op::Until { f: (cf, d - out[cf].delay), g: (cg, d - out[cg].delay), a: i.a, b: i.b }, delay: d + i.b as usize }
            }
            Kind::Once(i, g) | Kind::Historically(i, g) => {
                let c = go(g, out);
                Node { op: Op::Past { is_min: matches!(f.kind, Kind::Historically(..)), child: c, a: i.a, b: i.b }, delay: out[c].delay }
            }
            Kind::Since(fa, i, gb) => {
                let (cf, cg) = (go(fa, out), go(gb, out));
                let d = out[cf].delay.max(out[cg].delay);
                Node { op: Op::Since { f: (cf, d - out[cf].delay), g: (cg, d - out[cg].delay), a: i.a, b: i.b }, delay: d }
            }
        };
        out.push(node);
        out.len() - 1
    }
    let mut nodes = Vec::new();
    go(f, &mut nodes);
    Plan { nodes }
}


impl Plan {
    /// Values the streaming network buffers at most: each window's two blocks
    /// (2(b − a + 1) + 1 values), each until's window, and each child's delay line. Two networks
    /// run (robustness and truth), so a monitor holds twice this.
    pub fn buffered_values(&self) -> u64 {
        self.nodes
            .iter()
            .map(|n| match &n.op {
                Op::Const(_) | Op::Pred { .. } | Op::Term(_) | Op::Not(_) => 0,
                Op::Nary { children, .. } => children.iter().map(|(_, d)| *d as u64).sum(),
                Op::Window { a, b, .. } => 2 * (*b as u64 - *a as u64 + 1) + 1,
                Op::Until { f, g, b, .. } => f.1 as u64 + g.1 as u64 + 2 * (*b as u64 + 1),
                Op::Past { b, .. } => *b as u64 + 1,
                Op::Since { f, g, b, .. } => f.1 as u64 + g.1 as u64 + 2 * (*b as u64 + 1),
            })
            .sum()
    }
}
