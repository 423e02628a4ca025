//! The abstract syntax tree, exactly as written (names unresolved, sugar kept), with a
//! byte span on every node.

use crate::span::{Span, Spanned};

/// A name as written, with its span.
pub type Ident = Spanned<String>;

/// A numeric literal: its value and the span of the literal (sign included).
#[derive(Debug, Clone, PartialEq)]
pub struct Number {
    /// The value, sign applied.
    pub value: f64,
    /// The literal's span.
    pub span: Span,
}

/// A whole `.stl` file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    /// Models, definitions, specs and splits in source order.
    pub items: Vec<Item>,
}

/// A top-level declaration.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `model NAME { … }`
    Model(Model),
    /// `region NAME = …;`
    Region(Definition),
    /// `formula NAME = …;`
    Formula(Definition),
    /// `spec NAME [for MODEL] = …;`
    Spec(SpecDef),
    /// `split SPEC at …;`
    Split(SplitDecl),
}

impl Item {
    /// The span of the whole declaration.
    pub fn span(&self) -> Span {
        match self {
            Item::Model(m) => m.span,
            Item::Region(d) | Item::Formula(d) => d.span,
            Item::Spec(s) => s.span,
            Item::Split(s) => s.span,
        }
    }
}

/// `model NAME { ... }`
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The model's name.
    pub name: Ident,
    /// Its declarations in order.
    pub decls: Vec<ModelDecl>,
    /// The whole `model … { … }`.
    pub span: Span,
}

/// One declaration inside a model.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelDecl {
    /// `state x, y in [0, 10];`
    State(Vec<StateName>, Span),
    /// `input u in [lo, hi];`
    Input {
        /// The input's name.
        name: Ident,
        /// Its lower bound.
        lo: Number,
        /// Its upper bound.
        hi: Number,
        /// The whole declaration.
        span: Span,
    },
    /// `x' = expr;`
    Equation {
        /// The state on the left.
        state: Ident,
        /// The right-hand side.
        rhs: Arith,
        /// The whole equation.
        span: Span,
    },
    /// `init x = 0, y = 5;`
    Init(Vec<(Ident, Arith)>, Span),
    /// `step 0.1;`: the time between two steps, in seconds (for timestamped logs).
    Step(Number, Span),
}

/// One state of a `state` declaration: `x`, or `x in [lo, hi]` with the bounds
/// every trajectory synthesis writes must keep.
#[derive(Debug, Clone, PartialEq)]
pub struct StateName {
    /// The state's name.
    pub name: Ident,
    /// Its bounds, when declared.
    pub range: Option<(Number, Number)>,
}

/// `region NAME = f;` or `formula NAME = f;`
#[derive(Debug, Clone, PartialEq)]
pub struct Definition {
    /// The defined name.
    pub name: Ident,
    /// The defining formula.
    pub body: Formula,
    /// The whole definition.
    pub span: Span,
}

/// `spec NAME [for MODEL] = f;`
#[derive(Debug, Clone, PartialEq)]
pub struct SpecDef {
    /// The spec's name.
    pub name: Ident,
    /// The model it is for (`for MODEL`); the only model when left out.
    pub model: Option<Ident>,
    /// Its formula.
    pub body: Formula,
    /// The whole spec declaration.
    pub span: Span,
}

/// `split SPEC at k0, k1, ... [tau t, ...];`
#[derive(Debug, Clone, PartialEq)]
pub struct SplitDecl {
    /// The spec split.
    pub spec: Ident,
    /// The split points κ₀, …, κ_l as written.
    pub points: Vec<Number>,
    /// The τ values as written (none, one, or one per progress conjunct).
    pub tau: Vec<Number>,
    /// The whole declaration.
    pub span: Span,
}

/// An arithmetic expression: affine in model equations, any term of states in formulas.
#[derive(Debug, Clone, PartialEq)]
pub struct Arith {
    /// What the expression is.
    pub kind: ArithKind,
    /// Its span.
    pub span: Span,
    /// Nesting depth of the subtree (the parser refuses pathological nesting).
    pub depth: u32,
}

