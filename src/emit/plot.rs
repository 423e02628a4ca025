//! `stlc synth --plot`: the regions and the trajectory in the plane of the first two
//! states, coloured by segment, and each state over time with the regions' bands
//! (as Fig. 1–2 of the paper).

use std::fmt::Write;

use crate::check::{Program, Spec};
use crate::ir::{Formula, Kind};
use crate::synth::Trajectory;

const SEGMENT_COLOURS: &[&str] = &["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2"];
const REGION_COLOURS: &[&str] = &["#e45756", "#f2cf5b", "#54a24b", "#4c78a8", "#b279a2", "#9d755d", "#72b7b2", "#ff9da6"];

/// Per-state [lo, hi] of a conjunction of single-variable bounds; `None` when the
/// region is not such a box.
pub fn box_bounds(f: &Formula, n: usize) -> Option<Vec<(f64, f64)>> {
    let mut b = vec![(f64::NEG_INFINITY, f64::INFINITY); n];
    fn walk(f: &Formula, b: &mut [(f64, f64)]) -> bool {
        match &f.kind {
            Kind::And(items) => items.iter().all(|g| walk(g, b)),
            Kind::True => true,
            Kind::Pred(p) => {
                let nz: Vec<usize> = (0..p.coeffs.len()).filter(|i| p.coeffs[*i] != 0.0).collect();
                let [i] = nz[..] else { return false };
                let bound = -p.constant / p.coeffs[i];
                if p.coeffs[i] > 0.0 {
                    b[i].0 = b[i].0.max(bound);
                } else {
                    b[i].1 = b[i].1.min(bound);
                }
                true
            }
            _ => false,
        }
    }
    walk(f, &mut b).then_some(b)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

pub fn svg(program: &Program, spec: &Spec, traj: &Trajectory) -> String {
    let model = program.model_of(spec);
    let n = model.states.len();
    let regions: Vec<(&str, Vec<(f64, f64)>)> = program
        .regions
        .iter()
        .filter(|r| r.model == spec.model)
        .filter_map(|r| box_bounds(&r.formula, n).map(|b| (r.name.as_str(), b)))
        .collect();
    // Data ranges: trajectory and finite region bounds.
    let range = |i: usize| {
        let mut lo = traj.states.iter().map(|x| x[i]).fold(f64::INFINITY, f64::min);
        let mut hi = traj.states.iter().map(|x| x[i]).fold(f64::NEG_INFINITY, f64::max);
        for (_, b) in &regions {
            if b[i].0.is_finite() {
                lo = lo.min(b[i].0);
            }
            if b[i].1.is_finite() {
                hi = hi.max(b[i].1);
            }
        }
        let pad = ((hi - lo) * 0.05).max(0.5);
        (lo - pad, hi + pad)
    };
    let ranges: Vec<(f64, f64)> = (0..n).map(range).collect();
    let panel = 360.0;
    let time_h = 150.0;
    let plane = n >= 2;
    let width = if plane { 2.0 * panel + 190.0 } else { panel + 100.0 };
    let height = 60.0 + (n as f64) * (time_h + 30.0);
    let height = height.max(if plane { panel + 100.0 } else { 0.0 });
    let mut out = String::new();
    let _ = writeln!(out, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" font-family="sans-serif" font-size="12">"#);
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(out, r#"<text x="10" y="20" font-size="14">spec {} — {} steps, segments coloured</text>"#, escape(&spec.name), traj.inputs.len());
    let fill = |k: usize| REGION_COLOURS[k % REGION_COLOURS.len()];
    let seg = |z: usize| SEGMENT_COLOURS[z % SEGMENT_COLOURS.len()];
    let clampf = |v: f64, (lo, hi): (f64, f64)| v.clamp(lo, hi);
    let mut left_w = 0.0;
    if plane {
        let (ox, oy) = (50.0, 40.0);
        let (xr, yr) = (ranges[0], ranges[1]);
        let sx = |v: f64| ox + (v - xr.0) / (xr.1 - xr.0) * panel;
        let sy = |v: f64| oy + panel - (v - yr.0) / (yr.1 - yr.0) * panel;
        let _ = writeln!(out, r##"<rect x="{ox}" y="{oy}" width="{panel}" height="{panel}" fill="none" stroke="#999"/>"##);
        for (k, (name, b)) in regions.iter().enumerate() {
            let (x0, x1) = (clampf(b[0].0, xr), clampf(b[0].1, xr));
            let (y0, y1) = (clampf(b[1].0, yr), clampf(b[1].1, yr));
            let _ = writeln!(
                out,
                r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}" fill-opacity="0.18" stroke="{}"><title>{}</title></rect>"#,
                sx(x0), sy(y1), sx(x1) - sx(x0), sy(y0) - sy(y1), fill(k), fill(k), escape(name)
            );
            let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}" fill="{}">{}</text>"#, sx(x0) + 3.0, sy(y1) + 13.0, fill(k), escape(name));
        }
        for t in 0..traj.inputs.len() {
            let (a, b) = (&traj.states[t], &traj.states[t + 1]);
            let _ = writeln!(out, r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="2"/>"#, sx(a[0]), sy(a[1]), sx(b[0]), sy(b[1]), seg(traj.segment[t + 1]));
        }
        for (t, x) in traj.states.iter().enumerate() {
            let _ = writeln!(out, r#"<circle cx="{:.1}" cy="{:.1}" r="2.5" fill="{}"><title>k={t}: ({:.3}, {:.3})</title></circle>"#, sx(x[0]), sy(x[1]), seg(traj.segment[t]), x[0], x[1]);
        }
        let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#, ox + panel / 2.0, oy + panel + 20.0, escape(&model.states[0]));
        let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" transform="rotate(-90 {:.1} {:.1})">{}</text>"#, ox - 20.0, oy + panel / 2.0, ox - 20.0, oy + panel / 2.0, escape(&model.states[1]));
        left_w = panel + 90.0;
    }
    // Each state over time.
    let steps = traj.states.len().saturating_sub(1).max(1) as f64;
    for i in 0..n {
        let (ox, oy) = (left_w + 50.0, 40.0 + i as f64 * (time_h + 30.0));
        let r = ranges[i];
        let sx = |t: f64| ox + t / steps * panel;
        let sy = |v: f64| oy + time_h - (v - r.0) / (r.1 - r.0) * time_h;
        let _ = writeln!(out, r##"<rect x="{ox}" y="{oy}" width="{panel}" height="{time_h}" fill="none" stroke="#999"/>"##);
        for (k, (name, b)) in regions.iter().enumerate() {
            if !(b[i].0.is_finite() || b[i].1.is_finite()) {
                continue;
            }
            let (lo, hi) = (clampf(b[i].0, r), clampf(b[i].1, r));
            let _ = writeln!(out, r#"<rect x="{ox}" y="{:.1}" width="{panel}" height="{:.1}" fill="{}" fill-opacity="0.12"><title>{}</title></rect>"#, sy(hi), sy(lo) - sy(hi), fill(k), escape(name));
        }
        for t in 0..traj.inputs.len() {
            let _ = writeln!(
                out,
                r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="2"/>"#,
                sx(t as f64), sy(traj.states[t][i]), sx(t as f64 + 1.0), sy(traj.states[t + 1][i]), seg(traj.segment[t + 1])
            );
        }
        let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}">{} over time (0..{})</text>"#, ox, oy - 5.0, escape(&model.states[i]), steps);
    }
    out.push_str("</svg>\n");
    out
}
