//! IR formulas as canonical `.stl` text. Inlined regions and formulas print by name,
//! so the text parses back in a file that has their definitions.

use std::fmt::Write;

use super::{Affine, Formula, Interval, Kind, Term};
use crate::syntax::printer::number;

fn level(f: &Formula) -> u8 {
    if f.name.is_some() {
        return 7;
    }
    match &f.kind {
        Kind::Or(_) => 2,
        Kind::And(_) => 3,
        Kind::Until(..) | Kind::Since(..) => 4,
        Kind::Not(_) | Kind::Always(..) | Kind::Eventually(..) | Kind::Once(..) | Kind::Historically(..) => 5,
        Kind::Pred(_) | Kind::Term(_) => 6,
        _ => 7,
    }
}

/// `[a,b]`
pub fn interval(i: Interval) -> String {
    format!("[{},{}]", i.a, i.b)
}

/// `η(x) ≥ 0` as a readable comparison: variables on the left, the constant on the
/// right, signs chosen so that most coefficients are positive.
pub fn predicate(p: &Affine, names: &[String]) -> String {
    let negatives = p.coeffs.iter().filter(|c| **c < 0.0).count();
    let positives = p.coeffs.iter().filter(|c| **c > 0.0).count();
    let (p, op) = if negatives > positives { (p.scale(-1.0), "<=") } else { (p.clone(), ">=") };
    let mut lhs = linear(&p, names);
    if lhs.is_empty() {
        lhs.push('0');
    }
    format!("{lhs} {op} {}", number(-p.constant + 0.0))
}

/// The variables' part of an affine form, `2*x - y` (empty when there is none).
fn linear(p: &Affine, names: &[String]) -> String {
    let mut out = String::new();
    for (i, c) in p.coeffs.iter().enumerate() {
        if *c == 0.0 {
            continue;
        }
        let name = names.get(i).map(String::as_str).unwrap_or("?");
        let mag = c.abs();
        let var = if mag == 1.0 { name.to_string() } else { format!("{}*{}", number(mag), name) };
        if out.is_empty() {
            out.push_str(if *c < 0.0 { "-" } else { "" });
            out.push_str(&var);
        } else {
            let _ = write!(out, " {} {var}", if *c < 0.0 { "-" } else { "+" });
        }
    }
    out
}

/// `t` as arithmetic; `min` is the binding its position needs (1 for a sum's
/// operand, 2 for a factor), parentheses added below it.
fn term(t: &Term, names: &[String], min: u8) -> String {
    let (text, level) = match t {
        Term::Affine(a) => {
            let text = affine(a, names);
            let terms = a.coeffs.iter().filter(|c| **c != 0.0).count() + usize::from(a.constant != 0.0);
            let level = if terms > 1 || text.starts_with('-') { 1 } else { 3 };
            (text, level)
        }
        // `a + (−k)·b` reads `a - k * b`, `(−1)·a` reads `-a`.
        Term::Sum(a, b) => match &**b {
            Term::Scale(k, b) if *k < 0.0 => {
                let b = if *k == -1.0 { term(b, names, 2) } else { format!("{} * {}", number(-k), term(b, names, 3)) };
                (format!("{} - {b}", term(a, names, 0)), 1)
            }
            Term::Affine(b) if b.coeffs.iter().find(|c| **c != 0.0).is_some_and(|c| *c < 0.0) => (format!("{} - {}", term(a, names, 0), term(&Term::Affine(b.scale(-1.0)), names, 2)), 1),
            b => (format!("{} + {}", term(a, names, 0), term(b, names, 1)), 1),
        },
        Term::Scale(k, a) if *k == -1.0 => (format!("-{}", term(a, names, 3)), 1),
        Term::Scale(k, a) => (format!("{} * {}", number(*k), term(a, names, 3)), 2),
        Term::Product(a, b, _) => (format!("{} * {}", term(a, names, 2), term(b, names, 3)), 2),
        Term::Abs(a, _) => (format!("abs({})", term(a, names, 0)), 3),
    };
    if level < min || (min > 0 && text.starts_with('-')) {
        format!("({text})")
    } else {
        text
    }
}

/// The value of a term that is a constant.
fn constant(t: &Term) -> Option<f64> {
    t.as_affine().filter(|a| a.is_constant()).map(|a| a.constant)
}

