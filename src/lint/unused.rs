//! W0001: a region or formula that no spec reaches.

use std::collections::{HashMap, HashSet};

use crate::diagnostics::{codes, Diagnostic};
use crate::syntax::ast::{self, FormulaKind};

fn references<'a>(f: &'a ast::Formula, out: &mut Vec<&'a str>) {
    if let FormulaKind::Name(n) = &f.kind {
        out.push(n);
    }
    for c in f.children() {
        references(c, out);
    }
}

pub fn check(file: &ast::File) -> Vec<Diagnostic> {
    let mut defs: HashMap<&str, (&ast::Definition, &'static str)> = HashMap::new();
    let mut roots = Vec::new();
    for item in &file.items {
        match item {
            ast::Item::Region(d) => {
                defs.entry(&d.name.node).or_insert((d, "region"));
            }
            ast::Item::Formula(d) => {
                defs.entry(&d.name.node).or_insert((d, "formula"));
            }
            ast::Item::Spec(s) => references(&s.body, &mut roots),
            _ => {}
        }
    }
    let mut used: HashSet<&str> = HashSet::new();
    while let Some(name) = roots.pop() {
        if used.insert(name) {
            if let Some((d, _)) = defs.get(name) {
                references(&d.body, &mut roots);
            }
        }
    }
    let mut out = Vec::new();
    for item in &file.items {
        if let ast::Item::Region(d) | ast::Item::Formula(d) = item {
            if !used.contains(d.name.node.as_str()) {
                let kind = defs.get(d.name.node.as_str()).map_or("definition", |(_, k)| k);
                out.push(
                    Diagnostic::new(codes::UNUSED, d.name.span, format!("{kind} `{}` is never used", d.name.node))
                        .label("no spec refers to this, directly or through other definitions")
                        .help("remove it, or use it in a spec"),
                );
            }
        }
    }
    out
}
