//! A split as `.stl` text (one spec per segment and per target piece, parseable by
//! stlc), as JSON/YAML data, with the schema documented in `docs/cli.md`.

use std::collections::BTreeSet;
use std::fmt::Write;

use serde::Serialize;

use crate::check::{Program, Spec};
use crate::ir::{print, Formula};
use crate::lower::{Form, SplitForm};
use crate::syntax::{ast, printer};

/// A split as data: the JSON/YAML schema of `docs/cli.md`.
#[derive(Serialize)]
pub struct SplitDoc {
    /// The spec split.
    pub spec: String,
    /// Its model.
    pub model: String,
    /// Syntactic or complete.
    pub form: Form,
    /// L(φ).
    pub length: u32,
    /// κ₀, …, κ_l.
    pub kappa: Vec<u32>,
    /// τ per progress conjunct.
    pub tau: Vec<u32>,
    /// The segments.
    pub segments: Vec<SegmentDoc>,
}

/// One segment of a [`SplitDoc`].
#[derive(Serialize)]
pub struct SegmentDoc {
    /// 1-based.
    pub index: usize,
    /// κ_{z−1}.
    pub start: u32,
    /// κ_z.
    pub end: u32,
    /// φ̄_z: all must hold (canonical one-line text).
    pub formulas: Vec<String>,
    /// The target piece of this segment (canonical text, or `false`); `null` when
    /// the spec has no target. With several targets: the first.
    pub target: Option<String>,
    /// One entry per target conjunct, in order (canonical text or `false`).
    pub targets: Vec<String>,
    /// One entry per target conjunct: what the segment holds while that target
    /// is still to be met later (an until's `G[κ_{z−1}, κ_z] φ`), or `null`.
    pub pending: Vec<Option<String>>,
}

/// The data of `split` of `spec`.
pub fn document(program: &Program, spec: &Spec, split: &SplitForm) -> SplitDoc {
    let names = &program.model_of(spec).states;
    let segments = split
        .segments
        .iter()
        .enumerate()
        .map(|(z, s)| {
            let targets: Vec<String> =
                s.targets.iter().map(|t| t.as_ref().map_or("false".to_string(), |p| print::formula(&p.formula, names))).collect();
            SegmentDoc {
                index: z + 1,
                start: s.start,
                end: s.end,
                formulas: s.pieces.iter().map(|p| print::formula(&p.formula, names)).collect(),
                target: targets.first().cloned(),
                targets,
                pending: s.pending.iter().map(|t| t.as_ref().map(|p| print::formula(&p.formula, names))).collect(),
            }
        })
        .collect();
    SplitDoc {
        spec: spec.name.clone(),
        model: program.model_of(spec).name.clone(),
        form: split.form,
        length: spec.length,
        kappa: split.plan.points().to_vec(),
        tau: split.plan.tau().to_vec(),
        segments,
    }
}

/// `doc` as pretty JSON.
pub fn json(doc: &SplitDoc) -> String {
    serde_json::to_string_pretty(doc).unwrap_or_default() + "\n"
}

/// `doc` as YAML.
pub fn yaml(doc: &SplitDoc) -> String {
    serde_norway::to_string(doc).unwrap_or_default()
}

fn names_in(f: &Formula, out: &mut BTreeSet<String>) {
    if let Some(n) = &f.name {
        out.insert(n.clone());
    }
    f.children().into_iter().for_each(|c| names_in(c, out));
}

fn ast_names<'a>(f: &'a ast::Formula, out: &mut Vec<&'a str>) {
    if let ast::FormulaKind::Name(n) = &f.kind {
        out.push(n);
    }
    f.children().into_iter().for_each(|c| ast_names(c, out));
}

