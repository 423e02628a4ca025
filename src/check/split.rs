//! Validation of split points κ and τ values, from a `split` declaration or from the
//! command line (Lemma 2's preconditions).

use super::fragment::Class;
use super::{Limits, Spec};
use crate::diagnostics::{codes, Diagnostic};
use crate::ir::Interval;
use crate::syntax::span::Span;

/// A number as given, with where it was given.
#[derive(Debug, Clone, Copy)]
pub struct Given {
    pub value: f64,
    pub span: Span,
}

/// Validated split points 0 = κ₀ < … < κ_l = L and one τ per progress conjunct
/// (in conjunct order).
#[derive(Debug, Clone, PartialEq)]
pub struct SplitPlan {
    pub points: Vec<u32>,
    pub tau: Vec<u32>,
}

impl SplitPlan {
    pub fn segments(&self) -> impl Iterator<Item = Interval> + '_ {
        self.points.windows(2).map(|w| Interval::new(w[0], w[1]))
    }
}

/// The default τ for a progress window c: ⌈c/2⌉, which splits the window across the
/// boundary as evenly as whole steps allow (3 for the case study's c = 5).
pub fn default_tau(c: u32) -> u32 {
    c.div_ceil(2)
}

/// The syntactic separation of `[a,b]` at `points`: pieces cut at every κ strictly
/// inside the interval, each with the index of the segment that holds it (the one
/// where the piece starts; a point piece at κ_z goes to segment z+1).
pub fn pieces(i: Interval, points: &[u32]) -> Vec<(usize, Interval)> {
    let segments = points.len() - 1;
    let mut cuts: Vec<u32> = vec![i.a];
    cuts.extend(points.iter().copied().filter(|k| *k > i.a && *k < i.b));
    cuts.push(i.b);
    let mut out = Vec::new();
    for w in cuts.windows(2) {
        let (p, q) = (w[0], w[1]);
        let z = points.windows(2).position(|s| s[0] <= p && p < s[1]).unwrap_or(segments - 1);
        out.push((z, Interval::new(p, q)));
    }
    if i.a == i.b {
        out.truncate(1);
    }
    out
}

/// Segments in which a progress conjunct G[a,b] F[0,c] γ has a piece or a carry-in.
pub fn progress_segments(i: Interval, c: u32, points: &[u32]) -> Vec<usize> {
    let mut zs = Vec::new();
    for (z, piece) in pieces(i, points) {
        zs.push(z);
        if piece.b + c > points[z + 1] && z + 1 < points.len() - 1 {
            zs.push(z + 1);
        }
    }
    zs.dedup();
    zs
}

fn whole(g: &Given, what: &str, limits: &Limits) -> Result<u32, Diagnostic> {
    let v = g.value;
    if v < 0.0 || v.fract() != 0.0 {
        let code = if v < 0.0 { codes::INTERVAL_NEGATIVE } else { codes::INTERVAL_NOT_INTEGER };
        return Err(Diagnostic::new(code, g.span, format!("{what} {v} is not a whole number of steps")).label("must be 0, 1, 2, …"));
    }
    if v > limits.max_horizon as f64 {
        return Err(Diagnostic::new(codes::HORIZON_LIMIT, g.span, format!("{what} {v} exceeds the horizon limit of {} steps", limits.max_horizon)));
    }
    Ok(v as u32)
}

