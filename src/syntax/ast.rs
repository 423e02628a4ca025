//! The abstract syntax tree, exactly as written (names unresolved, sugar kept), with a
//! byte span on every node.

use crate::span::{Span, Spanned};

/// A name as written, with its span.
pub type Ident = Spanned<String>;

/// A numeric literal: its value and the span of the literal (sign included).
#[derive(Debug, Clone, PartialEq)]
pub struct Number {
    pub value: f64,
    pub span: Span,
}

/// A whole `.stl` file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    pub items: Vec<Item>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Model(Model),
    Region(Definition),
    Formula(Definition),
    Spec(SpecDef),
    Split(SplitDecl),
}

impl Item {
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
    pub name: Ident,
    pub decls: Vec<ModelDecl>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ModelDecl {
    /// `state x, y;`
    State(Vec<Ident>, Span),
    /// `input u in [lo, hi];`
    Input { name: Ident, lo: Number, hi: Number, span: Span },
    /// `x' = expr;`
    Equation { state: Ident, rhs: Arith, span: Span },
    /// `init x = 0, y = 5;`
    Init(Vec<(Ident, Arith)>, Span),
}

/// `region NAME = f;` or `formula NAME = f;`
#[derive(Debug, Clone, PartialEq)]
pub struct Definition {
    pub name: Ident,
    pub body: Formula,
    pub span: Span,
}

/// `spec NAME [for MODEL] = f;`
#[derive(Debug, Clone, PartialEq)]
pub struct SpecDef {
    pub name: Ident,
    pub model: Option<Ident>,
    pub body: Formula,
    pub span: Span,
}

/// `split SPEC at k0, k1, ... [tau t, ...];`
#[derive(Debug, Clone, PartialEq)]
pub struct SplitDecl {
    pub spec: Ident,
    pub points: Vec<Number>,
    pub tau: Vec<Number>,
    pub span: Span,
}

/// An arithmetic expression (affine once checked).
#[derive(Debug, Clone, PartialEq)]
pub struct Arith {
    pub kind: ArithKind,
    pub span: Span,
    pub depth: u32,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ArithKind {
    Num(f64),
    Var(String),
    Neg(Box<Arith>),
    Bin(Box<Arith>, ArithOp, Box<Arith>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArithOp {
    Add,
    Sub,
    Mul,
    Div,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CmpOp {
    Le,
    Ge,
    Lt,
    Gt,
}

impl CmpOp {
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
    pub lo: Number,
    pub hi: Number,
    pub span: Span,
}

/// One bound of a `box { v in [lo, hi], ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxBound {
    pub var: Ident,
    pub lo: Number,
    pub hi: Number,
    pub span: Span,
}

/// A formula node. `depth` is the nesting depth of the subtree, kept so that the
/// parser can refuse pathological nesting before any recursive pass sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Formula {
    pub kind: FormulaKind,
    pub span: Span,
    pub depth: u32,
}

#[derive(Debug, Clone, PartialEq)]
pub enum FormulaKind {
    True,
    False,
    /// A region or formula defined earlier.
    Name(String),
    Cmp(Arith, CmpOp, Arith),
    Box(Vec<BoxBound>),
    Not(Box<Formula>),
    /// n-ary: `a & b & c` is one node.
    And(Vec<Formula>),
    /// n-ary: `a | b | c` is one node.
    Or(Vec<Formula>),
    Implies(Box<Formula>, Box<Formula>),
    Always(Interval, Box<Formula>),
    Eventually(Interval, Box<Formula>),
    Until(Box<Formula>, Interval, Box<Formula>),
}

impl Formula {
    /// The direct subformulas.
    pub fn children(&self) -> Vec<&Formula> {
        match &self.kind {
            FormulaKind::True
            | FormulaKind::False
            | FormulaKind::Name(_)
            | FormulaKind::Cmp(..)
            | FormulaKind::Box(_) => vec![],
            FormulaKind::Not(f) | FormulaKind::Always(_, f) | FormulaKind::Eventually(_, f) => {
                vec![f]
            }
            FormulaKind::And(fs) | FormulaKind::Or(fs) => fs.iter().collect(),
            FormulaKind::Implies(a, b) | FormulaKind::Until(a, _, b) => vec![a, b],
        }
    }
}
