//! The canonical printer: any AST back to `.stl` text, with the canonical spelling
//! (`G[a,b] f`, `F[a,b] f`, `f U[a,b] g`, `O`, `H`, `S` likewise, `!`, `&`, `|`, `->`), the fewest
//! parentheses the precedence allows, and `&`/`|` chains flattened. Printing,
//! parsing and printing again gives the same text (a property test checks it).

use std::fmt::Write;

use super::ast::*;

/// Binding strength of a formula node; parentheses go around a child that binds
/// more loosely than its position requires.
fn formula_level(f: &Formula) -> u8 {
    match &f.kind {
        FormulaKind::Implies(..) => 1,
        FormulaKind::Or(_) => 2,
        FormulaKind::And(_) => 3,
        FormulaKind::Until(..) | FormulaKind::Since(..) => 4,
        FormulaKind::Not(_) | FormulaKind::Always(..) | FormulaKind::Eventually(..) | FormulaKind::Once(..) | FormulaKind::Historically(..) => 5,
        FormulaKind::Cmp(..) | FormulaKind::Term(_) => 6,
        _ => 7,
    }
}

fn arith_level(a: &Arith) -> u8 {
    match &a.kind {
        ArithKind::Bin(_, ArithOp::Add | ArithOp::Sub, _) => 1,
        ArithKind::Bin(_, ArithOp::Mul | ArithOp::Div, _) => 2,
        ArithKind::Neg(_) => 3,
        ArithKind::Num(v) if *v < 0.0 => 3,
        _ => 4,
    }
}

/// A number as the shortest text that parses back to the same value.
pub fn number(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v}")
    }
}

/// `[a, b]` as written canonically.
pub fn interval(i: &Interval) -> String {
    format!("[{},{}]", number(i.lo.value), number(i.hi.value))
}

/// An arithmetic expression in canonical form.
pub fn arith(a: &Arith) -> String {
    let mut out = String::new();
    write_arith(&mut out, a, 0);
    out
}

fn write_arith(out: &mut String, a: &Arith, min: u8) {
    let parens = arith_level(a) < min;
    if parens {
        out.push('(');
    }
    match &a.kind {
        ArithKind::Num(v) => out.push_str(&number(*v)),
        ArithKind::Var(name) => out.push_str(name),
        ArithKind::Abs(e) => {
            out.push_str("abs(");
            write_arith(out, e, 0);
            out.push(')');
        }
        ArithKind::Neg(e) => {
            out.push('-');
            write_arith(out, e, 3);
        }
        ArithKind::Bin(l, op, r) => {
            let (lvl, sym) = match op {
                ArithOp::Add => (1, " + "),
                ArithOp::Sub => (1, " - "),
                ArithOp::Mul => (2, " * "),
                ArithOp::Div => (2, " / "),
            };
            write_arith(out, l, lvl);
            out.push_str(sym);
            write_arith(out, r, lvl + 1);
        }
    }
    if parens {
        out.push(')');
    }
}

/// One formula on one line, canonical.
pub fn formula(f: &Formula) -> String {
    let mut out = String::new();
    write_formula(&mut out, f, 0);
    out
}

fn write_chain(out: &mut String, f: &Formula, is_or: bool, sep: &str, first: &mut bool) {
    match &f.kind {
        FormulaKind::And(items) if !is_or => items.iter().for_each(|g| write_chain(out, g, is_or, sep, first)),
        FormulaKind::Or(items) if is_or => items.iter().for_each(|g| write_chain(out, g, is_or, sep, first)),
        _ => {
            if !*first {
                out.push_str(sep);
            }
            *first = false;
            write_formula(out, f, if is_or { 3 } else { 4 });
        }
    }
}