/// The split as a `.stl` file: the spec's model and the definitions the pieces use
/// (canonical), then `spec NAME_z` per segment and `spec NAME_z_target` per target
/// piece that is not `false`, all in absolute time.
pub fn text(file: &ast::File, program: &Program, spec: &Spec, split: &SplitForm, source_name: &str) -> String {
    let model = program.model_of(spec);
    let mut used = BTreeSet::new();
    for s in &split.segments {
        s.pieces.iter().for_each(|p| names_in(&p.formula, &mut used));
        s.targets.iter().chain(&s.pending).flatten().for_each(|p| names_in(&p.formula, &mut used));
    }
    // Close over the definitions' own references.
    let defs: Vec<&ast::Definition> = file.items.iter().filter_map(|i| if let ast::Item::Region(d) | ast::Item::Formula(d) = i { Some(d) } else { None }).collect();
    let mut stack: Vec<String> = used.iter().cloned().collect();
    while let Some(n) = stack.pop() {
        if let Some(d) = defs.iter().find(|d| d.name.node == n) {
            let mut refs = Vec::new();
            ast_names(&d.body, &mut refs);
            for r in refs {
                if used.insert(r.to_string()) {
                    stack.push(r.to_string());
                }
            }
        }
    }
    let kept = ast::File {
        items: file
            .items
            .iter()
            .filter(|i| match i {
                ast::Item::Model(m) => m.name.node == model.name,
                ast::Item::Region(d) | ast::Item::Formula(d) => used.contains(&d.name.node),
                _ => false,
            })
            .cloned()
            .collect(),
    };
    let form = match split.form {
        Form::Syntactic => "Syntactic timing separation",
        Form::Complete => "Complete split",
    };
    let kappa: Vec<String> = split.plan.points().iter().map(|k| k.to_string()).collect();
    let tau: Vec<String> = split.plan.tau().iter().map(|k| k.to_string()).collect();
    let mut out = String::new();
    let _ = writeln!(out, "// {form} of spec `{}` from {source_name}", spec.name);
    let _ = writeln!(out, "// at {}{}; all times absolute.", kappa.join(", "), if tau.is_empty() { String::new() } else { format!(", tau {}", tau.join(", ")) });
    let _ = writeln!(out, "// {} holds when every {}_z holds and, for each target, one {}_z_target does.", if split.form == Form::Complete { "The split (and so the spec)" } else { "The spec" }, spec.name, spec.name);
    if split.segments.iter().any(|s| s.pending.iter().any(Option::is_some)) {
        let _ = writeln!(out, "// An until's {}_z_target counts when every earlier segment held its _pending.", spec.name);
    }
    out.push('\n');
    out.push_str(&printer::file(&kept));
    for (z, s) in split.segments.iter().enumerate() {
        let z1 = z + 1;
        let body: Vec<String> = s.pieces.iter().map(|p| print::formula(&p.formula, &model.states)).collect();
        let _ = writeln!(out, "\n// Segment {z1}: [{}, {}]", s.start, s.end);
        if body.is_empty() {
            let _ = writeln!(out, "spec {}_{z1} for {} = true;", spec.name, model.name);
        } else {
            let _ = writeln!(out, "spec {}_{z1} for {} =\n      {};", spec.name, model.name, body.join("\n    & "));
        }
        for (t, target) in s.targets.iter().enumerate() {
            let suffix = if s.targets.len() > 1 { format!("_target{}", t + 1) } else { "_target".to_string() };
            match target {
                Some(p) => {
                    let _ = writeln!(out, "spec {}_{z1}{suffix} for {} = {};", spec.name, model.name, print::formula(&p.formula, &model.states));
                }
                None => {
                    let _ = writeln!(out, "// {}_{z1}{suffix}: false (no piece of this target fits in the segment)", spec.name);
                }
            }
            if let Some(p) = &s.pending[t] {
                let _ = writeln!(out, "spec {}_{z1}{suffix}_pending for {} = {};", spec.name, model.name, print::formula(&p.formula, &model.states));
            }
        }
    }
    out
}
