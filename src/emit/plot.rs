//! `stlc synth --plot`: the regions and the trajectory in the plane of the first two
//! states, coloured by segment, and each state over time with the regions' bands
//! (as Fig. 1–2 of the paper).

use std::fmt::Write;

use crate::check::{Program, Spec};
use crate::ir::{Formula, Kind};
use super::axis;
use crate::synth::Trajectory;

const SEGMENT_COLOURS: &[&str] = &["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2"];
const REGION_COLOURS: &[&str] = &["#e45756", "#d4a72c", "#54a24b", "#4c78a8", "#b279a2", "#9d755d", "#72b7b2", "#ff9da6"];

/// Per-state \[lo, hi\] of a conjunction of single-variable bounds; `None` when the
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

/// A plot panel: where it is on the page and the data ranges it shows.
struct Panel {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
    xr: (f64, f64),
    yr: (f64, f64),
}

impl Panel {
    fn sx(&self, v: f64) -> f64 {
        self.x + (v - self.xr.0) / (self.xr.1 - self.xr.0) * self.w
    }

    fn sy(&self, v: f64) -> f64 {
        self.y + self.h - (v - self.yr.0) / (self.yr.1 - self.yr.0) * self.h
    }

    /// Frame, grid, numeric ticks on both axes and the axis labels.
    fn axes(&self, out: &mut String, x_label: &str, y_label: &str) {
        let _ = writeln!(out, r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="#888"/>"##, self.x, self.y, self.w, self.h);
        let (xstep, xs) = axis::ticks(self.xr.0, self.xr.1, 8);
        for v in xs {
            let px = self.sx(v);
            let _ = writeln!(out, r##"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{:.1}" stroke="#eee"/>"##, self.y, self.y + self.h);
            let _ = writeln!(out, r##"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{:.1}" stroke="#888"/>"##, self.y + self.h, self.y + self.h + 4.0);
            let _ = writeln!(out, r##"<text x="{px:.1}" y="{:.1}" text-anchor="middle" fill="#444">{}</text>"##, self.y + self.h + 16.0, axis::label(v, xstep));
        }
        let (ystep, ys) = axis::ticks(self.yr.0, self.yr.1, 6);
        for v in ys {
            let py = self.sy(v);
            let _ = writeln!(out, r##"<line x1="{:.1}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#eee"/>"##, self.x, self.x + self.w);
            let _ = writeln!(out, r##"<line x1="{:.1}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#888"/>"##, self.x - 4.0, self.x);
            let _ = writeln!(out, r##"<text x="{:.1}" y="{:.1}" text-anchor="end" fill="#444">{}</text>"##, self.x - 7.0, py + 4.0, axis::label(v, ystep));
        }
        let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#, self.x + self.w / 2.0, self.y + self.h + 34.0, axis::escape(x_label));
        let (lx, ly) = (self.x - 44.0, self.y + self.h / 2.0);
        let _ = writeln!(out, r#"<text x="{lx:.1}" y="{ly:.1}" text-anchor="middle" transform="rotate(-90 {lx:.1} {ly:.1})">{}</text>"#, axis::escape(y_label));
    }
}

/// The steps \[first, last\] of each segment of a trajectory, in order.
fn segment_spans(traj: &Trajectory) -> Vec<(usize, usize, usize)> {
    let mut spans: Vec<(usize, usize, usize)> = Vec::new();
    for (t, z) in traj.segment.iter().enumerate().skip(1) {
        match spans.last_mut() {
            Some(last) if last.0 == *z => last.2 = t,
            _ => spans.push((*z, t - 1, t)),
        }
    }
    spans
}

/// Label positions for items wanted at heights `ys` (sorted by the caller's
/// order), moved apart to at least `gap` and kept within \[lo, hi\].
fn spread(ys: &[f64], gap: f64, lo: f64, hi: f64) -> Vec<f64> {
    let mut order: Vec<usize> = (0..ys.len()).collect();
    order.sort_by(|a, b| ys[*a].total_cmp(&ys[*b]));
    let mut placed = vec![0.0; ys.len()];
    let mut next = lo;
    for i in order.iter().copied() {
        let y = ys[i].max(next);
        placed[i] = y;
        next = y + gap;
    }
    // Pushed past the bottom: shift the run back up.
    let overflow = order.last().map_or(0.0, |i| placed[*i] - hi);
    if overflow > 0.0 {
        placed.iter_mut().for_each(|y| *y -= overflow);
    }
    placed
}

/// The trajectory plot: the plane of the first two states with the regions and
/// the trajectory coloured by segment, a legend of segments and regions (outside
/// the data), and every state over time with the regions' bands, labelled at the
/// right of each panel. Axes have numeric ticks; time is in steps.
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
    let steps = traj.states.len().saturating_sub(1).max(1) as f64;
    let spans = segment_spans(traj);
    let fill = |k: usize| REGION_COLOURS[k % REGION_COLOURS.len()];
    let seg = |z: usize| SEGMENT_COLOURS[z % SEGMENT_COLOURS.len()];
    let clampf = |v: f64, (lo, hi): (f64, f64)| v.clamp(lo, hi);
    let (plane_size, time_w, time_h) = (360.0, 420.0, 150.0);
    let plane = n >= 2;
    let legend_rows = spans.len() + regions.len() + 2;
    let (plane_x, top) = (80.0, 50.0);
    let legend_x = if plane { plane_x + plane_size + 24.0 } else { 20.0 };
    let legend_w = 190.0;
    let time_x = legend_x + legend_w + 70.0;
    let label_w = 110.0;
    let width = time_x + time_w + label_w;
    let time_block = n as f64 * (time_h + 60.0);
    let height = top + time_block.max(if plane { plane_size + 60.0 } else { 0.0 }).max(legend_rows as f64 * 18.0 + 20.0) + 10.0;
    let mut out = String::new();
    let _ = writeln!(out, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="12">"#);
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(out, r#"<text x="10" y="22" font-size="15">spec {} — trajectory of model {} over {} steps</text>"#, axis::escape(&spec.name), axis::escape(&model.name), traj.inputs.len());
    if plane {
        let p = Panel { x: plane_x, y: top, w: plane_size, h: plane_size, xr: ranges[0], yr: ranges[1] };
        p.axes(&mut out, &model.states[0], &model.states[1]);
        for (k, (name, b)) in regions.iter().enumerate() {
            let (x0, x1) = (clampf(b[0].0, p.xr), clampf(b[0].1, p.xr));
            let (y0, y1) = (clampf(b[1].0, p.yr), clampf(b[1].1, p.yr));
            let _ = writeln!(
                out,
                r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}" fill-opacity="0.18" stroke="{}"><title>{}</title></rect>"#,
                p.sx(x0), p.sy(y1), p.sx(x1) - p.sx(x0), p.sy(y0) - p.sy(y1), fill(k), fill(k), axis::escape(name)
            );
        }
        for t in 0..traj.inputs.len() {
            let (a, b) = (&traj.states[t], &traj.states[t + 1]);
            let _ = writeln!(out, r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="2"/>"#, p.sx(a[0]), p.sy(a[1]), p.sx(b[0]), p.sy(b[1]), seg(traj.segment[t + 1]));
        }
        for (t, x) in traj.states.iter().enumerate() {
            let _ = writeln!(out, r#"<circle cx="{:.1}" cy="{:.1}" r="2.5" fill="{}"><title>k={t}: ({:.3}, {:.3})</title></circle>"#, p.sx(x[0]), p.sy(x[1]), seg(traj.segment[t]), x[0], x[1]);
        }
        if let Some(x0) = traj.states.first() {
            let _ = writeln!(out, r##"<circle cx="{:.1}" cy="{:.1}" r="5" fill="none" stroke="#000"><title>start</title></circle>"##, p.sx(x0[0]), p.sy(x0[1]));
        }
    }
    // Legend: segments, then regions.
    let mut ly = top + 10.0;
    let _ = writeln!(out, r#"<text x="{legend_x:.1}" y="{ly:.1}" font-weight="bold">segments (steps)</text>"#);
    for (z, first, last) in &spans {
        ly += 18.0;
        let _ = writeln!(out, r#"<line x1="{legend_x:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="3"/>"#, ly - 4.0, legend_x + 22.0, ly - 4.0, seg(*z));
        let name = if spans.len() == 1 && traj.segment.iter().all(|s| *s == 0) { "whole horizon".to_string() } else { format!("segment {}", z + 1) };
        let _ = writeln!(out, r#"<text x="{:.1}" y="{ly:.1}">{name}: {first}–{last}</text>"#, legend_x + 28.0);
    }
    if !regions.is_empty() {
        ly += 26.0;
        let _ = writeln!(out, r#"<text x="{legend_x:.1}" y="{ly:.1}" font-weight="bold">regions</text>"#);
        for (k, (name, _)) in regions.iter().enumerate() {
            ly += 18.0;
            let _ = writeln!(out, r#"<rect x="{legend_x:.1}" y="{:.1}" width="22" height="11" fill="{}" fill-opacity="0.35" stroke="{}"/>"#, ly - 10.0, fill(k), fill(k));
            let _ = writeln!(out, r#"<text x="{:.1}" y="{ly:.1}">{}</text>"#, legend_x + 28.0, axis::escape(name));
        }
    }
    // Each state over time, with the regions' bands labelled at the right.
    for i in 0..n {
        let p = Panel { x: time_x, y: top + i as f64 * (time_h + 60.0), w: time_w, h: time_h, xr: (0.0, steps), yr: ranges[i] };
        let mut bands = Vec::new();
        for (k, (name, b)) in regions.iter().enumerate() {
            if !(b[i].0.is_finite() || b[i].1.is_finite()) {
                continue;
            }
            let (lo, hi) = (clampf(b[i].0, p.yr), clampf(b[i].1, p.yr));
            let _ = writeln!(out, r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}" fill-opacity="0.14"><title>{}</title></rect>"#, p.x, p.sy(hi), p.w, p.sy(lo) - p.sy(hi), fill(k), axis::escape(name));
            bands.push((k, *name, (p.sy(hi) + p.sy(lo)) / 2.0));
        }
        p.axes(&mut out, "time step k", &model.states[i]);
        for t in 0..traj.inputs.len() {
            let _ = writeln!(
                out,
                r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="2"/>"#,
                p.sx(t as f64), p.sy(traj.states[t][i]), p.sx(t as f64 + 1.0), p.sy(traj.states[t + 1][i]), seg(traj.segment[t + 1])
            );
        }
        let wanted: Vec<f64> = bands.iter().map(|b| b.2 + 4.0).collect();
        let placed = spread(&wanted, 14.0, p.y + 10.0, p.y + p.h);
        for ((k, name, _), y) in bands.iter().zip(placed) {
            let _ = writeln!(out, r#"<text x="{:.1}" y="{y:.1}" fill="{}">{}</text>"#, p.x + p.w + 8.0, fill(*k), axis::escape(name));
        }
        let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}" font-weight="bold">{} over time</text>"#, p.x, p.y - 8.0, axis::escape(&model.states[i]));
    }
    out.push_str("</svg>\n");
    out
}
