//! The formula IR shared by every stage after the checker: predicates are affine
//! forms over the model's state vector, intervals are whole time steps, names are
//! inlined, sugar (`->`, `box`) is gone. Each node keeps the span of the source it
//! came from, and an inlined region or formula keeps its name for printing.

pub mod print;

use crate::span::Span;

/// η(x) = coeffs · x + constant; the predicate holds where η(x) ≥ 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Affine {
    /// Coefficients over the states (or states then inputs, for dynamics).
    pub coeffs: Vec<f64>,
    /// The constant term.
    pub constant: f64,
}

impl Affine {
    /// The constant `c` over `n` variables.
    pub fn constant(n: usize, c: f64) -> Self {
        Affine { coeffs: vec![0.0; n], constant: c }
    }

    /// The value at `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.coeffs.iter().zip(x).map(|(a, v)| a * v).sum::<f64>() + self.constant
    }

    /// No variable has a non-zero coefficient.
    pub fn is_constant(&self) -> bool {
        self.coeffs.iter().all(|c| *c == 0.0)
    }

    /// `k` times this form.
    pub fn scale(&self, k: f64) -> Affine {
        Affine { coeffs: self.coeffs.iter().map(|c| c * k).collect(), constant: self.constant * k }
    }

    /// The sum of two forms over the same variables.
    pub fn add(&self, other: &Affine) -> Affine {
        Affine {
            coeffs: self.coeffs.iter().zip(&other.coeffs).map(|(a, b)| a + b).collect(),
            constant: self.constant + other.constant,
        }
    }
}

/// A term over the states that is not affine: products of states, `abs`. Its
/// value is the robustness of the predicate `term ≥ 0`, as an affine form's is.
/// Each product and `abs` keeps the span of its source, so that synthesis can
/// name the construct it cannot encode.
#[derive(Debug, Clone, PartialEq)]
pub enum Term {
    /// An affine form over the states.
    Affine(Affine),
    /// `a + b`
    Sum(Box<Term>, Box<Term>),
    /// `k · a`: negation, subtraction and division by a constant.
    Scale(f64, Box<Term>),
    /// `a · b`, neither factor constant.
    Product(Box<Term>, Box<Term>, Span),
    /// `|a|`, `a` not constant.
    Abs(Box<Term>, Span),
}

impl Term {
    /// The value at `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        match self {
            Term::Affine(a) => a.eval(x),
            Term::Sum(a, b) => a.eval(x) + b.eval(x),
            Term::Scale(k, a) => k * a.eval(x),
            Term::Product(a, b, _) => a.eval(x) * b.eval(x),
            Term::Abs(a, _) => a.eval(x).abs(),
        }
    }

    /// `a + b`, folded into one affine form when both are (a zero dropped).
    pub fn sum(a: Term, b: Term) -> Term {
        let zero = |t: &Term| t.as_affine().is_some_and(|a| a.is_constant() && a.constant == 0.0);
        match (a, b) {
            (Term::Affine(a), Term::Affine(b)) => Term::Affine(a.add(&b)),
            (a, b) if zero(&a) => b,
            (a, b) if zero(&b) => a,
            (a, b) => Term::Sum(Box::new(a), Box::new(b)),
        }
    }

    /// `k · a`, folded into an affine form when `a` is one, and into one factor
    /// when `a` is scaled already (as an affine form's coefficients are).
    pub fn scale(k: f64, a: Term) -> Term {
        match a {
            Term::Affine(a) => Term::Affine(a.scale(k)),
            Term::Scale(k2, a) => Term::Scale(k * k2, a),
            a => Term::Scale(k, Box::new(a)),
        }
    }

    /// The affine form, when the term is one.
    pub fn as_affine(&self) -> Option<&Affine> {
        match self {
            Term::Affine(a) => Some(a),
            _ => None,
        }
    }

    /// The first product or `abs` in the term (left to right), with its span: what
    /// makes the term not affine.
    pub fn first_non_affine(&self) -> Option<(&'static str, Span)> {
        match self {
            Term::Affine(_) => None,
            Term::Sum(a, b) => a.first_non_affine().or_else(|| b.first_non_affine()),
            Term::Scale(_, a) => a.first_non_affine(),
            Term::Product(_, _, s) => Some(("a product of states", *s)),
            Term::Abs(_, s) => Some(("`abs` of a state", *s)),
        }
    }
}

/// A closed interval of whole time steps, `a ≤ b`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct Interval {
    /// Lower bound a.
    pub a: u32,
    /// Upper bound b (a ≤ b).
    pub b: u32,
}

impl Interval {
    /// `[a, b]`; a ≤ b is the caller's invariant.
    pub fn new(a: u32, b: u32) -> Self {
        debug_assert!(a <= b);
        Interval { a, b }
    }
}

/// A formula of the IR: names inlined, sugar removed, predicates affine `η ≥ 0` (or `> 0` under negation).
#[derive(Debug, Clone, PartialEq)]
pub struct Formula {
    /// What the node is.
    pub kind: Kind,
    /// Where the user wrote this node (for inlined names: inside the definition).
    pub span: Span,
    /// Set when this subtree is the inlined body of a region or formula.
    pub name: Option<String>,
}

