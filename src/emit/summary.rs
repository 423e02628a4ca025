//! `stlc check`'s summary of each spec: its conjuncts with class and complete
//! interval, the length L, and the split if one is declared.

use std::fmt::Write;

use crate::check::{Class, Program};
use crate::ir::print;

/// `stlc check`'s text summary of every spec of `program`.
pub fn check_summary(program: &Program) -> String {
    let mut out = String::new();
    for spec in &program.specs {
        let model = program.model_of(spec);
        let names = &model.states;
        let fragment = if spec.in_fragment() {
            format!("in the fragment: {}", spec.class_counts())
        } else {
            match spec.alternatives().len() {
                0 => "outside the fragment".to_string(),
                1 => "outside the fragment; its disjunctions make 1 alternative in it (modular synthesis tries it)".to_string(),
                n => format!("outside the fragment; its disjunctions make {n} alternatives in it (modular synthesis tries each)"),
            }
        };
        let _ = writeln!(out, "spec {} for {}: L = {}, {}", spec.name, model.name, model.steps_in_time(spec.length), fragment);
        let texts: Vec<String> = spec.conjuncts.iter().map(|c| print::body(&c.formula, names)).collect();
        let width = texts.iter().map(|t| t.chars().count()).max().unwrap_or(0);
        for (c, text) in spec.conjuncts.iter().zip(&texts) {
            let i = c.complete_interval();
            let _ = write!(out, "  {:<9} {:<width$}  complete [{},{}]", c.kind_name(), text, i.a, i.b);
            if let Class::General { reason } = &c.class {
                let _ = write!(out, "  ({reason})");
            }
            out.push('\n');
        }
        if let Some(plan) = &spec.split {
            let points: Vec<String> = plan.points().iter().map(|k| k.to_string()).collect();
            let tau: Vec<String> = plan.tau().iter().map(|k| k.to_string()).collect();
            let _ = write!(out, "  split at {}", points.join(", "));
            if !tau.is_empty() {
                let _ = write!(out, "; tau {}", tau.join(", "));
            }
            out.push('\n');
        }
    }
    out
}
