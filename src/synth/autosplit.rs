//! Automatic split points: `--kappa auto`, and what modular synthesis uses when a
//! fragment spec has no `split` declaration.
//!
//! Candidates are the splits the paper's conditions allow: points 0 = κ₀ < … <
//! κ_l = L on whole steps, every segment a progress conjunct lives in at least its
//! window c long (Lemma 2), τ as given or ⌈c/2⌉ per progress conjunct, and every
//! target keeping a piece in some segment (eq. 9 clips each target piece to end in
//! its segment; a target with no piece left would make the split unsatisfiable).
//! A mission without progress conjuncts has no segment shorter than the steps
//! the model needs to first meet a target ([`reach_steps`]).
//!
//! Each candidate is priced without solving anything, by the MILP modular
//! synthesis builds first for each segment (its pieces and its target pieces, as
//! [`super::segment_encoding`]), counted by the real encoder:
//! 1. the largest number of binaries in any segment (branching is exponential in
//!    them), smallest first;
//! 2. then the number of segments (each is a solver call and a greedy commitment
//!    of the end state), fewest first;
//! 3. then the largest number of rows in any segment.
//!
//! The encoder's size does not depend on the start state (the reachable-set
//! bounds only set big-M values), so a segment's price is a function of its two
//! end points, and the best split is found exactly by two passes of dynamic
//! programming over the split points (the smallest largest-binaries, then the
//! fewest segments under it), not by enumerating splits. Growing a segment only
//! adds to its pieces, except for the carry-outs it no longer needs, so from each
//! point the search stops at the first segment that, even without its
//! carry-outs, is dearer than a split already known. Pieces are priced once per
//! shape, so a mission of repeated conjuncts costs little more to split than one
//! copy.
//!
//! A target that the cheapest split leaves without a piece gets a window
//! \[s, s+c\] kept free of points (the s whose window holds the fewest of that
//! split's points; s itself too unless s = a, as no target piece starts at a
//! split point at b) and the search runs again: the result is always a candidate,
//! but in that case not necessarily the cheapest one.

use std::collections::HashMap;

use super::encode::{self, Objective};
use crate::check::model::Dynamics;
use crate::check::{FragmentSpec, Limits, Model, Plant, Shape, SplitPlan, SplitRequest};
use crate::diagnostics::{codes, Diagnostic};
use crate::ir::{print, Affine};
use crate::lower::{self, Piece, Role};

/// The size of a segment's MILP, as the search weighs it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, serde::Serialize)]
pub struct Cost {
    /// Binary variables.
    pub binaries: usize,
    /// Rows.
    pub rows: usize,
}

impl Cost {
    fn plus(self, o: Cost) -> Cost {
        Cost { binaries: self.binaries + o.binaries, rows: self.rows + o.rows }
    }

    fn minus(self, o: Cost) -> Cost {
        Cost { binaries: self.binaries.saturating_sub(o.binaries), rows: self.rows.saturating_sub(o.rows) }
    }
}

/// One segment of a priced split.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SegmentCost {
    /// κ_{z−1}.
    pub start: u32,
    /// κ_z.
    pub end: u32,
    /// Its MILP's size.
    pub cost: Cost,
}

/// A split priced for the explanation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Candidate {
    /// Where it comes from: `chosen`, `declared`, `one segment`, `4 equal segments`.
    pub label: String,
    /// κ₀, …, κ_l.
    pub points: Vec<u32>,
    /// Its segments' costs, or why it is not a candidate.
    pub priced: Result<Vec<SegmentCost>, String>,
}

impl Candidate {
    /// The largest binaries and rows over its segments.
    pub fn largest(&self) -> Option<Cost> {
        let segs = self.priced.as_ref().ok()?;
        Some(Cost { binaries: segs.iter().map(|s| s.cost.binaries).max()?, rows: segs.iter().map(|s| s.cost.rows).max()? })
    }
}

/// The split chosen, with what the choice was based on.
#[derive(Debug, Clone)]
pub struct AutoSplit {
    /// The split, validated.
    pub plan: SplitPlan,
    /// The chosen split's segments and their costs.
    pub segments: Vec<SegmentCost>,
    /// How many (start, end) segments the search priced.
    pub segments_priced: usize,
}