/// The shape of an arithmetic expression.
#[derive(Debug, Clone, PartialEq)]
pub enum ArithKind {
    /// A literal.
    Num(f64),
    /// A state, input or other name.
    Var(String),
    /// `-e`
    Neg(Box<Arith>),
    /// `a op b`
    Bin(Box<Arith>, ArithOp, Box<Arith>),
    /// `abs(e)`
    Abs(Box<Arith>),
}

/// A binary arithmetic operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArithOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// A comparison operator of a predicate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CmpOp {
    /// `<=`
    Le,
    /// `>=`
    Ge,
    /// `<`
    Lt,
    /// `>`
    Gt,
}

impl CmpOp {
    /// The operator as written in canonical form.
    pub fn as_str(self) -> &'static str {
        match self {
            CmpOp::Le => "<=",
            CmpOp::Ge => ">=",
            CmpOp::Lt => "<",
            CmpOp::Gt => ">",
        }
    }
}

/// `[a, b]` (or `[a:b]`) on a temporal operator.
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    /// The lower bound a.
    pub lo: Number,
    /// The upper bound b.
    pub hi: Number,
    /// The bracketed interval.
    pub span: Span,
}

/// One bound of a `box { v in [lo, hi], ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxBound {
    /// The bounded state.
    pub var: Ident,
    /// Its lower bound.
    pub lo: Number,
    /// Its upper bound.
    pub hi: Number,
    /// The bound as written.
    pub span: Span,
}

/// A formula node. `depth` is the nesting depth of the subtree, kept so that the
/// parser can refuse pathological nesting before any recursive pass sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Formula {
    /// What the formula is.
    pub kind: FormulaKind,
    /// Its span.
    pub span: Span,
    /// Nesting depth of the subtree.
    pub depth: u32,
}

/// The shape of a formula, sugar kept (`->`, alternative spellings are one variant each).
#[derive(Debug, Clone, PartialEq)]
pub enum FormulaKind {
    /// `true`
    True,
    /// `false`
    False,
    /// A region or formula defined earlier, or a state (a term: its value).
    Name(String),
    /// A predicate `lhs op rhs`.
    Cmp(Arith, CmpOp, Arith),
    /// A term written where a formula goes (`x`, `x - 2*y`): its robustness is its
    /// value, so it holds where the value is ≥ 0 (as RTAMT reads a signal term).
    Term(Arith),
    /// `box { v in [lo, hi], … }`
    Box(Vec<BoxBound>),
    /// `!f`
    Not(Box<Formula>),
    /// n-ary: `a & b & c` is one node.
    And(Vec<Formula>),
    /// n-ary: `a | b | c` is one node.
    Or(Vec<Formula>),
    /// `a -> b`
    Implies(Box<Formula>, Box<Formula>),
    /// `G[a,b] f`
    Always(Interval, Box<Formula>),
    /// `F[a,b] f`
    Eventually(Interval, Box<Formula>),
    /// `f U[a,b] g`
    Until(Box<Formula>, Interval, Box<Formula>),
    /// `O[a,b] f`: f held at some step of \[k − b, k − a\].
    Once(Interval, Box<Formula>),
    /// `H[a,b] f`: f held at every step of \[k − b, k − a\].
    Historically(Interval, Box<Formula>),
    /// `f S[a,b] g`
    Since(Box<Formula>, Interval, Box<Formula>),
}

impl Formula {
    /// The direct subformulas.
    pub fn children(&self) -> Vec<&Formula> {
        match &self.kind {
            FormulaKind::True
            | FormulaKind::False
            | FormulaKind::Name(_)
            | FormulaKind::Cmp(..)
            | FormulaKind::Term(_)
            | FormulaKind::Box(_) => vec![],
            FormulaKind::Not(f)
            | FormulaKind::Always(_, f)
            | FormulaKind::Eventually(_, f)
            | FormulaKind::Once(_, f)
            | FormulaKind::Historically(_, f) => vec![f],
            FormulaKind::And(fs) | FormulaKind::Or(fs) => fs.iter().collect(),
            FormulaKind::Implies(a, b)
            | FormulaKind::Until(a, _, b)
            | FormulaKind::Since(a, _, b) => vec![a, b],
        }
    }
}
