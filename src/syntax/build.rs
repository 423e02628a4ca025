//! Node constructors called by the grammar's actions.
//!
//! The grammar parses formulas and arithmetic in one precedence tower; these
//! functions sort each node into one or the other ([`Expr`]), attach spans, flatten
//! `&`/`|` chains into n-ary nodes, and refuse nesting deeper than [`MAX_NESTING`].

use lalrpop_util::ParseError;

use super::ast::*;
use super::lexer::LexError;
use crate::span::{Span, Spanned};

/// Deepest nesting of formula or arithmetic nodes a file may contain. Far above
/// anything written by hand; it keeps every recursive pass within its stack.
pub const MAX_NESTING: u32 = 1000;

/// Errors raised while building the tree (and lexer errors, which LALRPOP routes
/// through the same type).
#[derive(Debug, Clone, PartialEq)]
pub enum SyntaxError {
    Lex(LexError, Span),
    /// Expected a formula, found arithmetic (or the other way round).
    Sort { expected: &'static str, found: &'static str, span: Span },
    TooDeep(Span),
    BadNumber(Span),
    /// A call of a function that does not exist, or with the wrong number of arguments.
    UnknownFunction { name: String, arguments: usize, span: Span },
}

/// The functions a term may call, each with its number of arguments.
pub const FUNCTIONS: &[(&str, usize)] = &[("abs", 1)];

type Result<X, T> = std::result::Result<X, ParseError<usize, T, SyntaxError>>;

/// A parsed expression before it is known to be a formula or arithmetic. A bare name
/// may be either: a region or formula reference, or a variable.
#[derive(Debug, Clone)]
pub enum Expr {
    Formula(Formula),
    Arith(Arith),
    Name(Ident),
}

pub fn span(l: usize, r: usize) -> Span {
    Span::new(l, r)
}

pub fn ident(s: &str, l: usize, r: usize) -> Ident {
    Spanned::new(s.to_string(), span(l, r))
}

fn user<T>(e: SyntaxError) -> ParseError<usize, T, SyntaxError> {
    ParseError::User { error: e }
}

fn parse_num<T>(text: &str, l: usize, r: usize) -> Result<f64, T> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(user(SyntaxError::BadNumber(span(l, r)))),
    }
}

pub fn number<T>(text: &str, negative: bool, l: usize, r: usize) -> Result<Number, T> {
    let v = parse_num(text, l, r)?;
    Ok(Number { value: if negative { -v } else { v }, span: span(l, r) })
}

/// The expression as a formula: a term stands for the predicate `term ≥ 0`.
pub fn formula<T>(e: Expr) -> Result<Formula, T> {
    match e {
        Expr::Formula(f) => Ok(f),
        Expr::Name(n) => Ok(Formula { kind: FormulaKind::Name(n.node), span: n.span, depth: 1 }),
        Expr::Arith(a) => {
            let (span, depth) = (a.span, a.depth + 1);
            Ok(Formula { kind: FormulaKind::Term(a), span, depth })
        }
    }
}

/// The expression as arithmetic, or a sort error.
pub fn arith<T>(e: Expr) -> Result<Arith, T> {
    match e {
        Expr::Arith(a) => Ok(a),
        Expr::Name(n) => Ok(Arith { kind: ArithKind::Var(n.node), span: n.span, depth: 1 }),
        Expr::Formula(f) => Err(user(SyntaxError::Sort { expected: "an arithmetic expression", found: "a formula", span: f.span })),
    }
}

fn check_depth<T>(depth: u32, l: usize, r: usize) -> Result<u32, T> {
    if depth > MAX_NESTING {
        Err(user(SyntaxError::TooDeep(span(l, r))))
    } else {
        Ok(depth)
    }
}

fn node<T>(kind: FormulaKind, child_depth: u32, l: usize, r: usize) -> Result<Expr, T> {
    let depth = check_depth(child_depth + 1, l, r)?;
    Ok(Expr::Formula(Formula { kind, span: span(l, r), depth }))
}

pub fn implies<T>(a: Expr, b: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let (a, b) = (formula(a)?, formula(b)?);
    let d = a.depth.max(b.depth);
    node(FormulaKind::Implies(Box::new(a), Box::new(b)), d, l, r)
}