impl AutoSplit {
    /// The largest binaries and rows over the chosen segments.
    pub fn largest(&self) -> Cost {
        Cost { binaries: self.segments.iter().map(|s| s.cost.binaries).max().unwrap_or(0), rows: self.segments.iter().map(|s| s.cost.rows).max().unwrap_or(0) }
    }

    /// `0,15,30,45 τ 3`: the plan as the reports show it.
    pub fn describe(&self) -> String {
        describe(&self.plan)
    }
}

/// `0,15,30,45 τ 3` (τ listed once when all agree, none without progress conjuncts).
pub fn describe(plan: &SplitPlan) -> String {
    let points = plan.points().iter().map(u32::to_string).collect::<Vec<_>>().join(",");
    let tau = plan.tau();
    match tau.first() {
        None => points,
        Some(t) if tau.iter().all(|x| x == t) => format!("{points} τ {t}"),
        Some(_) => format!("{points} τ {}", tau.iter().map(u32::to_string).collect::<Vec<_>>().join(",")),
    }
}

/// Prices segments of one fragment spec.
pub struct Pricer<'a> {
    fragment: &'a FragmentSpec<'a>,
    plant: Plant<'a>,
    objective: Objective,
    tau: Vec<u32>,
    length: u32,
    /// Per conjunct: the index of its γ among the distinct γ of the spec.
    gamma: Vec<usize>,
    pieces: HashMap<(usize, u8, u32, u32, u32), Cost>,
    base: HashMap<u32, Cost>,
    segments: HashMap<(u32, u32), Option<Priced>>,
    /// The shortest segment allowed besides Lemma 2 ([`reach_steps`]).
    min_len: u32,
}

/// A segment's cost, and the binaries of its carry-outs: what it can lose by
/// growing (a longer segment has every other piece at least as large, but a
/// progress window that then fits needs no carry-out).
#[derive(Debug, Clone, Copy)]
struct Priced {
    cost: Cost,
    carry_out: usize,
}

/// What the pricer needs of a model: its dynamics, or x' = x when it has none
/// (the formula's part of the MILP does not depend on the dynamics), and a start
/// state (the encoding's size does not depend on it).
pub struct PricingModel {
    dynamics: Dynamics,
    start: Vec<f64>,
}

impl PricingModel {
    /// The pricing model of `model`.
    pub fn new(model: &Model) -> PricingModel {
        let n = model.states.len();
        let width = n + model.inputs.len();
        let identity = || Dynamics {
            rows: (0..n)
                .map(|i| {
                    let mut a = Affine::constant(width, 0.0);
                    a.coeffs[i] = 1.0;
                    a
                })
                .collect(),
        };
        PricingModel { dynamics: model.dynamics.clone().unwrap_or_else(identity), start: model.init.clone().unwrap_or_else(|| vec![0.0; n]) }
    }
}

