//! Validation of split points κ and τ values, from a `split` declaration or from the
//! command line (Lemma 2's preconditions).

use super::fragment::FragmentSpec;
use super::Limits;
use crate::diagnostics::{codes, Diagnostic};
use crate::ir::Interval;
use crate::span::Span;

/// A number as given, with where it was given.
#[derive(Debug, Clone, Copy)]
pub struct Given {
    /// The number.
    pub value: f64,
    /// Where it was written (for flags: the spec's name).
    pub span: Span,
}

/// Validated split points 0 = κ₀ < … < κ_l = L and one τ per progress conjunct
/// (in conjunct order). Made only by [`validate`], so a plan in hand satisfies
/// Lemma 2's preconditions for the spec it was validated against.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitPlan {
    points: Vec<u32>,
    tau: Vec<u32>,
}

impl SplitPlan {
    /// The split points κ₀ = 0 < … < κ_l = L.
    pub fn points(&self) -> &[u32] {
        &self.points
    }

    /// One τ per progress conjunct, in conjunct order.
    pub fn tau(&self) -> &[u32] {
        &self.tau
    }

    /// The segments [κ_z, κ_{z+1}].
    pub fn segments(&self) -> impl Iterator<Item = Interval> + '_ {
        self.points.windows(2).map(|w| Interval::new(w[0], w[1]))
    }

    /// A plan that has not been validated, for sizing one hypothetical segment of
    /// a split being searched for (`synth::autosplit`); never handed to synthesis.
    /// The caller guarantees what lowering needs: increasing points from 0 and,
    /// around the segment sized, segments at least as long as the progress windows
    /// in them.
    pub(crate) fn unvalidated(points: Vec<u32>, tau: Vec<u32>) -> SplitPlan {
        SplitPlan { points, tau }
    }
}

/// Split points and τ values as the user gave them, before validation: a `split`
/// declaration, or `--kappa`/`--tau` (then `at` is the spec's name).
#[derive(Debug, Clone)]
pub struct SplitRequest {
    /// κ₀, …, κ_l.
    pub points: Vec<Given>,
    /// τ values: none (the default), one for all, or one per progress conjunct.
    pub tau: Vec<Given>,
    /// Where the request was made.
    pub at: Span,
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
    // `points` increase strictly: binary searches keep this O(log κ) per
    // piece, which a spec of many conjuncts and many segments needs.
    let segments = points.len() - 1;
    let first = points.partition_point(|k| *k <= i.a);
    let inside = &points[first..points.partition_point(|k| *k < i.b).max(first)];
    let mut cuts: Vec<u32> = Vec::with_capacity(inside.len() + 2);
    cuts.push(i.a);
    cuts.extend_from_slice(inside);
    cuts.push(i.b);
    let mut out = Vec::with_capacity(cuts.len() - 1);
    for w in cuts.windows(2) {
        let (p, q) = (w[0], w[1]);
        // The segment [κ_z, κ_z+1) holding p; the last one from κ_last on.
        let z = match points.partition_point(|k| *k <= p) {
            0 => segments - 1,
            at => (at - 1).min(segments - 1),
        };
        out.push((z, Interval::new(p, q)));
    }
    if i.a == i.b {
        out.truncate(1);
    }
    out
}

/// Segments in which a progress conjunct G\[a,b\] F\[0,c\] γ has a piece or a carry-in.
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