/// `a op b` for an associative `op`: chains (parenthesised or not) are flattened
/// into one n-ary node, which is also the canonical printed form.
fn nary<T>(a: Expr, b: Expr, l: usize, r: usize, is_or: bool) -> Result<Expr, T> {
    // A chain `a & b & c …` arrives one operator at a time, left first: the left
    // operand's item list is taken over, not copied, and the depth (an n-ary
    // node's is its deepest item's plus one) kept as it grows, so a chain of n
    // conjuncts costs O(n), not O(n²).
    let mut items: Vec<Formula> = Vec::new();
    let mut deepest = 0;
    for f in [formula(a)?, formula(b)?] {
        match f.kind {
            FormulaKind::And(inner) if !is_or => {
                deepest = deepest.max(f.depth.saturating_sub(1));
                if items.is_empty() {
                    items = inner;
                } else {
                    items.extend(inner);
                }
            }
            FormulaKind::Or(inner) if is_or => {
                deepest = deepest.max(f.depth.saturating_sub(1));
                if items.is_empty() {
                    items = inner;
                } else {
                    items.extend(inner);
                }
            }
            kind => {
                deepest = deepest.max(f.depth);
                items.push(Formula { kind, ..f });
            }
        }
    }
    let kind = if is_or { FormulaKind::Or(items) } else { FormulaKind::And(items) };
    node(kind, deepest, l, r)
}

pub fn and<T>(a: Expr, b: Expr, l: usize, r: usize) -> Result<Expr, T> {
    nary(a, b, l, r, false)
}

pub fn or<T>(a: Expr, b: Expr, l: usize, r: usize) -> Result<Expr, T> {
    nary(a, b, l, r, true)
}

pub fn until<T>(a: Expr, i: Interval, b: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let (a, b) = (formula(a)?, formula(b)?);
    let d = a.depth.max(b.depth);
    node(FormulaKind::Until(Box::new(a), i, Box::new(b)), d, l, r)
}

pub fn since<T>(a: Expr, i: Interval, b: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let (a, b) = (formula(a)?, formula(b)?);
    let d = a.depth.max(b.depth);
    node(FormulaKind::Since(Box::new(a), i, Box::new(b)), d, l, r)
}

pub fn once<T>(i: Interval, f: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let f = formula(f)?;
    let d = f.depth;
    node(FormulaKind::Once(i, Box::new(f)), d, l, r)
}

pub fn historically<T>(i: Interval, f: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let f = formula(f)?;
    let d = f.depth;
    node(FormulaKind::Historically(i, Box::new(f)), d, l, r)
}

pub fn not<T>(f: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let f = formula(f)?;
    let d = f.depth;
    node(FormulaKind::Not(Box::new(f)), d, l, r)
}

pub fn always<T>(i: Interval, f: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let f = formula(f)?;
    let d = f.depth;
    node(FormulaKind::Always(i, Box::new(f)), d, l, r)
}

pub fn eventually<T>(i: Interval, f: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let f = formula(f)?;
    let d = f.depth;
    node(FormulaKind::Eventually(i, Box::new(f)), d, l, r)
}

pub fn cmp<T>(a: Expr, op: CmpOp, b: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let (a, b) = (arith(a)?, arith(b)?);
    let d = a.depth.max(b.depth);
    node(FormulaKind::Cmp(a, op, b), d, l, r)
}

fn arith_node<T>(kind: ArithKind, child_depth: u32, l: usize, r: usize) -> Result<Expr, T> {
    let depth = check_depth(child_depth + 1, l, r)?;
    Ok(Expr::Arith(Arith { kind, span: span(l, r), depth }))
}

pub fn arith_bin<T>(a: Expr, op: ArithOp, b: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let (a, b) = (arith(a)?, arith(b)?);
    let d = a.depth.max(b.depth);
    arith_node(ArithKind::Bin(Box::new(a), op, Box::new(b)), d, l, r)
}

pub fn neg<T>(e: Expr, l: usize, r: usize) -> Result<Expr, T> {
    let e = arith(e)?;
    let d = e.depth;
    arith_node(ArithKind::Neg(Box::new(e)), d, l, r)
}

/// `f(args)`: a call of one of [`FUNCTIONS`].
pub fn call<T>(f: Ident, args: Vec<Expr>, l: usize, r: usize) -> Result<Expr, T> {
    if !FUNCTIONS.iter().any(|(name, n)| *name == f.node && *n == args.len()) {
        return Err(user(SyntaxError::UnknownFunction { name: f.node, arguments: args.len(), span: span(l, r) }));
    }
    let mut args = args.into_iter().map(arith).collect::<Result<Vec<_>, T>>()?;
    let e = args.pop().expect("abs has one argument");
    let d = e.depth;
    arith_node(ArithKind::Abs(Box::new(e)), d, l, r)
}

pub fn num<T>(text: &str, l: usize, r: usize) -> Result<Expr, T> {
    let v = parse_num(text, l, r)?;
    arith_node(ArithKind::Num(v), 0, l, r)
}

pub fn constant(value: bool, l: usize, r: usize) -> Expr {
    let kind = if value { FormulaKind::True } else { FormulaKind::False };
    Expr::Formula(Formula { kind, span: span(l, r), depth: 1 })
}

pub fn boxed(bounds: Vec<BoxBound>, l: usize, r: usize) -> Expr {
    Expr::Formula(Formula { kind: FormulaKind::Box(bounds), span: span(l, r), depth: 1 })
}

/// Parentheses make no node; the tree's shape already records the grouping.
pub fn parens(e: Expr) -> Expr {
    e
}