impl<'a> Pricer<'a> {
    /// A pricer for `fragment` with τ as given (`tau`: none, one, or one per
    /// progress conjunct), MILPs with `objective`. Fails when τ is invalid.
    pub fn new(fragment: &'a FragmentSpec<'a>, model: &'a Model, pricing: &'a PricingModel, tau: Option<&[f64]>, objective: Objective, limits: &Limits) -> Result<Pricer<'a>, Vec<Diagnostic>> {
        let spec = fragment.spec();
        let given = |v: &[f64]| v.iter().map(|x| crate::check::split::Given { value: *x, span: spec.name_span }).collect::<Vec<_>>();
        let one = given(&[0.0, spec.length as f64]);
        // τ resolved by the same rules as a declaration: validate the one-segment split.
        let request = SplitRequest { points: one, tau: tau.map(given).unwrap_or_default(), at: spec.name_span };
        let tau = crate::check::split::validate(fragment, &request, limits)?.tau().to_vec();
        let mut ids: HashMap<String, usize> = HashMap::new();
        let gamma = fragment
            .conjuncts()
            .iter()
            .map(|c| {
                // An until's pieces depend on φ as well as ψ.
                let key = match c.phi {
                    Some(phi) => format!("{} U {}", print::body(phi, &model.states), print::body(c.gamma, &model.states)),
                    None => print::body(c.gamma, &model.states),
                };
                let next = ids.len();
                *ids.entry(key).or_insert(next)
            })
            .collect();
        let plant = Plant { model, dynamics: &pricing.dynamics, init: &pricing.start };
        let min_len = reach_steps(fragment, model).min(spec.length);
        Ok(Pricer { fragment, plant, objective, tau, length: spec.length, gamma, pieces: HashMap::new(), base: HashMap::new(), segments: HashMap::new(), min_len })
    }

    /// τ per progress conjunct, as every priced split uses it.
    pub fn tau(&self) -> &[u32] {
        &self.tau
    }

    /// How many distinct segments have been priced.
    pub fn segments_priced(&self) -> usize {
        self.segments.len()
    }

    /// The dynamics, input and objective part of a segment of `steps` steps.
    fn base(&mut self, steps: u32) -> Cost {
        if let Some(c) = self.base.get(&steps) {
            return *c;
        }
        let size = encode::encode(&self.plant, &[], 0, steps as usize, self.plant.init, self.objective, 0.0).model.size();
        let cost = Cost { binaries: size.binaries, rows: size.constraints };
        self.base.insert(steps, cost);
        cost
    }

    /// What one piece adds to the MILP of a segment ending at `end`. The encoding
    /// is time-invariant, so the price depends on the piece's shape, its γ, its
    /// interval's length and how far the segment runs past its start.
    fn piece(&mut self, piece: &Piece, end: u32) -> Cost {
        let conjunct = &self.fragment.conjuncts()[piece.conjunct];
        let (shape, c) = match (piece.role, conjunct.shape) {
            (Role::Safety, _) => (0, 0),
            (Role::Progress, _) => (1, conjunct.reach()),
            (Role::CarryIn | Role::CarryOut, _) => (2, 0),
            (Role::Target, Shape::Target { c }) => (3, c),
            (Role::Target, Shape::BoundedTarget { length }) => (4, length),
            (Role::Target, _) => (3, 0),
            (Role::Pending, _) => (5, 0),
            (Role::Response, _) => (6, conjunct.window()),
        };
        let (p, q) = (piece.interval.a, piece.interval.b);
        let key = (self.gamma[piece.conjunct], shape, c, q - p, end.saturating_sub(p));
        if let Some(cost) = self.pieces.get(&key) {
            return *cost;
        }
        let steps = end.saturating_sub(p);
        let size = encode::encode(&self.plant, &[&piece.formula], p as usize, (p + steps) as usize, self.plant.init, self.objective, 0.0).model.size();
        let cost = Cost { binaries: size.binaries, rows: size.constraints }.minus(self.base(steps));
        self.pieces.insert(key, cost);
        cost
    }

    /// Lemma 2 for the segment \[j,k\]: at least c (c + ℓ with a body of
    /// length ℓ) long for every progress conjunct with a piece or a carry-in in
    /// it (its complete interval \[a, b+c+ℓ\] reaches into the segment's interior).
    fn allowed(&self, j: u32, k: u32) -> bool {
        k - j >= self.min_len
            && self.fragment.progress().all(|p| {
            let lives = p.interval.a < k && p.interval.b + p.reach() > j;
            !lives || k - j >= p.reach()
        })
    }

    /// The cost of the segment \[j,k\] in any split where j and k are neighbouring
    /// points, or `None` when Lemma 2 forbids such a segment.
    pub fn segment(&mut self, j: u32, k: u32) -> Option<Cost> {
        self.priced(j, k).map(|p| p.cost)
    }

    fn priced(&mut self, j: u32, k: u32) -> Option<Priced> {
        if let Some(c) = self.segments.get(&(j, k)) {
            return *c;
        }
        let priced = self.allowed(j, k).then(|| self.price(j, k));
        self.segments.insert((j, k), priced);
        priced
    }

    fn price(&mut self, j: u32, k: u32) -> Priced {
        let seg = lower::complete_segment(self.fragment, j, k, &self.tau);
        let pieces: Vec<Piece> = seg.pieces.iter().chain(seg.targets.iter().flatten()).chain(seg.pending.iter().flatten()).cloned().collect();
        let mut priced = Priced { cost: self.base(k - j), carry_out: 0 };
        for p in &pieces {
            let c = self.piece(p, k);
            priced.cost = priced.cost.plus(c);
            if p.role == Role::CarryOut {
                priced.carry_out += c.binaries;
            }
        }
        priced
    }

    /// The costs of a split's segments, or why it is not a candidate.
    pub fn price_split(&mut self, points: &[u32]) -> Result<Vec<SegmentCost>, String> {
        let out = self.price_segments(points)?;
        if let Some(t) = self.unserved_target(points) {
            let c = &self.fragment.conjuncts()[t];
            return Err(format!("the target `F[{},{}] G[0,{}] …` has no piece left in any segment", c.interval.a, c.interval.b, c.window()));
        }
        Ok(out)
    }

    /// The costs of a split's segments if Lemma 2 allows them, whether or not
    /// every target keeps a piece.
    pub fn price_segments(&mut self, points: &[u32]) -> Result<Vec<SegmentCost>, String> {
        let mut out = Vec::new();
        for w in points.windows(2) {
            match self.segment(w[0], w[1]) {
                Some(cost) => out.push(SegmentCost { start: w[0], end: w[1], cost }),
                None if w[1] - w[0] < self.min_len => {
                    return Err(format!("segment [{},{}] is shorter than the {} steps the model needs to reach a target", w[0], w[1], self.min_len))
                }
                None => return Err(format!("segment [{},{}] is shorter than a progress window in it (Lemma 2)", w[0], w[1])),
            }
        }
        Ok(out)
    }

    /// The first target conjunct that keeps no piece in any segment of the
    /// complete split at `points` (which must satisfy Lemma 2).
    fn unserved_target(&self, points: &[u32]) -> Option<usize> {
        let split = lower::complete(self.fragment, &SplitPlan::unvalidated(points.to_vec(), self.tau.clone()));
        (0..split.target_conjuncts.len()).find(|t| split.segments.iter().all(|s| s.targets[*t].is_none())).map(|t| split.target_conjuncts[t])
    }
}