/// Validate split points and τ values for a spec in the fragment. `at` is where the
/// request came from (the declaration, or the spec's name for command-line flags).
pub fn validate(spec: &Spec, points: &[Given], tau: &[Given], at: Span, limits: &Limits) -> Result<SplitPlan, Vec<Diagnostic>> {
    let mut errs = Vec::new();
    let l = spec.length;
    if points.len() < 2 {
        return Err(vec![Diagnostic::new(codes::SPLIT_TOO_FEW_POINTS, at, format!("a split needs at least two points, 0 and L = {l}"))
            .label(format!("{} point(s) given", points.len()))
            .help(format!("write e.g. `split {} at 0, {l};` (one segment) or more points between", spec.name))]);
    }
    let mut ks = Vec::new();
    for g in points {
        match whole(g, "split point", limits) {
            Ok(k) => ks.push(k),
            Err(d) => errs.push(d),
        }
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    if ks[0] != 0 {
        errs.push(Diagnostic::new(codes::SPLIT_NOT_FROM_ZERO, points[0].span, format!("split points must start at 0, not {}", ks[0])).label("first point").help("κ₀ = 0: the first segment starts where the spec does"));
    }
    for w in 0..ks.len() - 1 {
        if ks[w + 1] <= ks[w] {
            errs.push(
                Diagnostic::new(codes::SPLIT_NOT_INCREASING, points[w + 1].span, format!("split points must increase strictly: {} follows {}", ks[w + 1], ks[w]))
                    .label("not greater than the point before")
                    .with_secondary(points[w].span, "previous point"),
            );
        }
    }
    let last = *ks.last().expect("two points");
    if last != l {
        errs.push(
            Diagnostic::new(codes::SPLIT_WRONG_END, points[points.len() - 1].span, format!("the last split point must be the spec's length L = {l}, not {last}"))
                .label("last point")
                .with_secondary(spec.name_span, format!("`{}` has length {l}", spec.name))
                .help(format!("end the split points with {l}")),
        );
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    // One τ for all progress conjuncts, one each, or the default.
    let progress: Vec<(usize, Interval, u32)> = spec
        .conjuncts
        .iter()
        .enumerate()
        .filter_map(|(n, c)| match &c.class {
            Class::Progress { interval, c, .. } => Some((n, *interval, *c)),
            _ => None,
        })
        .collect();
    let mut taus = Vec::new();
    if !tau.is_empty() && tau.len() != 1 && tau.len() != progress.len() {
        errs.push(
            Diagnostic::new(codes::SPLIT_BAD_TAU, tau[0].span.to(tau[tau.len() - 1].span), format!("{} τ values given for {} progress conjuncts", tau.len(), progress.len()))
                .label("give one τ for all, or one per progress conjunct in order"),
        );
        return Err(errs);
    }
    for (j, (n, _, c)) in progress.iter().enumerate() {
        let t = match tau.len() {
            0 => default_tau(*c),
            1 => match whole(&tau[0], "τ", limits) {
                Ok(t) => t,
                Err(d) => return Err(vec![d]),
            },
            _ => match whole(&tau[j], "τ", limits) {
                Ok(t) => t,
                Err(d) => return Err(vec![d]),
            },
        };
        if t > *c {
            let g = if tau.len() == 1 { &tau[0] } else { &tau[j] };
            errs.push(
                Diagnostic::new(codes::SPLIT_BAD_TAU, g.span, format!("τ = {t} is outside 0..{c}"))
                    .label("too large for this progress conjunct")
                    .with_secondary(spec.conjuncts[*n].formula.span, format!("F[0,{c}] here: τ must lie in 0..{c}")),
            );
        }
        taus.push(t);
    }
    // Lemma 2: every segment a progress conjunct lives in is at least its c long.
    for (n, i, c) in &progress {
        for z in progress_segments(*i, *c, &ks) {
            let (k0, k1) = (ks[z], ks[z + 1]);
            if k1 - k0 < *c {
                errs.push(
                    Diagnostic::new(codes::SPLIT_SEGMENT_TOO_SHORT, points[z].span.to(points[z + 1].span), format!("segment [{k0},{k1}] is {} steps long, shorter than the window c = {c} of a progress conjunct in it", k1 - k0))
                        .label("this segment")
                        .with_secondary(spec.conjuncts[*n].formula.span, format!("needs segments of at least {c} steps"))
                        .help("move the split points apart: each segment must be at least as long as the F[0,c] windows in it (Lemma 2)"),
                );
            }
        }
    }
    if errs.is_empty() {
        Ok(SplitPlan { points: ks, tau: taus })
    } else {
        Err(errs)
    }
}