/// The checks on split points that hold whatever the spec's class: at least two
/// points, whole numbers within the horizon, from 0, strictly increasing, ending
/// at the spec's length `l`. `name` and `name_span` say which spec.
pub fn check_points(l: u32, name: &str, name_span: Span, points: &[Given], at: Span, limits: &Limits) -> Result<Vec<u32>, Vec<Diagnostic>> {
    let mut errs = Vec::new();
    if points.len() < 2 {
        return Err(vec![Diagnostic::new(codes::SPLIT_TOO_FEW_POINTS, at, format!("a split needs at least two points, 0 and L = {l}"))
            .label(format!("{} point(s) given", points.len()))
            .help(format!("write e.g. `split {name} at 0, {l};` (one segment) or more points between"))]);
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
    let last = ks[ks.len() - 1];
    if last != l {
        errs.push(
            Diagnostic::new(codes::SPLIT_WRONG_END, points[points.len() - 1].span, format!("the last split point must be the spec's length L = {l}, not {last}"))
                .label("last point")
                .with_secondary(name_span, format!("`{name}` has length {l}"))
                .help(format!("end the split points with {l}")),
        );
    }
    if errs.is_empty() {
        Ok(ks)
    } else {
        Err(errs)
    }
}

/// Validate a split request for a spec in the fragment: the point checks, τ within
/// 0..c for each progress conjunct, and every segment a progress conjunct lives in
/// at least its window c long (Lemma 2).
pub fn validate(fragment: &FragmentSpec<'_>, request: &SplitRequest, limits: &Limits) -> Result<SplitPlan, Vec<Diagnostic>> {
    let spec = fragment.spec();
    let (points, tau) = (&request.points, &request.tau);
    let ks = check_points(spec.length, &spec.name, spec.name_span, points, request.at, limits)?;
    let mut errs = Vec::new();
    // One τ for all progress conjuncts, one each, or the default.
    // (span, interval, c, ℓ): τ lies in 0..=c − ℓ (ℓ = 0 for the paper's γ).
    let progress: Vec<(Span, Interval, u32, u32)> = fragment.progress().map(|p| (p.span, p.interval, p.window(), p.body_length())).collect();
    let mut taus = Vec::new();
    if !tau.is_empty() && tau.len() != 1 && tau.len() != progress.len() {
        errs.push(
            Diagnostic::new(codes::SPLIT_BAD_TAU, tau[0].span.to(tau[tau.len() - 1].span), format!("{} τ values given for {} progress conjuncts", tau.len(), progress.len()))
                .label("give one τ for all, or one per progress conjunct in order"),
        );
        return Err(errs);
    }
    for (j, (at, _, c, body)) in progress.iter().enumerate() {
        let t = match tau.len() {
            0 => default_tau(c - body),
            1 => match whole(&tau[0], "τ", limits) {
                Ok(t) => t,
                Err(d) => return Err(vec![d]),
            },
            _ => match whole(&tau[j], "τ", limits) {
                Ok(t) => t,
                Err(d) => return Err(vec![d]),
            },
        };
        let most = c - body;
        if t > most {
            let g = if tau.len() == 1 { &tau[0] } else { &tau[j] };
            let why = if *body == 0 { format!("F[0,{c}] here: τ must lie in 0..{c}") } else { format!("F[0,{c}] of a body {body} steps long here: τ must lie in 0..{most}") };
            errs.push(
                Diagnostic::new(codes::SPLIT_BAD_TAU, g.span, format!("τ = {t} is outside 0..{most}"))
                    .label("too large for this progress conjunct")
                    .with_secondary(*at, why),
            );
        }
        taus.push(t);
    }
    // Lemma 2: every segment a progress conjunct lives in is at least its c
    // long — c + ℓ with a body of length ℓ, so that no piece handed across the
    // segment's start reaches past its end (each segment's content then
    // depends on its own ends only, which the automatic split's pricing needs).
    for (at, i, c, body) in &progress {
        let need = c + body;
        for z in progress_segments(*i, need, &ks) {
            let (k0, k1) = (ks[z], ks[z + 1]);
            if k1 - k0 < need {
                let window = if *body == 0 { format!("the window c = {c}") } else { format!("c + ℓ = {need} (window {c}, body {body} steps)") };
                errs.push(
                    Diagnostic::new(codes::SPLIT_SEGMENT_TOO_SHORT, points[z].span.to(points[z + 1].span), format!("segment [{k0},{k1}] is {} steps long, shorter than {window} of a progress conjunct in it", k1 - k0))
                        .label("this segment")
                        .with_secondary(*at, format!("needs segments of at least {need} steps"))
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

/// Why no split plan could be made for an operation.
#[derive(Debug)]
pub struct PlanError {
    /// What is wrong, with spans into the file (flags point at the spec's name).
    pub diagnostics: Vec<Diagnostic>,
    /// The fault is in the command line (a usage error), not in the file.
    pub from_flags: bool,
}

/// The split plan an operation on `fragment` uses: `--kappa`/`--tau` values
/// (`kappa`, `tau`) override the file's `split` declaration; either alone keeps
/// the other from the declaration.
pub fn plan(fragment: &FragmentSpec<'_>, kappa: Option<&[f64]>, tau: Option<&[f64]>, limits: &Limits) -> Result<SplitPlan, PlanError> {
    let spec = fragment.spec();
    let declared = spec.split_request.as_ref();
    if kappa.is_none() && tau.is_none() {
        if let Some(plan) = &spec.split {
            return Ok(plan.clone());
        }
    }
    let from_flags = |v: &[f64]| v.iter().map(|x| Given { value: *x, span: spec.name_span }).collect::<Vec<_>>();
    let points = match (kappa, declared) {
        (Some(k), _) => from_flags(k),
        (None, Some(d)) => d.points.clone(),
        (None, None) => {
            return Err(PlanError {
                diagnostics: vec![Diagnostic::new(codes::SPLIT_MISSING, spec.name_span, format!("no split points for spec `{}`", spec.name))
                    .label("this spec has no `split` declaration")
                    .help_asking(format!("declare `split {} at 0, …, {};` or give the split points 0, …, {}", spec.name, spec.length, spec.length), crate::diagnostics::Setting::SplitPoints)],
                from_flags: true,
            })
        }
    };
    let flags_used = kappa.is_some() || tau.is_some();
    let tau = match (tau, declared) {
        (Some(t), _) => from_flags(t),
        (None, Some(d)) => d.tau.clone(),
        (None, None) => Vec::new(),
    };
    let request = SplitRequest { points, tau, at: declared.map_or(spec.name_span, |d| d.at) };
    validate(fragment, &request, limits).map_err(|errs| PlanError {
        diagnostics: if flags_used { errs.into_iter().map(|d| Diagnostic { message: format!("{} (from the command line)", d.message), ..d }).collect() } else { errs },
        from_flags: flags_used,
    })
}