/// For a mission with targets and no progress conjunct: the fewest steps in
/// which the model can first meet a target from its initial state, as far as
/// interval bounds on the reachable states tell (a lower bound: the boxes
/// over-approximate), and 1 otherwise. Modular synthesis moves toward a target
/// only in a segment that holds a piece of it, from where the segment starts:
/// one-step segments of a reach-avoid mission (the cheapest, with no binaries)
/// never get there, and the coarsening then merges them one pair at a time.
/// Segments at least this long can each hold the way to a target. (Progress
/// windows set their own segment lengths, by Lemma 2.)
pub fn reach_steps(fragment: &FragmentSpec<'_>, model: &Model) -> u32 {
    let (Some(dynamics), Some(init), None) = (&model.dynamics, &model.init, fragment.progress().next()) else { return 1 };
    let plant = Plant { model, dynamics, init };
    let start: Vec<(f64, f64)> = init.iter().map(|v| (*v, *v)).collect();
    let boxes = encode::reachable_box(&plant, &start, fragment.spec().length as usize);
    let earliest = |c: &crate::check::FragmentConjunct<'_>| -> Option<u32> {
        // γ must be possible at every step it is held; a bounded body (temporal,
        // read from its witness on) is judged at its witness, and done ℓ later.
        let (hold, checked) = match c.shape {
            Shape::BoundedTarget { length } => (length, 0),
            _ => (c.window(), c.window()),
        };
        (c.interval.a..=c.interval.b).find(|s| (*s..=s + checked).all(|t| possible_at(c.gamma, true, &boxes, t as usize))).map(|s| s + hold)
    };
    fragment.targets().filter_map(earliest).min().unwrap_or(1).max(1)
}

