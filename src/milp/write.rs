//! CPLEX LP and fixed-column-free MPS writers, readable by HiGHS, CBC, Gurobi,
//! CPLEX, SCIP and GLPK. Variable and row names are sanitised to the characters
//! both formats accept.

use std::fmt::Write;

use super::{Model, Sense};

fn clean(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || "_.[]".contains(c) { c } else { '_' }).collect()
}

fn num(v: f64) -> String {
    if v == f64::INFINITY {
        "inf".into()
    } else if v == f64::NEG_INFINITY {
        "-inf".into()
    } else {
        format!("{v}")
    }
}

fn linear(out: &mut String, m: &Model, terms: &[(usize, f64)]) {
    if terms.is_empty() {
        out.push_str(" 0 ");
        out.push_str(&clean(&m.vars.first().map_or("x".into(), |v| v.name.clone())));
        return;
    }
    for (n, (v, c)) in terms.iter().enumerate() {
        // Long rows wrap: LP readers accept at most 255 characters per line.
        if n > 0 && n % 8 == 0 {
            out.push_str("\n   ");
        }
        let _ = write!(out, " {} {} {}", if *c < 0.0 { "-" } else { "+" }, num(c.abs()), clean(&m.vars[*v].name));
    }
}

/// The model in CPLEX LP format.
pub fn lp(m: &Model) -> String {
    let mut out = String::new();
    out.push_str("\\ written by stlc\nMinimize\n obj:");
    linear(&mut out, m, &m.objective);
    out.push_str("\nSubject To\n");
    for (i, r) in m.rows.iter().enumerate() {
        let _ = write!(out, " c{i}_{}:", clean(&r.name));
        linear(&mut out, m, &r.terms);
        let op = match r.sense {
            Sense::Le => "<=",
            Sense::Ge => ">=",
            Sense::Eq => "=",
        };
        let _ = writeln!(out, " {op} {}", num(r.rhs));
    }
    out.push_str("Bounds\n");
    for v in &m.vars {
        let _ = writeln!(out, " {} <= {} <= {}", num(v.lo), clean(&v.name), num(v.hi));
    }
    let ints: Vec<String> = m.vars.iter().filter(|v| v.integer).map(|v| clean(&v.name)).collect();
    if !ints.is_empty() {
        out.push_str("General\n");
        for chunk in ints.chunks(8) {
            let _ = writeln!(out, " {}", chunk.join(" "));
        }
    }
    out.push_str("End\n");
    out
}

/// The model in (free) MPS format.
pub fn mps(m: &Model) -> String {
    let mut out = String::new();
    out.push_str("NAME stlc\nROWS\n N obj\n");
    let row_names: Vec<String> = m.rows.iter().enumerate().map(|(i, r)| format!("c{i}_{}", clean(&r.name))).collect();
    for (r, name) in m.rows.iter().zip(&row_names) {
        let t = match r.sense {
            Sense::Le => "L",
            Sense::Ge => "G",
            Sense::Eq => "E",
        };
        let _ = writeln!(out, " {t} {name}");
    }
    // Column-major entries.
    let mut cols: Vec<Vec<(String, f64)>> = vec![Vec::new(); m.vars.len()];
    for (v, c) in &m.objective {
        cols[*v].push(("obj".into(), *c));
    }
    for (r, name) in m.rows.iter().zip(&row_names) {
        for (v, c) in &r.terms {
            cols[*v].push((name.clone(), *c));
        }
    }
    out.push_str("COLUMNS\n");
    let mut in_int = false;
    for (v, entries) in m.vars.iter().zip(&cols) {
        if v.integer != in_int {
            let _ = writeln!(out, " MARKER 'MARKER' '{}'", if v.integer { "INTORG" } else { "INTEND" });
            in_int = v.integer;
        }
        let name = clean(&v.name);
        if entries.is_empty() {
            let _ = writeln!(out, " {name} obj 0");
        }
        for (row, c) in entries {
            let _ = writeln!(out, " {name} {row} {}", num(*c));
        }
    }
    if in_int {
        out.push_str(" MARKER 'MARKER' 'INTEND'\n");
    }
    out.push_str("RHS\n");
    for (r, name) in m.rows.iter().zip(&row_names) {
        if r.rhs != 0.0 {
            let _ = writeln!(out, " rhs {name} {}", num(r.rhs));
        }
    }
    out.push_str("BOUNDS\n");
    for v in &m.vars {
        let name = clean(&v.name);
        if v.lo == v.hi {
            let _ = writeln!(out, " FX bnd {name} {}", num(v.lo));
            continue;
        }
        match (v.lo.is_finite(), v.hi.is_finite()) {
            (false, false) => {
                let _ = writeln!(out, " FR bnd {name}");
            }
            (true, _) | (_, true) => {
                if v.lo.is_finite() {
                    let _ = writeln!(out, " LO bnd {name} {}", num(v.lo));
                } else {
                    let _ = writeln!(out, " MI bnd {name}");
                }
                if v.hi.is_finite() {
                    let _ = writeln!(out, " UP bnd {name} {}", num(v.hi));
                } else {
                    let _ = writeln!(out, " PL bnd {name}");
                }
            }
        }
    }
    out.push_str("ENDATA\n");
    out
}