/// The shape of an IR formula.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// `true`
    True,
    /// `false`
    False,
    /// `η(x) ≥ 0`, η affine in the states.
    Pred(Affine),
    /// `t(x) ≥ 0`, t a term that is not affine (products of states, `abs`).
    Term(Term),
    /// `¬f`
    Not(Box<Formula>),
    /// `f₁ ∧ … ∧ fₙ`
    And(Vec<Formula>),
    /// `f₁ ∨ … ∨ fₙ`
    Or(Vec<Formula>),
    /// `G[a,b] f`
    Always(Interval, Box<Formula>),
    /// `F[a,b] f`
    Eventually(Interval, Box<Formula>),
    /// `f U[a,b] g`
    Until(Box<Formula>, Interval, Box<Formula>),
    /// `O[a,b] f`: f at some step of \[k − b, k − a\] (steps before 0 do not exist).
    Once(Interval, Box<Formula>),
    /// `H[a,b] f`: f at every step of \[k − b, k − a\] that exists.
    Historically(Interval, Box<Formula>),
    /// `f S[a,b] g`: g at some k' in \[k − b, k − a\] and f at every step of \[k', k\].
    Since(Box<Formula>, Interval, Box<Formula>),
}

impl Formula {
    /// A node with no name.
    pub fn new(kind: Kind, span: Span) -> Self {
        Formula { kind, span, name: None }
    }

    /// `G[i] f`
    pub fn always(i: Interval, f: Formula, span: Span) -> Self {
        Formula::new(Kind::Always(i, Box::new(f)), span)
    }

    /// `F[i] f`
    pub fn eventually(i: Interval, f: Formula, span: Span) -> Self {
        Formula::new(Kind::Eventually(i, Box::new(f)), span)
    }

    /// `⋀ items`: `true` when empty, the item itself when one.
    pub fn and(mut items: Vec<Formula>, span: Span) -> Self {
        match items.len() {
            0 => Formula::new(Kind::True, span),
            1 => items.pop().expect("one item"),
            _ => Formula::new(Kind::And(items), span),
        }
    }

    /// `⋁ items`: `false` when empty, the item itself when one.
    pub fn or(mut items: Vec<Formula>, span: Span) -> Self {
        match items.len() {
            0 => Formula::new(Kind::False, span),
            1 => items.pop().expect("one item"),
            _ => Formula::new(Kind::Or(items), span),
        }
    }

    /// The direct subformulas.
    pub fn children(&self) -> Vec<&Formula> {
        match &self.kind {
            Kind::True | Kind::False | Kind::Pred(_) | Kind::Term(_) => vec![],
            Kind::Not(f) | Kind::Always(_, f) | Kind::Eventually(_, f) | Kind::Once(_, f) | Kind::Historically(_, f) => vec![f],
            Kind::And(fs) | Kind::Or(fs) => fs.iter().collect(),
            Kind::Until(a, _, b) | Kind::Since(a, _, b) => vec![a, b],
        }
    }

    /// The length L(φ): how many steps after k the truth at k depends on.
    pub fn length(&self) -> u64 {
        match &self.kind {
            Kind::True | Kind::False | Kind::Pred(_) | Kind::Term(_) => 0,
            Kind::Not(f) => f.length(),
            Kind::And(fs) | Kind::Or(fs) => fs.iter().map(|f| f.length()).max().unwrap_or(0),
            Kind::Always(i, f) | Kind::Eventually(i, f) => i.b as u64 + f.length(),
            Kind::Until(a, i, b) => i.b as u64 + a.length().max(b.length()),
            // The past costs no wait: O, H and S read steps up to k only.
            Kind::Once(_, f) | Kind::Historically(_, f) => f.length(),
            Kind::Since(a, _, b) => a.length().max(b.length()),
        }
    }

    /// How many steps before k the value at k reads at most (0 for a formula
    /// without past operators): the history a monitor keeps besides L(φ).
    pub fn history(&self) -> u64 {
        match &self.kind {
            Kind::True | Kind::False | Kind::Pred(_) | Kind::Term(_) => 0,
            Kind::Not(f) | Kind::Always(_, f) | Kind::Eventually(_, f) => f.history(),
            Kind::And(fs) | Kind::Or(fs) => fs.iter().map(|f| f.history()).max().unwrap_or(0),
            Kind::Until(a, _, b) => a.history().max(b.history()),
            Kind::Once(i, f) | Kind::Historically(i, f) => i.b as u64 + f.history(),
            Kind::Since(a, i, b) => i.b as u64 + a.history().max(b.history()),
        }
    }

    /// Some past operator (O, H, S) below: the value at k depends on steps before k.
    pub fn has_past(&self) -> bool {
        matches!(self.kind, Kind::Once(..) | Kind::Historically(..) | Kind::Since(..)) || self.children().iter().any(|c| c.has_past())
    }

    /// The first predicate below whose term is not affine, as what it is and where
    /// (synthesis encodes affine predicates only).
    pub fn first_non_affine(&self) -> Option<(&'static str, Span)> {
        match &self.kind {
            Kind::Term(t) => t.first_non_affine(),
            _ => self.children().into_iter().find_map(|c| c.first_non_affine()),
        }
    }

    /// No temporal operator anywhere below: the paper's boolean formula γ.
    pub fn is_boolean(&self) -> bool {
        match &self.kind {
            Kind::Always(..) | Kind::Eventually(..) | Kind::Until(..) | Kind::Once(..) | Kind::Historically(..) | Kind::Since(..) => false,
            _ => self.children().iter().all(|c| c.is_boolean()),
        }
    }

    /// Number of nodes.
    pub fn size(&self) -> usize {
        1 + self.children().iter().map(|c| c.size()).sum::<usize>()
    }

    /// The top-level conjuncts (`a & b & c` → `[a, b, c]`; anything else → itself).
    pub fn conjuncts(&self) -> Vec<&Formula> {
        match &self.kind {
            Kind::And(fs) => fs.iter().flat_map(|f| f.conjuncts()).collect(),
            _ => vec![self],
        }
    }
}