/// `f` may hold at step `t` of a trajectory whose states lie in `boxes` (one
/// per step): temporal-free parts by [`possible`] in the step's box, `G` and
/// `F` over their windows' boxes; false only when it holds on no such
/// trajectory. (The body of a target `F[a,b] (G[0,5] A | G[0,5] B)` is possible
/// at t only where A or B can be held for the six steps from t.)
fn possible_at(f: &crate::ir::Formula, pos: bool, boxes: &[Vec<(f64, f64)>], t: usize) -> bool {
    use crate::ir::Kind;
    let Some(b) = boxes.get(t) else { return false };
    let window = |i: crate::ir::Interval| (t + i.a as usize..=t + i.b as usize).take_while(|s| *s < boxes.len());
    match (&f.kind, pos) {
        _ if f.is_boolean() => possible(f, pos, b),
        (Kind::Not(g), _) => possible_at(g, !pos, boxes, t),
        (Kind::And(gs), true) | (Kind::Or(gs), false) => gs.iter().all(|g| possible_at(g, pos, boxes, t)),
        (Kind::Or(gs), true) | (Kind::And(gs), false) => gs.iter().any(|g| possible_at(g, pos, boxes, t)),
        (Kind::Always(i, g), true) | (Kind::Eventually(i, g), false) => window(*i).all(|s| possible_at(g, pos, boxes, s)),
        (Kind::Eventually(i, g), true) | (Kind::Always(i, g), false) => window(*i).any(|s| possible_at(g, pos, boxes, s)),
        // Until and the past: assume it may hold.
        _ => true,
    }
}

/// `f` (temporal-free) may hold somewhere in the box `b`, by interval
/// arithmetic: false only when it holds nowhere in it.
fn possible(f: &crate::ir::Formula, pos: bool, b: &[(f64, f64)]) -> bool {
    use crate::ir::Kind;
    match (&f.kind, pos) {
        (Kind::True, p) | (Kind::False, p) => p == matches!(f.kind, Kind::True),
        (Kind::Pred(p), _) => {
            let (lo, hi) = p.coeffs.iter().zip(b).fold((p.constant, p.constant), |(lo, hi), (c, (a, z))| (lo + (c * a).min(c * z), hi + (c * a).max(c * z)));
            if pos {
                hi >= 0.0
            } else {
                lo < 0.0
            }
        }
        (Kind::Not(g), _) => possible(g, !pos, b),
        (Kind::And(gs), true) | (Kind::Or(gs), false) => gs.iter().all(|g| possible(g, pos, b)),
        (Kind::Or(gs), true) | (Kind::And(gs), false) => gs.iter().any(|g| possible(g, pos, b)),
        // Not in a γ; assume it may hold.
        _ => true,
    }
}

/// Best known way to reach a point in the search.
#[derive(Clone, Copy)]
struct Reach {
    /// The largest binaries so far (pass 1), or (segments, largest rows) (pass 2).
    key: (usize, usize),
    from: u32,
}

