//! Arithmetic expressions to affine forms (model equations) and to terms (formulas).

use crate::diagnostics::{codes, Diagnostic};
use crate::ir::{Affine, Term};
use crate::syntax::ast::{Arith, ArithKind, ArithOp};
use crate::span::Span;

/// How a variable name resolves in the current context.
pub enum VarResolution {
    /// Coordinate `i` of the affine form.
    Index(usize),
    /// A variable that may not appear here; the diagnostic says why.
    Forbidden(Diagnostic),
    /// A name that is not a variable here: the caller reports it.
    Unknown,
}

/// A sparse affine form while it is being built: (index, coefficient) pairs.
struct Lin {
    terms: Vec<(usize, f64)>,
    constant: f64,
}

impl Lin {
    fn is_const(&self) -> bool {
        self.terms.iter().all(|(_, c)| *c == 0.0)
    }
    fn scale(mut self, k: f64) -> Lin {
        self.terms.iter_mut().for_each(|t| t.1 *= k);
        self.constant *= k;
        self
    }
}

/// The affine form of `e`, with variables resolved by `resolve`. Products of two
/// non-constant terms and division by a non-constant are errors (E0201).
pub fn linearize(e: &Arith, resolve: &dyn Fn(&str, Span) -> VarResolution) -> Result<Affine, Diagnostic> {
    let lin = lin(e, resolve)?;
    let n = lin.terms.iter().map(|(i, _)| i + 1).max().unwrap_or(0);
    let mut coeffs = vec![0.0; n];
    for (i, c) in lin.terms {
        coeffs[i] += c;
    }
    Ok(Affine { coeffs, constant: lin.constant })
}

fn lin(e: &Arith, resolve: &dyn Fn(&str, Span) -> VarResolution) -> Result<Lin, Diagnostic> {
    Ok(match &e.kind {
        ArithKind::Num(v) => Lin { terms: vec![], constant: *v },
        ArithKind::Var(name) => match resolve(name, e.span) {
            VarResolution::Index(i) => Lin { terms: vec![(i, 1.0)], constant: 0.0 },
            VarResolution::Forbidden(d) => return Err(d),
            VarResolution::Unknown => {
                return Err(Diagnostic::new(codes::VAR_UNKNOWN, e.span, format!("unknown variable `{name}`")).label("not declared"))
            }
        },
        ArithKind::Neg(a) => lin(a, resolve)?.scale(-1.0),
        ArithKind::Abs(a) => {
            let a = lin(a, resolve)?;
            if !a.is_const() {
                return Err(Diagnostic::new(codes::MODEL_NOT_AFFINE, e.span, "`abs` of a variable is not affine")
                    .label("the argument depends on variables")
                    .help("dynamics are affine: write the cases as separate models, or model the magnitude as a state"));
            }
            Lin { terms: vec![], constant: a.constant.abs() }
        }
        ArithKind::Bin(a, op, b) => {
            let (l, r) = (lin(a, resolve)?, lin(b, resolve)?);
            match op {
                ArithOp::Add | ArithOp::Sub => {
                    let r = if *op == ArithOp::Sub { r.scale(-1.0) } else { r };
                    let mut terms = l.terms;
                    terms.extend(r.terms);
                    Lin { terms, constant: l.constant + r.constant }
                }
                ArithOp::Mul => {
                    if l.is_const() {
                        r.scale(l.constant)
                    } else if r.is_const() {
                        l.scale(r.constant)
                    } else {
                        return Err(Diagnostic::new(codes::MODEL_NOT_AFFINE, e.span, "product of two variables is not affine")
                            .label("both factors depend on variables")
                            .help("stlc handles linear predicates and affine dynamics only: multiply variables by constants"));
                    }
                }
                ArithOp::Div => {
                    if !r.is_const() {
                        return Err(Diagnostic::new(codes::MODEL_NOT_AFFINE, e.span, "division by a variable is not affine")
                            .label("the divisor depends on a variable"));
                    }
                    if r.constant == 0.0 {
                        return Err(Diagnostic::new(codes::MODEL_NOT_AFFINE, b.span, "division by zero").label("this is zero"));
                    }
                    l.scale(1.0 / r.constant)
                }
            }
        }
    })
}

/// The term of `e` over `n` variables (resolved by `resolve`), as affine as it is:
/// constant parts folded, products and `abs` kept only where a factor or the
/// argument depends on a variable. Division by a variable is refused (E0201): the
/// term would be undefined where the divisor is 0.
pub fn term(e: &Arith, n: usize, resolve: &dyn Fn(&str, Span) -> VarResolution) -> Result<Term, Diagnostic> {
    Ok(match &e.kind {
        ArithKind::Num(v) => Term::Affine(Affine::constant(n, *v)),
        ArithKind::Var(_) => {
            let l = lin(e, resolve)?;
            let mut a = Affine::constant(n, 0.0);
            for (i, c) in l.terms {
                a.coeffs[i] += c;
            }
            Term::Affine(a)
        }
        ArithKind::Neg(a) => Term::scale(-1.0, term(a, n, resolve)?),
        ArithKind::Abs(a) => match term(a, n, resolve)? {
            Term::Affine(a) if a.is_constant() => Term::Affine(Affine::constant(n, a.constant.abs())),
            a => Term::Abs(Box::new(a), e.span),
        },
        ArithKind::Bin(a, op, b) => {
            let (l, r) = (term(a, n, resolve)?, term(b, n, resolve)?);
            let constant = |t: &Term| t.as_affine().filter(|a| a.is_constant()).map(|a| a.constant);
            match op {
                ArithOp::Add => Term::sum(l, r),
                ArithOp::Sub => Term::sum(l, Term::scale(-1.0, r)),
                ArithOp::Mul => match (constant(&l), constant(&r)) {
                    (Some(k), _) => Term::scale(k, r),
                    (_, Some(k)) => Term::scale(k, l),
                    _ => Term::Product(Box::new(l), Box::new(r), e.span),
                },
                ArithOp::Div => match constant(&r) {
                    Some(0.0) => return Err(Diagnostic::new(codes::MODEL_NOT_AFFINE, b.span, "division by zero").label("this is zero")),
                    Some(k) => Term::scale(1.0 / k, l),
                    None => {
                        return Err(Diagnostic::new(codes::MODEL_NOT_AFFINE, e.span, "division by a variable")
                            .label("the divisor depends on a variable")
                            .help("a quotient is undefined where its divisor is 0: multiply both sides of the comparison instead, keeping its sign in mind"))
                    }
                },
            }
        }
    })
}
