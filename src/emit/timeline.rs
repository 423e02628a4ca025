//! `stlc split --emit svg`: a Gantt chart of every conjunct's syntactic interval
//! (solid) and complete interval (pale extension), before and after the split, with
//! the split points κ as vertical lines — the picture of why the split is
//! conservative.

use std::fmt::Write;

use crate::check::{Class, Program, Spec};
use crate::ir::{print, Formula, Interval, Kind};
use crate::lower::{Form, SplitForm};
use crate::semantics::support;

const ROW: f64 = 22.0;
const CHAR: f64 = 7.2;
const PALETTE: &[&str] = &["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2"];

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The outer (syntactic) interval of a piece: the interval of its top operator.
fn outer(f: &Formula) -> Interval {
    match &f.kind {
        Kind::Always(i, _) | Kind::Eventually(i, _) | Kind::Until(_, i, _) => *i,
        _ => Interval::new(0, 0),
    }
}

struct Row {
    label: String,
    syntactic: Option<Interval>,
    complete: Option<Interval>,
    colour: &'static str,
    heading: bool,
}

/// The timeline of `split` of `spec` as SVG.
pub fn svg(program: &Program, spec: &Spec, split: &SplitForm) -> String {
    let names = &program.model_of(spec).states;
    let mut rows = Vec::new();
    rows.push(Row { label: format!("spec {} (L = {})", spec.name, spec.length), syntactic: None, complete: None, colour: "#333", heading: true });
    for c in &spec.conjuncts {
        let syntactic = match &c.class {
            Class::Safety { interval, .. } | Class::Progress { interval, .. } | Class::Target { interval, .. } | Class::BoundedTarget { interval, .. } | Class::Until { interval, .. } | Class::Response { interval, .. } => Some(*interval),
            Class::General { .. } => None,
        };
        rows.push(Row {
            label: format!("{}  {}", c.kind_name(), print::body(&c.formula, names)),
            syntactic,
            complete: Some(c.complete_interval()),
            colour: "#555",
            heading: false,
        });
    }
    let form = if split.form == Form::Complete { "complete split" } else { "syntactic separation" };
    for (z, s) in split.segments.iter().enumerate() {
        let colour = PALETTE[z % PALETTE.len()];
        rows.push(Row { label: format!("segment {} [{}, {}] ({form})", z + 1, s.start, s.end), syntactic: None, complete: None, colour, heading: true });
        for p in &s.pieces {
            rows.push(Row { label: print::formula(&p.formula, names), syntactic: Some(outer(&p.formula)), complete: Some(support(&p.formula)), colour, heading: false });
        }
        for t in &s.targets {
            match t {
                Some(p) => rows.push(Row {
                    label: format!("target  {}", print::formula(&p.formula, names)),
                    syntactic: Some(outer(&p.formula)),
                    complete: Some(support(&p.formula)),
                    colour,
                    heading: false,
                }),
                None => rows.push(Row { label: "target  false".into(), syntactic: None, complete: None, colour, heading: false }),
            }
        }
        for p in s.pending.iter().flatten() {
            rows.push(Row { label: format!("pending  {}", print::formula(&p.formula, names)), syntactic: Some(outer(&p.formula)), complete: Some(support(&p.formula)), colour, heading: false });
        }
    }
    let label_w = rows.iter().map(|r| r.label.chars().count()).max().unwrap_or(10) as f64 * CHAR + 20.0;
    let chart_w = 640.0;
    let (left, top) = (label_w + 10.0, 40.0);
    let legend_h = 22.0 * split.segments.len().div_ceil(4) as f64 + 10.0;
    let axis_y = top + rows.len() as f64 * ROW + 5.0;
    let height = axis_y + 62.0 + legend_h;
    let width = left + chart_w + 40.0;
    let horizon = spec.length.max(1) as f64;
    let x = |t: u32| left + t as f64 / horizon * chart_w;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="monospace" font-size="12">"#
    );
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(out, "<title>Split of {} at {:?}</title>", escape(&spec.name), split.plan.points());
    // Time axis: grid, ticks and label below the rows.
    let (tick, ticks) = super::axis::ticks(0.0, spec.length as f64, 12);
    let _ = writeln!(out, r##"<line x1="{:.1}" y1="{axis_y:.1}" x2="{:.1}" y2="{axis_y:.1}" stroke="#888"/>"##, x(0), x(spec.length));
    for v in ticks {
        let t = v as u32;
        let _ = writeln!(out, r##"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="#eee"/>"##, x(t), top - 5.0, axis_y);
        let _ = writeln!(out, r##"<line x1="{0:.1}" y1="{axis_y:.1}" x2="{0:.1}" y2="{1:.1}" stroke="#888"/>"##, x(t), axis_y + 4.0);
        let _ = writeln!(out, r##"<text x="{:.1}" y="{:.1}" text-anchor="middle" fill="#444">{}</text>"##, x(t), axis_y + 16.0, super::axis::label(v, tick));
    }
    let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">time step k</text>"#, left + chart_w / 2.0, axis_y + 32.0);
    // Legend: one swatch per segment.
    for (z, seg) in split.segments.iter().enumerate() {
        let (lx, ly) = (left + (z % 4) as f64 * 190.0, axis_y + 52.0 + (z / 4) as f64 * 22.0);
        let _ = writeln!(out, r#"<rect x="{lx:.1}" y="{:.1}" width="18" height="10" fill="{}"/>"#, ly - 9.0, PALETTE[z % PALETTE.len()]);
        let _ = writeln!(out, r#"<text x="{:.1}" y="{ly:.1}">segment {} [{}, {}]</text>"#, lx + 24.0, z + 1, seg.start, seg.end);
    }
    let _ = writeln!(out, r##"<text x="{left:.1}" y="{:.1}" fill="#555">solid: syntactic interval   pale: complete interval   dashed: split points κ</text>"##, axis_y + 40.0 + legend_h);
    for k in split.plan.points() {
        let _ = writeln!(out, r##"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="#000" stroke-dasharray="4 3"/>"##, x(*k), top - 18.0, axis_y);
        let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">κ={k}</text>"#, x(*k), top - 22.0);
    }
    for (n, r) in rows.iter().enumerate() {
        let y = top + n as f64 * ROW;
        let weight = if r.heading { r#" font-weight="bold""# } else { "" };
        let _ = writeln!(out, r#"<text x="8" y="{:.1}" fill="{}"{weight}>{}</text>"#, y + 15.0, r.colour, escape(&r.label));
        if let Some(c) = r.complete {
            let _ = writeln!(
                out,
                r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}" fill-opacity="0.25"><title>complete [{},{}]</title></rect>"#,
                x(c.a),
                y + 4.0,
                (x(c.b) - x(c.a)).max(2.0),
                ROW - 8.0,
                r.colour,
                c.a,
                c.b
            );
        }
        if let Some(s) = r.syntactic {
            let _ = writeln!(
                out,
                r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}"><title>syntactic [{},{}]</title></rect>"#,
                x(s.a),
                y + 7.0,
                (x(s.b) - x(s.a)).max(2.0),
                ROW - 14.0,
                r.colour,
                s.a,
                s.b
            );
        }
    }
    out.push_str("</svg>\n");
    out
}