/// The split of `fragment` chosen by the cost above, with `tau` as given.
/// `model` is the spec's model (sized with x' = x when it has no dynamics).
pub fn choose(fragment: &FragmentSpec<'_>, model: &Model, tau: Option<&[f64]>, objective: Objective, limits: &Limits) -> Result<AutoSplit, Vec<Diagnostic>> {
    let pricing = PricingModel::new(model);
    let mut pricer = Pricer::new(fragment, model, &pricing, tau, objective, limits)?;
    let l = fragment.spec().length;
    let step = fragment.progress().map(|p| p.reach()).max().unwrap_or(0).max(pricer.min_len).max(1);
    // Points a target needs free, added when a found split leaves a target out.
    let mut forbidden = vec![false; l as usize + 1];
    let points = loop {
        let points = search(&mut pricer, &forbidden, step);
        let Some(t) = pricer.unserved_target(&points) else { break points };
        // Keep a window [s, s+c] of the target free of points (and s itself
        // unless s = a: no target piece starts at a split point at b), choosing
        // the s whose window holds the fewest points of the split found. Then
        // the segment holding [s, s+c] keeps a piece.
        let c = &fragment.conjuncts()[t];
        let (a, b, hold) = (c.interval.a, c.interval.b, c.window());
        let window = |s: u32| if s > a { s..s + hold } else { s + 1..s + hold };
        let inside = |s: u32| points.iter().filter(|k| window(s).contains(k)).count();
        let s = (a..=b).min_by_key(|s| inside(*s)).unwrap_or(a);
        let before = forbidden.iter().filter(|f| **f).count();
        window(s).filter(|k| *k > 0 && *k < l).for_each(|k| forbidden[k as usize] = true);
        if forbidden.iter().filter(|f| **f).count() == before {
            // Nothing left to forbid: one segment keeps every target.
            break vec![0, l];
        }
    };
    let segments = pricer.price_split(&points).map_err(|why| vec![internal(fragment, &why)])?;
    let spec = fragment.spec();
    let given: Vec<_> = points.iter().map(|k| crate::check::split::Given { value: *k as f64, span: spec.name_span }).collect();
    let tau_given: Vec<_> = pricer.tau().iter().map(|t| crate::check::split::Given { value: *t as f64, span: spec.name_span }).collect();
    let request = SplitRequest { points: given, tau: tau_given, at: spec.name_span };
    // The search keeps to the conditions `validate` checks; checking again makes
    // a disagreement an internal error rather than an unsound split.
    let plan = crate::check::split::validate(fragment, &request, limits).map_err(|errs| vec![internal(fragment, &errs.iter().map(|d| d.message.clone()).collect::<Vec<_>>().join("; "))])?;
    Ok(AutoSplit { plan, segments, segments_priced: pricer.segments_priced() })
}

/// Other splits of `fragment` priced like [`choose`]'s, for `--explain`: the
/// declared split, one segment, and equal segments (1, 2, 3, 4, 6, 8, … of them,
/// down to the longest progress window), leaving out `chosen`.
pub fn alternatives(fragment: &FragmentSpec<'_>, model: &Model, chosen: &SplitPlan, objective: Objective, limits: &Limits) -> Vec<Candidate> {
    let pricing = PricingModel::new(model);
    let tau: Vec<f64> = chosen.tau().iter().map(|t| *t as f64).collect();
    let Ok(mut pricer) = Pricer::new(fragment, model, &pricing, Some(tau.as_slice()).filter(|t| !t.is_empty()), objective, limits) else { return Vec::new() };
    let spec = fragment.spec();
    let l = spec.length;
    let step = fragment.progress().map(|p| p.reach()).max().unwrap_or(0).max(pricer.min_len).max(1);
    let mut out = Vec::new();
    if let Some(declared) = &spec.split {
        out.push(Candidate { label: "declared".into(), points: declared.points().to_vec(), priced: pricer.price_split(declared.points()) });
    }
    for n in equal_counts(l, step) {
        let points: Vec<u32> = (0..=n).map(|z| ((z as u64 * l as u64 + n as u64 / 2) / n as u64) as u32).collect();
        let label = if n == 1 { "one segment".to_string() } else { format!("{n} equal segments") };
        if points != chosen.points() {
            out.push(Candidate { label, points: points.clone(), priced: pricer.price_split(&points) });
        }
    }
    out
}

/// Numbers of equal segments shown for comparison: 1, 2, 3, 4, 6, 8, 12, … up to
/// segments of the longest progress window.
fn equal_counts(l: u32, step: u32) -> Vec<u32> {
    let most = (l / step).max(1);
    let mut out = Vec::new();
    let mut n = 1u32;
    while n <= most && out.len() < 12 {
        out.push(n);
        n = if n < 4 { n + 1 } else if n.is_power_of_two() { n / 2 * 3 } else { n / 3 * 4 };
    }
    out
}

fn internal(fragment: &FragmentSpec<'_>, why: &str) -> Diagnostic {
    Diagnostic::new(codes::INTERNAL, fragment.spec().name_span, format!("the automatic split of `{}` is invalid: {why}", fragment.spec().name)).label("please report this with the spec")
}