/// An affine form as arithmetic: `2*x - y + 3`.
fn affine(p: &Affine, names: &[String]) -> String {
    let mut out = linear(p, names);
    if out.is_empty() {
        return number(p.constant + 0.0);
    }
    if p.constant != 0.0 {
        let _ = write!(out, " {} {}", if p.constant < 0.0 { "-" } else { "+" }, number(p.constant.abs()));
    }
    out
}

/// One line of canonical text, showing the formula's own structure even when it is
/// the body of a named definition (its subformulas still print by name).
pub fn body(f: &Formula, names: &[String]) -> String {
    let mut out = String::new();
    let unnamed = Formula { name: None, ..f.clone() };
    write(&mut out, &unnamed, names, 0);
    out
}

/// One line of canonical text.
pub fn formula(f: &Formula, names: &[String]) -> String {
    let mut out = String::new();
    write(&mut out, f, names, 0);
    out
}

fn write_chain(out: &mut String, f: &Formula, names: &[String], is_or: bool, first: &mut bool) {
    match &f.kind {
        Kind::And(items) if !is_or && f.name.is_none() => items.iter().for_each(|g| write_chain(out, g, names, is_or, first)),
        Kind::Or(items) if is_or && f.name.is_none() => items.iter().for_each(|g| write_chain(out, g, names, is_or, first)),
        _ => {
            if !*first {
                out.push_str(if is_or { " | " } else { " & " });
            }
            *first = false;
            write(out, f, names, if is_or { 3 } else { 4 });
        }
    }
}

fn write(out: &mut String, f: &Formula, names: &[String], min: u8) {
    if let Some(name) = &f.name {
        out.push_str(name);
        return;
    }
    let parens = level(f) < min;
    if parens {
        out.push('(');
    }
    match &f.kind {
        Kind::True => out.push_str("true"),
        Kind::False => out.push_str("false"),
        Kind::Pred(p) => out.push_str(&predicate(p, names)),
        // A constant added is the comparison's right-hand side: `x * y >= -1`
        // for x·y + 1, `x * y <= 4` for 4 − x·y.
        Kind::Term(Term::Sum(t, c)) if constant(c).is_some() => {
            let _ = write!(out, "{} >= {}", term(t, names, 0), number(-constant(c).unwrap_or(0.0) + 0.0));
        }
        Kind::Term(Term::Sum(c, t)) if constant(c).is_some() => {
            let c = constant(c).unwrap_or(0.0);
            match &**t {
                Term::Scale(k, t) if *k == -1.0 => write!(out, "{} <= {}", term(t, names, 0), number(c + 0.0)),
                t => write!(out, "{} >= {}", term(t, names, 0), number(-c + 0.0)),
            }
            .unwrap_or(());
        }
        Kind::Term(t) => {
            let _ = write!(out, "{} >= 0", term(t, names, 0));
        }
        Kind::Not(g) => {
            out.push('!');
            // `!(x >= 1)` reads better than the equivalent `!x >= 1`.
            write(out, g, names, if matches!(g.kind, Kind::Pred(_) | Kind::Term(_)) { 7 } else { 5 });
        }
        Kind::And(_) => write_chain(out, f, names, false, &mut true),
        Kind::Or(_) => write_chain(out, f, names, true, &mut true),
        Kind::Always(i, g) => {
            let _ = write!(out, "G{} ", interval(*i));
            write(out, g, names, 5);
        }
        Kind::Eventually(i, g) => {
            let _ = write!(out, "F{} ", interval(*i));
            write(out, g, names, 5);
        }
        Kind::Once(i, g) => {
            let _ = write!(out, "O{} ", interval(*i));
            write(out, g, names, 5);
        }
        Kind::Historically(i, g) => {
            let _ = write!(out, "H{} ", interval(*i));
            write(out, g, names, 5);
        }
        Kind::Until(a, i, b) | Kind::Since(a, i, b) => {
            write(out, a, names, 5);
            let letter = if matches!(f.kind, Kind::Until(..)) { "U" } else { "S" };
            let _ = write!(out, " {letter}{} ", interval(*i));
            write(out, b, names, 5);
        }
    }
    if parens {
        out.push(')');
    }
}