fn write_formula(out: &mut String, f: &Formula, min: u8) {
    let parens = formula_level(f) < min;
    if parens {
        out.push('(');
    }
    match &f.kind {
        FormulaKind::True => out.push_str("true"),
        FormulaKind::False => out.push_str("false"),
        FormulaKind::Name(n) => out.push_str(n),
        FormulaKind::Term(e) => write_arith(out, e, 0),
        FormulaKind::Cmp(l, op, r) => {
            write_arith(out, l, 0);
            let _ = write!(out, " {} ", op.as_str());
            write_arith(out, r, 0);
        }
        FormulaKind::Box(bounds) => {
            out.push_str("box { ");
            for (i, b) in bounds.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                let _ = write!(out, "{} in [{}, {}]", b.var.node, number(b.lo.value), number(b.hi.value));
            }
            out.push_str(" }");
        }
        FormulaKind::Not(g) => {
            out.push('!');
            // `!(x >= 1)` reads better than the equivalent `!x >= 1`.
            write_formula(out, g, if matches!(g.kind, FormulaKind::Cmp(..) | FormulaKind::Term(_)) { 7 } else { 5 });
        }
        FormulaKind::And(_) => write_chain(out, f, false, " & ", &mut true),
        FormulaKind::Or(_) => write_chain(out, f, true, " | ", &mut true),
        FormulaKind::Implies(a, b) => {
            write_formula(out, a, 2);
            out.push_str(" -> ");
            write_formula(out, b, 1);
        }
        FormulaKind::Always(i, g) => {
            let _ = write!(out, "G{} ", interval(i));
            write_formula(out, g, 5);
        }
        FormulaKind::Eventually(i, g) => {
            let _ = write!(out, "F{} ", interval(i));
            write_formula(out, g, 5);
        }
        FormulaKind::Once(i, g) => {
            let _ = write!(out, "O{} ", interval(i));
            write_formula(out, g, 5);
        }
        FormulaKind::Historically(i, g) => {
            let _ = write!(out, "H{} ", interval(i));
            write_formula(out, g, 5);
        }
        FormulaKind::Until(a, i, b) | FormulaKind::Since(a, i, b) => {
            write_formula(out, a, 5);
            let letter = if matches!(f.kind, FormulaKind::Until(..)) { "U" } else { "S" };
            let _ = write!(out, " {letter}{} ", interval(i));
            write_formula(out, b, 5);
        }
    }
    if parens {
        out.push(')');
    }
}

/// A whole file, canonical, one declaration per line (models spread over lines).
pub fn file(file: &File) -> String {
    let mut out = String::new();
    for item in &file.items {
        match item {
            Item::Model(m) => {
                let _ = writeln!(out, "model {} {{", m.name.node);
                for d in &m.decls {
                    match d {
                        ModelDecl::State(names, _) => {
                            let names: Vec<String> = names
                                .iter()
                                .map(|s| match &s.range {
                                    Some((lo, hi)) => format!("{} in [{}, {}]", s.name.node, number(lo.value), number(hi.value)),
                                    None => s.name.node.clone(),
                                })
                                .collect();
                            let _ = writeln!(out, "    state {};", names.join(", "));
                        }
                        ModelDecl::Input { name, lo, hi, .. } => {
                            let _ = writeln!(out, "    input {} in [{}, {}];", name.node, number(lo.value), number(hi.value));
                        }
                        ModelDecl::Equation { state, rhs, .. } => {
                            let _ = writeln!(out, "    {}' = {};", state.node, arith(rhs));
                        }
                        ModelDecl::Init(values, _) => {
                            let values: Vec<String> = values.iter().map(|(n, e)| format!("{} = {}", n.node, arith(e))).collect();
                            let _ = writeln!(out, "    init {};", values.join(", "));
                        }
                        ModelDecl::Step(dt, _) => {
                            let _ = writeln!(out, "    step {};", number(dt.value));
                        }
                    }
                }
                out.push_str("}\n");
            }
            Item::Region(d) => {
                let _ = writeln!(out, "region {} = {};", d.name.node, formula(&d.body));
            }
            Item::Formula(d) => {
                let _ = writeln!(out, "formula {} = {};", d.name.node, formula(&d.body));
            }
            Item::Spec(s) => {
                let model = s.model.as_ref().map(|m| format!(" for {}", m.node)).unwrap_or_default();
                let _ = writeln!(out, "spec {}{} = {};", s.name.node, model, formula(&s.body));
            }
            Item::Split(s) => {
                let points: Vec<String> = s.points.iter().map(|p| number(p.value)).collect();
                let _ = write!(out, "split {} at {}", s.spec.node, points.join(", "));
                if !s.tau.is_empty() {
                    let tau: Vec<String> = s.tau.iter().map(|p| number(p.value)).collect();
                    let _ = write!(out, " tau {}", tau.join(", "));
                }
                out.push_str(";\n");
            }
        }
    }
    out
}