/// The best split avoiding `forbidden` points: the smallest largest-binaries
/// (pass 1), then under it the fewest segments and smallest largest-rows (pass 2).
fn search(pricer: &mut Pricer<'_>, forbidden: &[bool], step: u32) -> Vec<u32> {
    let l = pricer.length;
    // A split known in advance bounds every useful segment: points at least
    // `step` (the longest progress window) apart satisfy Lemma 2.
    let greedy = greedy(l, step, forbidden);
    let scan = greedy.windows(2).filter_map(|w| pricer.segment(w[0], w[1])).map(|c| c.binaries).max().unwrap_or(0);
    let first = pass(pricer, forbidden, scan, scan, |reach, cost| (reach.0.max(cost.binaries), 0));
    let Some(best) = first[l as usize].map(|r| r.key.0) else { return greedy };
    // One segment is the fewest; when it is no dearer, the second pass is moot.
    if pricer.segment(0, l).is_some_and(|c| c.binaries <= best) {
        return vec![0, l];
    }
    let second = pass(pricer, forbidden, scan, best, |reach, cost| (reach.0 + 1, reach.1.max(cost.rows)));
    if second[l as usize].is_none() {
        return greedy;
    }
    let mut points = vec![l];
    let mut k = l;
    while let Some(r) = second[k as usize].filter(|_| k > 0) {
        points.push(r.from);
        k = r.from;
    }
    points.reverse();
    points
}

/// One dynamic-programming pass over the points 0..=L in order: `extend` gives
/// the key of a path extended by a segment. Segments with more than `usable`
/// binaries are not used; from each point the scan ends at the first segment
/// that has more than `scan` binaries even without its carry-outs (every
/// longer one has at least that many).
fn pass(pricer: &mut Pricer<'_>, forbidden: &[bool], scan: usize, usable: usize, extend: impl Fn((usize, usize), Cost) -> (usize, usize)) -> Vec<Option<Reach>> {
    let l = pricer.length;
    let mut reach: Vec<Option<Reach>> = vec![None; l as usize + 1];
    reach[0] = Some(Reach { key: (0, 0), from: 0 });
    for j in 0..l {
        let Some(here) = reach[j as usize] else { continue };
        if forbidden[j as usize] {
            continue;
        }
        for k in j + 1..=l {
            if forbidden[k as usize] {
                continue;
            }
            let Some(Priced { cost, carry_out }) = pricer.priced(j, k) else { continue };
            // No longer segment from j can have fewer binaries than this one
            // without its carry-outs.
            if cost.binaries - carry_out > scan {
                break;
            }
            if cost.binaries > usable {
                continue;
            }
            let key = extend(here.key, cost);
            if reach[k as usize].is_none_or(|r| key < r.key) {
                reach[k as usize] = Some(Reach { key, from: j });
            }
        }
    }
    reach
}

/// Points from 0 at least `step` apart (the next free one each time), the last
/// segment at least `step` long: a split Lemma 2 always allows.
fn greedy(l: u32, step: u32, forbidden: &[bool]) -> Vec<u32> {
    let mut points = vec![0];
    let mut at = 0;
    loop {
        let next = (at + step..=l).find(|k| !forbidden[*k as usize] && (*k == l || l - *k >= step));
        match next {
            Some(k) if k < l => {
                points.push(k);
                at = k;
            }
            _ => {
                points.push(l);
                return points;
            }
        }
    }
}

/// Why a modular run over a split failed, as far as coarsening cares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Failure {
    /// Segment `z` (0-based) had no solution, even after backtracking.
    Segment(usize),
    /// Every segment was solved but the target conjunct with this index was not met.
    Target(usize),
}

/// The split `plan` with two neighbouring segments merged, for a modular run
/// that failed as `failure` says: the failed segment with the cheaper of its
/// neighbours, or, for an unmet target, the cheapest merge of two segments its
/// complete interval \[a, b+c\] spans (or of the segment holding it with a
/// neighbour). Returns the coarser plan and the merged segment; `None` when the
/// plan has one segment. Merging keeps every condition of the paper: segments
/// only grow, and a target piece only grows with its segment.
pub fn coarser(fragment: &FragmentSpec<'_>, model: &Model, plan: &SplitPlan, failure: Failure, objective: Objective, limits: &Limits) -> Option<(SplitPlan, (u32, u32))> {
    let points = plan.points();
    if points.len() <= 2 {
        return None;
    }
    let pricing = PricingModel::new(model);
    let tau: Vec<f64> = plan.tau().iter().map(|t| *t as f64).collect();
    let mut pricer = Pricer::new(fragment, model, &pricing, Some(&tau).filter(|t| !t.is_empty()).map(|t| t.as_slice()), objective, limits).ok()?;
    // Interior points (indices 1..len−1) whose removal is considered.
    let removable: Vec<usize> = match failure {
        Failure::Segment(z) => [z, z + 1].into_iter().filter(|i| *i >= 1 && *i + 1 < points.len()).collect(),
        Failure::Target(t) => {
            let c = fragment.conjuncts().get(t)?;
            let (a, end) = (c.interval.a, c.interval.b + c.window());
            let inside: Vec<usize> = (1..points.len() - 1).filter(|i| points[*i] > a && points[*i] < end).collect();
            if inside.is_empty() {
                // The target's window lies in one segment: merge it with a neighbour.
                let z = points.windows(2).position(|w| w[0] <= a && end <= w[1]).unwrap_or(0);
                [z, z + 1].into_iter().filter(|i| *i >= 1 && *i + 1 < points.len()).collect()
            } else {
                inside
            }
        }
    };
    let merged = |i: usize| (points[i - 1], points[i + 1]);
    let best = removable.into_iter().filter_map(|i| pricer.segment(merged(i).0, merged(i).1).map(|c| (c, i))).min()?;
    let mut kept = points.to_vec();
    kept.remove(best.1);
    let spec = fragment.spec();
    let given = |v: &[u32]| v.iter().map(|x| crate::check::split::Given { value: *x as f64, span: spec.name_span }).collect::<Vec<_>>();
    let request = SplitRequest { points: given(&kept), tau: given(plan.tau()), at: spec.name_span };
    let plan = crate::check::split::validate(fragment, &request, limits).ok()?;
    Some((plan, merged(best.1)))
}

/// Where the points of a split come from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Points<'a> {
    /// The file's `split` declaration; without one, `missing` decides.
    Declared,
    /// Chosen by [`choose`].
    Auto,
    /// Given by the caller (the command line's `--kappa`, a binding's argument).
    Given(&'a [f64]),
}

/// What to do when neither the caller nor the file gives split points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Missing {
    /// Choose them automatically (modular synthesis, `compile`).
    Choose,
    /// Report E0410 (operations where a split is optional or shown).
    Refuse,
}

/// A split plan, and the automatic choice behind it when there was one.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The plan, validated.
    pub plan: SplitPlan,
    /// How it was chosen, when it was chosen automatically.
    pub auto: Option<AutoSplit>,
}

/// The split plan of `fragment` an operation uses: `points` and `tau` given by
/// the caller override the file's declaration (`tau` alone keeps the declared
/// points); [`Points::Auto`], or no points anywhere with [`Missing::Choose`],
/// chooses them. An automatic choice is priced for `objective`. A failure
/// names whether the caller's values (`from_flags`) or the file are at fault.
pub fn plan(fragment: &FragmentSpec<'_>, model: &Model, points: Points<'_>, tau: Option<&[f64]>, missing: Missing, objective: Objective, limits: &Limits) -> Result<Planned, crate::check::split::PlanError> {
    let declared = fragment.spec().split_request.is_some();
    let auto = match points {
        Points::Auto => true,
        Points::Declared => !declared && missing == Missing::Choose,
        Points::Given(_) => false,
    };
    if auto {
        return choose(fragment, model, tau, objective, limits)
            .map(|chosen| Planned { plan: chosen.plan.clone(), auto: Some(chosen) })
            .map_err(|diagnostics| crate::check::split::PlanError { diagnostics, from_flags: tau.is_some() });
    }
    let kappa = match points {
        Points::Given(k) => Some(k),
        _ => None,
    };
    crate::check::split::plan(fragment, kappa, tau, limits).map(|plan| Planned { plan, auto: None })
}
