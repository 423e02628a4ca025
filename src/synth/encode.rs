//! The MILP encoding of STL over affine dynamics.
//!
//! Shape of the encoding (sound: a feasible point satisfies the formula with
//! robustness at least ρ ≥ 0):
//! - States x_t and inputs u_t are continuous, x_{t+1} = A x_t + B u_t + c, x at
//!   the first step fixed. Each x_t is bounded by an interval over-approximation of
//!   the reachable set, which also gives every big-M (no magic constant).
//! - Formulas are encoded top-down with a polarity (negations are pushed to the
//!   predicates) and a literal z meaning "this holds at t": conjunctive nodes (∧,
//!   G, and their duals under negation) pass z to their children, so conjunctions
//!   of predicates under G need no binary at all; disjunctive nodes (∨, F, U) get a
//!   binary per option, memoised by (subformula, time), so G\[a,b\] F\[0,c\] γ needs
//!   one binary per time step of γ and F\[a,b\] G\[0,c\] γ one per start time.
//! - A predicate η ≥ 0 under literal z is η(x_t) − ρ ≥ −M (1 − z), with
//!   M = ρ_max − min η over the reachable box at t.

use std::collections::HashMap;

use crate::check::Plant;
use crate::ir::{Affine, Formula, Kind};
use crate::milp::{Model, Sense};

/// What the optimiser minimises.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// Σ_t Σ_j |u_{t,j}| − weight · ρ.
    Effort {
        /// The weight w of ρ.
        weight: f64,
    },
    /// −ρ: the largest robustness margin, whatever the input effort.
    Robustness,
    /// No objective, ρ = 0: any satisfying trajectory.
    Feasibility,
}

impl Objective {
    /// The names of the objectives, as the front ends take them.
    pub const NAMES: [&'static str; 3] = ["effort", "robustness", "feasibility"];

    /// The objective named `name` (`weight` is effort's weight of ρ).
    pub fn named(name: &str, weight: f64) -> Result<Objective, String> {
        match name {
            "effort" => Ok(Objective::Effort { weight }),
            "robustness" => Ok(Objective::Robustness),
            "feasibility" => Ok(Objective::Feasibility),
            other => Err(format!("`{other}` is not an objective: one of {}", Objective::NAMES.join(", "))),
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Effort { .. } => "effort",
            Objective::Robustness => "robustness",
            Objective::Feasibility => "feasibility",
        }
    }
}

/// A built MILP with the indices of its input variables (the states follow from
/// them by simulation).
pub struct Encoding {
    /// The MILP.
    pub model: Model,
    /// `u[t - t0][j]`, for t in t0..t1.
    pub u: Vec<Vec<usize>>,
    /// A feasible point of the model (every variable, binaries included), when
    /// [`encode_with_start`] was given inputs whose trajectory satisfies the
    /// formulas: a MIP start for solvers that take one.
    pub start: Option<Vec<f64>>,
    /// What the trajectory must keep after the start state, where a margin
    /// keeps solver and simulation round-off on the right side: every predicate
    /// row, and every declared state bound. [`crate::synth`]'s polish gives
    /// each of them what margin the dynamics leave.
    pub keeps: Vec<Keep>,
}

/// A constraint of the trajectory after its start, in an [`Encoding`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Keep {
    /// The predicate row with this index (`η − ρ ≥ …`).
    Row(usize),
    /// Variable ≥ bound (a declared lower state bound).
    AtLeast(usize, f64),
    /// Variable ≤ bound (a declared upper state bound).
    AtMost(usize, f64),
}

#[derive(Clone, Copy)]
enum Lit {
    True,
    Var(usize),
}

/// Interval bounds on each state at each step from the start box `x0`, within
/// the model's declared state bounds (every MILP keeps its states in these
/// boxes, so the bounds hold on every trajectory it finds). A box may come out
/// empty (lo > hi): no trajectory keeps the bounds that long.
pub fn reachable_box(plant: &Plant<'_>, x0: &[(f64, f64)], steps: usize) -> Vec<Vec<(f64, f64)>> {
    let (dynamics, inputs) = (plant.dynamics, &plant.model.inputs);
    let n = plant.states();
    let bounds = &plant.model.state_bounds;
    let within = |b: Vec<(f64, f64)>| -> Vec<(f64, f64)> { b.into_iter().zip(bounds).map(|((lo, hi), (blo, bhi))| (lo.max(*blo), hi.min(*bhi))).collect() };
    let mut boxes = Vec::with_capacity(steps + 1);
    let mut prev = within(x0.to_vec());
    for _ in 0..steps {
        let next: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let row = &dynamics.rows[i];
                let (mut lo, mut hi) = (row.constant, row.constant);
                for (j, c) in row.coeffs.iter().enumerate() {
                    let (a, b) = if j < n { prev[j] } else { (inputs[j - n].lo, inputs[j - n].hi) };
                    lo += (c * a).min(c * b);
                    hi += (c * a).max(c * b);
                }
                (lo, hi)
            })
            .collect();
        boxes.push(std::mem::replace(&mut prev, within(next)));
    }
    boxes.push(prev);
    boxes
}

fn affine_range(p: &Affine, b: &[(f64, f64)]) -> (f64, f64) {
    let (mut lo, mut hi) = (p.constant, p.constant);
    for (c, (a, bb)) in p.coeffs.iter().zip(b) {
        lo += (c * a).min(c * bb);
        hi += (c * a).max(c * bb);
    }
    (lo, hi)
}

/// What a negated predicate's row demands of −η at least: the strictness of
/// ¬(η ≥ 0), above the solvers' feasibility tolerance (HiGHS: 10⁻⁷).
pub const STRICT_MARGIN: f64 = 1e-6;

/// How far from 0 or 1 a solver may leave a binary it calls integral (HiGHS'
/// `mip_feasibility_tolerance`, 10⁻⁶ by default).
pub const INTEGRALITY_TOLERANCE: f64 = 1e-6;

struct Builder<'a, 'f> {
    m: Model,
    t0: usize,
    t1: usize,
    x: Vec<Vec<usize>>,
    rho: usize,
    rho_max: f64,
    margin: f64,
    boxes: &'a [Vec<(f64, f64)>],
    memo: HashMap<(*const Formula, usize, bool), usize>,
    never: Option<usize>,
    /// What each disjunction's binary stands for: all of (formula, time, polarity)
    /// hold. A MIP start sets each binary from it.
    meaning: Vec<(usize, Choice<'f>)>,
    /// The predicate rows after t0 ([`Encoding::keeps`]).
    keeps: Vec<Keep>,
}

/// One option of a disjunction: every (formula, time, polarity) in it holds.
type Choice<'f> = Vec<(&'f Formula, usize, bool)>;

impl<'f> Builder<'_, 'f> {
    fn clip(&self, t: usize, a: u32, b: u32) -> std::ops::RangeInclusive<usize> {
        let lo = t + a as usize;
        let hi = (t + b as usize).min(self.t1);
        lo..=hi
    }

    /// The steps `t − b ..= t − a` that exist (none before 0): a past window.
    fn clip_past(&self, t: usize, a: u32, b: u32) -> std::ops::RangeInclusive<usize> {
        let lo = t.saturating_sub(b as usize);
        match t.checked_sub(a as usize) {
            Some(hi) => lo..=hi,
            // Before step a the window holds no step: a range that yields none.
            None => std::ops::RangeInclusive::new(1, 0),
        }
    }

    /// A row that cannot hold: the formula is unsatisfiable.
    fn infeasible(&mut self) {
        let v = *self.never.get_or_insert_with(|| self.m.var("never", 0.0, 0.0));
        self.m.row("false", vec![(v, 1.0)], Sense::Ge, 1.0);
    }

    fn forbid(&mut self, z: Lit) {
        match z {
            Lit::True => self.infeasible(),
            Lit::Var(v) => self.m.row("false_branch", vec![(v, 1.0)], Sense::Le, 0.0),
        }
    }

    fn pred(&mut self, p: &Affine, t: usize, positive: bool, z: Lit) {
        if t > self.t1 || t < self.t0 {
            // Outside the horizon: as in the reference semantics, a predicate past
            // the end of the trace does not hold.
            return self.forbid(z);
        }
        let p = if positive { p.clone() } else { p.scale(-1.0) };
        let (eta_min, _) = affine_range(&p, &self.boxes[t - self.t0]);
        let demand = self.demand(eta_min, t, positive);
        let mut terms: Vec<(usize, f64)> = p.coeffs.iter().enumerate().map(|(i, c)| (self.x[t - self.t0][i], *c)).collect();
        terms.push((self.rho, -1.0));
        if t > self.t0 {
            self.keeps.push(Keep::Row(self.m.rows.len()));
        }
        match z {
            // η − ρ ≥ demand
            Lit::True => self.m.row(format!("pred_t{t}"), terms, Sense::Ge, demand - p.constant),
            // η − ρ ≥ demand − M (1 − z)
            Lit::Var(v) => {
                let big_m = self.big_m(eta_min, demand);
                terms.push((v, -big_m));
                self.m.row(format!("pred_t{t}_b{v}"), terms, Sense::Ge, demand - big_m - p.constant);
            }
        }
    }

    /// The big-M of a predicate row whose ±η is at least `eta_min` over the
    /// reachable box: the row holds whatever the state when its binary is 0.
    fn big_m(&self, eta_min: f64, demand: f64) -> f64 {
        (self.rho_max + demand - eta_min).max(0.0)
    }

    /// What the row of a predicate at `t` (±η at least `eta_min` over the
    /// reachable box) demands of ±η beyond ρ. After the start, the run's
    /// margin: later states are simulated, and a margin keeps their round-off
    /// on the right side (the start state is a constant, so its predicates are
    /// exact). A negated predicate is strict — ¬(η ≥ 0) holds only where η < 0 —
    /// while a row can only say −η ≥ something, and an optimum presses against
    /// the boundary: it demands [`STRICT_MARGIN`], and room for a binary the
    /// solver leaves [`INTEGRALITY_TOLERANCE`] from its value, which moves a
    /// big-M row by M times that. A positive predicate gets that room too when
    /// a margin is demanded; without one it demands nothing, as a state the
    /// dynamics pin to a region's edge has no room to give.
    fn demand(&self, eta_min: f64, t: usize, positive: bool) -> f64 {
        let margin = if t > self.t0 { self.margin } else { 0.0 };
        if positive && margin == 0.0 {
            return 0.0;
        }
        if positive {
            // A run that demands a margin (the retry after round-off) gets it
            // whatever the solver does with its binaries.
            return margin + 2.0 * INTEGRALITY_TOLERANCE * self.big_m(eta_min, margin);
        }
        let base = margin + STRICT_MARGIN;
        base + 2.0 * INTEGRALITY_TOLERANCE * self.big_m(eta_min, base)
    }

    /// The options of a disjunctive node at `t`, or `None` for a conjunctive one
    /// or a predicate.
    fn options_of(&self, f: &'f Formula, t: usize, pos: bool) -> Option<Vec<Choice<'f>>> {
        match (&f.kind, pos) {
            (Kind::Not(g), _) => self.options_of(g, t, !pos),
            (Kind::Or(gs), true) | (Kind::And(gs), false) => Some(gs.iter().map(|g| vec![(g, t, pos)]).collect()),
            (Kind::Eventually(i, g), true) | (Kind::Always(i, g), false) => Some(self.clip(t, i.a, i.b).map(|s| vec![(&**g, s, pos)]).collect()),
            _ => None,
        }
    }

    /// z ⇒ one of the options holds (each option: a list of (formula, time, polarity)
    /// that must all hold). An option that is itself a disjunction is replaced by
    /// its options (F\[0,25\] (A | B) is one choice among 52, not 26 choices of 2):
    /// fewer binaries, and no layer of them whose LP relaxation can sit between
    /// two choices.
    fn disjunction(&mut self, options: Vec<Choice<'f>>, z: Lit) {
        let mut flat = Vec::with_capacity(options.len());
        let mut todo = options;
        todo.reverse();
        while let Some(option) = todo.pop() {
            match option[..] {
                [(f, t, pos)] => match self.options_of(f, t, pos) {
                    Some(mut inner) => {
                        inner.reverse();
                        todo.extend(inner);
                    }
                    None => flat.push(option),
                },
                _ => flat.push(option),
            }
        }
        let options = flat;
        match options.len() {
            0 => return self.forbid(z),
            1 => {
                for (f, t, pos) in &options[0] {
                    self.enc(f, *t, *pos, z);
                }
                return;
            }
            _ => {}
        }
        let mut lits = Vec::new();
        for option in options {
            let b = if let [(f, t, pos)] = option[..] {
                let key = (f as *const Formula, t, pos);
                match self.memo.get(&key) {
                    Some(b) => *b,
                    None => {
                        let b = self.m.binary(format!("b{}", self.m.vars.len()));
                        self.memo.insert(key, b);
                        self.meaning.push((b, option.clone()));
                        self.enc(f, t, pos, Lit::Var(b));
                        b
                    }
                }
            } else {
                let b = self.m.binary(format!("b{}", self.m.vars.len()));
                for &(f, t, pos) in &option {
                    self.enc(f, t, pos, Lit::Var(b));
                }
                self.meaning.push((b, option));
                b
            };
            lits.push(b);
        }
        let mut terms: Vec<(usize, f64)> = lits.iter().map(|b| (*b, 1.0)).collect();
        match z {
            Lit::True => self.m.row("or", terms, Sense::Ge, 1.0),
            Lit::Var(v) => {
                terms.push((v, -1.0));
                self.m.row("or", terms, Sense::Ge, 0.0);
            }
        }
    }

    /// z ⇒ some s in `window`: b at s and a on \[t, s\]. A chain of continuous
    /// p_r ("a held on \[t, r\]": p_r ⇒ a at r, p_r ≤ p_{r−1}) carries the prefix,
    /// and option s asks o_s ≤ p_s: a at each r is encoded once, not once per
    /// option that covers r (linear in the window, not quadratic), with the
    /// same LP relaxation.
    fn until(&mut self, a: &'f Formula, b: &'f Formula, t: usize, window: std::ops::RangeInclusive<usize>, z: Lit) {
        let (first, last) = (*window.start(), *window.end());
        if first > last {
            return self.forbid(z);
        }
        let mut prefix: Vec<usize> = Vec::with_capacity(last - t + 1);
        for r in t..=last {
            let p = self.m.var(format!("held{}", self.m.vars.len()), 0.0, 1.0);
            self.meaning.push((p, (t..=r).map(|q| (a, q, true)).collect()));
            self.enc(a, r, true, Lit::Var(p));
            if let Some(prev) = prefix.last() {
                self.m.row("held", vec![(p, 1.0), (*prev, -1.0)], Sense::Le, 0.0);
            }
            prefix.push(p);
        }
        let mut terms = Vec::with_capacity(last - first + 2);
        for s in window {
            let o = self.m.binary(format!("b{}", self.m.vars.len()));
            self.meaning.push((o, std::iter::once((b, s, true)).chain((t..=s).map(|r| (a, r, true))).collect()));
            self.enc(b, s, true, Lit::Var(o));
            self.m.row("until", vec![(o, 1.0), (prefix[s - t], -1.0)], Sense::Le, 0.0);
            terms.push((o, 1.0));
        }
        match z {
            Lit::True => self.m.row("or", terms, Sense::Ge, 1.0),
            Lit::Var(v) => {
                terms.push((v, -1.0));
                self.m.row("or", terms, Sense::Ge, 0.0);
            }
        }
    }

    fn enc(&mut self, f: &'f Formula, t: usize, pos: bool, z: Lit) {
        match (&f.kind, pos) {
            (Kind::True, true) | (Kind::False, false) => {}
            (Kind::True, false) | (Kind::False, true) => self.forbid(z),
            (Kind::Pred(p), _) => self.pred(p, t, pos, z),
            // Synthesis refuses such terms before it encodes (`refuse_non_affine`);
            // an encoder called directly treats one as false, which keeps a plan sound.
            (Kind::Term(_), _) => self.forbid(z),
            (Kind::Not(g), _) => self.enc(g, t, !pos, z),
            (Kind::And(gs), true) | (Kind::Or(gs), false) => {
                for g in gs {
                    self.enc(g, t, pos, z);
                }
            }
            (Kind::Or(gs), true) | (Kind::And(gs), false) => {
                self.disjunction(gs.iter().map(|g| vec![(g, t, pos)]).collect(), z);
            }
            (Kind::Always(i, g), true) | (Kind::Eventually(i, g), false) => {
                for s in self.clip(t, i.a, i.b) {
                    self.enc(g, s, pos, z);
                }
            }
            (Kind::Eventually(i, g), true) | (Kind::Always(i, g), false) => {
                let options = self.clip(t, i.a, i.b).map(|s| vec![(&**g, s, pos)]).collect();
                self.disjunction(options, z);
            }
            (Kind::Until(a, i, b), true) => self.until(a, b, t, self.clip(t, i.a, i.b), z),
            (Kind::Until(a, i, b), false) => {
                // every s in the window: ¬b at s, or ¬a somewhere on [t, s]
                for s in self.clip(t, i.a, i.b) {
                    let options = std::iter::once(vec![(&**b, s, false)]).chain((t..=s).map(|r| vec![(&**a, r, false)])).collect();
                    self.disjunction(options, z);
                }
            }
            (Kind::Historically(i, g), true) | (Kind::Once(i, g), false) => {
                for s in self.clip_past(t, i.a, i.b) {
                    self.enc(g, s, pos, z);
                }
            }
            (Kind::Once(i, g), true) | (Kind::Historically(i, g), false) => {
                let options = self.clip_past(t, i.a, i.b).map(|s| vec![(&**g, s, pos)]).collect();
                self.disjunction(options, z);
            }
            (Kind::Since(a, i, b), true) => {
                // some s in the window: b at s and a on [s, t]
                let options = self.clip_past(t, i.a, i.b).map(|s| std::iter::once((&**b, s, true)).chain((s..=t).map(|r| (&**a, r, true))).collect()).collect();
                self.disjunction(options, z);
            }
            (Kind::Since(a, i, b), false) => {
                // every s in the window: ¬b at s, or ¬a somewhere on [s, t]
                for s in self.clip_past(t, i.a, i.b) {
                    let options = std::iter::once(vec![(&**b, s, false)]).chain((s..=t).map(|r| vec![(&**a, r, false)])).collect();
                    self.disjunction(options, z);
                }
            }
        }
    }
}

fn rho_bound(f: &Formula, pos: bool, union: &[(f64, f64)], acc: &mut f64) {
    match &f.kind {
        Kind::Pred(p) => {
            let p = if pos { p.clone() } else { p.scale(-1.0) };
            *acc = acc.max(affine_range(&p, union).1);
        }
        Kind::Not(g) => rho_bound(g, !pos, union, acc),
        _ => f.children().into_iter().for_each(|c| rho_bound(c, pos, union, acc)),
    }
}

/// Encode "all of `formulas` hold at time 0 (absolute)" over steps t0..=t1 from x0,
/// every predicate after t0 with at least `margin` to spare (0 for none).
pub fn encode(plant: &Plant<'_>, formulas: &[&Formula], t0: usize, t1: usize, x0: &[f64], objective: Objective, margin: f64) -> Encoding {
    let start: Vec<(f64, f64)> = x0.iter().map(|v| (*v, *v)).collect();
    encode_from_box(plant, formulas, t0, t1, &start, objective, margin)
}

/// [`encode`] with `soft` formulas besides the hard ones: each holds where its
/// own binary is 1, and the objective first maximises how many hold (each is
/// worth more than the whole range of the objective), then minimises the
/// objective. A segment with several open targets meets as many as it can
/// instead of all or none.
// encode's arguments, plus the soft formulas.
#[allow(clippy::too_many_arguments)]
pub fn encode_soft(plant: &Plant<'_>, formulas: &[&Formula], soft: &[&Formula], t0: usize, t1: usize, x0: &[f64], objective: Objective, margin: f64) -> Encoding {
    let start: Vec<(f64, f64)> = x0.iter().map(|v| (*v, *v)).collect();
    build(plant, formulas, soft, t0, t1, &start, objective, margin, None)
}

/// [`encode`] with the state at t0 free within a box (bounds per state) instead
/// of fixed: "does some start in the box lead to a solution". `compile` writes
/// later segments' MILPs this way, from the states reachable at their start.
pub fn encode_from_box(plant: &Plant<'_>, formulas: &[&Formula], t0: usize, t1: usize, start: &[(f64, f64)], objective: Objective, margin: f64) -> Encoding {
    build(plant, formulas, &[], t0, t1, start, objective, margin, None)
}

/// [`encode`], with [`Encoding::start`] set from `inputs` (u_{t0} … u_{t1−1}) when
/// the trajectory they drive from x0 satisfies the formulas: every binary is set
/// to whether what it stands for holds, ρ to the largest value the trajectory
/// allows. The modular trajectory warm-starts the monolithic MILP this way.
// encode's arguments and the inputs.
#[allow(clippy::too_many_arguments)]
pub fn encode_with_start(plant: &Plant<'_>, formulas: &[&Formula], t0: usize, t1: usize, x0: &[f64], objective: Objective, margin: f64, inputs: &[Vec<f64>]) -> Encoding {
    let start: Vec<(f64, f64)> = x0.iter().map(|v| (*v, *v)).collect();
    build(plant, formulas, &[], t0, t1, &start, objective, margin, Some((x0, inputs)))
}

// encode_from_box's arguments and the optional start.
#[allow(clippy::too_many_arguments)]
fn build(
    plant: &Plant<'_>,
    formulas: &[&Formula],
    soft: &[&Formula],
    t0: usize,
    t1: usize,
    start: &[(f64, f64)],
    objective: Objective,
    margin: f64,
    warm: Option<(&[f64], &[Vec<f64>])>,
) -> Encoding {
    let boxes = reachable_box(plant, start, t1 - t0);
    let sys = plant.model;
    let n = sys.states.len();
    let mut m = Model::default();
    // A state whose declared bounds cannot be kept: the MILP is infeasible (a
    // `false` row below), its variables pinned so the bounds stay ordered.
    let empty = boxes.iter().flatten().any(|(lo, hi)| lo > hi);
    // The start state lies in its box; later states are bounded by what the
    // model declares, not by their reachable boxes: those follow from the
    // dynamics and the input bounds, and as column bounds they cost HiGHS
    // several times the time on stlpy's benchmark scenarios (its cut
    // separation works on them: 9 137 cuts instead of 1 463 on NarrowPassage)
    // while tightening nothing. They still give every big-M.
    let x: Vec<Vec<usize>> = (t0..=t1)
        .map(|t| {
            (0..n)
                .map(|i| {
                    let (lo, hi) = if t == t0 { boxes[0][i] } else { sys.state_bounds[i] };
                    m.var(format!("x_{}_{t}", sys.states[i]), lo, if lo > hi { lo } else { hi })
                })
                .collect()
        })
        .collect();
    let u: Vec<Vec<usize>> = (t0..t1).map(|t| sys.inputs.iter().map(|inp| m.var(format!("u_{}_{t}", inp.name), inp.lo, inp.hi)).collect()).collect();
    let union: Vec<(f64, f64)> = (0..n).map(|i| boxes.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), b| (lo.min(b[i].0), hi.max(b[i].1)))).collect();
    let mut rho_max: f64 = 0.0;
    for f in formulas.iter().chain(soft) {
        rho_bound(f, true, &union, &mut rho_max);
    }
    let rho_hi = if objective == Objective::Feasibility { 0.0 } else { rho_max };
    let rho = m.var("rho", 0.0, rho_hi);
    // Dynamics.
    let dynamics = plant.dynamics;
    for t in t0..t1 {
        let k = t - t0;
        for i in 0..n {
            let row = &dynamics.rows[i];
            let mut terms = vec![(x[k + 1][i], 1.0)];
            for (j, c) in row.coeffs.iter().enumerate() {
                let v = if j < n { x[k][j] } else { u[k][j - n] };
                terms.push((v, -c));
            }
            m.row(format!("dyn_{}_{t}", sys.states[i]), terms, Sense::Eq, row.constant);
        }
    }
    let mut keeps = Vec::new();
    for k in &x[1..] {
        for (v, (lo, hi)) in k.iter().zip(&sys.state_bounds) {
            if lo.is_finite() {
                keeps.push(Keep::AtLeast(*v, *lo));
            }
            if hi.is_finite() {
                keeps.push(Keep::AtMost(*v, *hi));
            }
        }
    }
    let mut b = Builder { m, t0, t1, x, rho, rho_max, margin, boxes: &boxes, memo: HashMap::new(), never: None, meaning: Vec::new(), keeps };
    if empty {
        b.infeasible();
    }
    for f in formulas {
        b.enc(f, 0, true, Lit::True);
    }
    let held: Vec<usize> = soft
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let z = b.m.binary(format!("soft_{i}"));
            b.enc(f, 0, true, Lit::Var(z));
            z
        })
        .collect();
    let mut start = warm.and_then(|(x0, inputs)| b.start(plant, formulas, x0, inputs, rho_hi, &u));
    let (mut m, keeps) = (b.m, b.keeps);
    match objective {
        Objective::Effort { weight } => {
            for (k, row) in u.iter().enumerate() {
                for (j, uv) in row.iter().enumerate() {
                    let inp = &sys.inputs[j];
                    let bound = inp.lo.abs().max(inp.hi.abs());
                    let a = m.var(format!("abs_u_{}_{}", inp.name, t0 + k), 0.0, bound);
                    m.row("abs_pos", vec![(a, 1.0), (*uv, -1.0)], Sense::Ge, 0.0);
                    m.row("abs_neg", vec![(a, 1.0), (*uv, 1.0)], Sense::Ge, 0.0);
                    m.objective.push((a, 1.0));
                    if let Some(values) = &mut start {
                        values.push(values[*uv].abs());
                    }
                }
            }
            m.objective.push((rho, -weight));
        }
        Objective::Robustness => m.objective.push((rho, -1.0)),
        Objective::Feasibility => {}
    }
    if !held.is_empty() {
        // Worth more than the objective's whole range: |Σ|u| − w ρ| and ρ are
        // bounded by the input bounds and rho_hi.
        let effort: f64 = sys.inputs.iter().map(|i| i.lo.abs().max(i.hi.abs())).sum::<f64>() * (t1 - t0) as f64;
        let range = match objective {
            Objective::Effort { weight } => effort + weight.abs() * rho_hi,
            Objective::Robustness => rho_hi,
            Objective::Feasibility => 0.0,
        };
        let worth = 2.0 * range + 1.0;
        m.objective.extend(held.iter().map(|z| (*z, -worth)));
    }
    Encoding { model: m, u, start, keeps }
}

/// Values below ρ by no more than this still count as holding when a MIP start
/// sets its binaries: the solver accepts the start within its own tolerance
/// (1e-7), and a binary set to 0 where its option is needed would make it reject
/// the whole start.
const START_SLACK: f64 = 1e-9;

impl<'f> Builder<'_, 'f> {
    /// The MIP start of the trajectory `inputs` drive from `x0`, when it
    /// satisfies `formulas` as the encoding reads them.
    fn start(&self, plant: &Plant<'_>, formulas: &[&'f Formula], x0: &[f64], inputs: &[Vec<f64>], rho_hi: f64, u: &[Vec<usize>]) -> Option<Vec<f64>> {
        if inputs.len() != self.t1 - self.t0 {
            return None;
        }
        let states = simulate(plant, x0, inputs);
        let mut eval = Margins { b: self, states: &states, memo: HashMap::new() };
        let value = formulas.iter().map(|f| eval.value(f, 0, true)).fold(f64::INFINITY, f64::min);
        if value < -START_SLACK {
            return None;
        }
        let rho = value.clamp(0.0, rho_hi);
        let mut values = vec![0.0; self.m.vars.len()];
        for (k, x) in self.x.iter().enumerate() {
            for (i, v) in x.iter().enumerate() {
                values[*v] = states[k][i];
            }
        }
        for (k, row) in u.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                values[*v] = snap(inputs[k][j], plant.model.inputs[j].lo, plant.model.inputs[j].hi);
            }
        }
        values[self.rho] = rho;
        for (b, choice) in &self.meaning {
            let holds = choice.iter().all(|&(f, t, pos)| eval.value(f, t, pos) >= rho - START_SLACK);
            values[*b] = if holds { 1.0 } else { 0.0 };
        }
        Some(values)
    }
}

/// The encoding's own reading of a formula on a trajectory: the largest ρ for
/// which its rows hold with literal 1 — the robustness, less what each
/// predicate's row demands ([`Builder::demand`]), with predicates outside the
/// horizon false, and until read as the encoding writes it (b at s, a on
/// \[t, s\]).
struct Margins<'b, 'a, 'f> {
    b: &'b Builder<'a, 'f>,
    states: &'b [Vec<f64>],
    memo: HashMap<(*const Formula, usize, bool), f64>,
}

impl Margins<'_, '_, '_> {
    fn value(&mut self, f: &Formula, t: usize, pos: bool) -> f64 {
        let key = (f as *const Formula, t, pos);
        if let Some(v) = self.memo.get(&key) {
            return *v;
        }
        let (min, max) = (f64::INFINITY, f64::NEG_INFINITY);
        let v = match (&f.kind, pos) {
            (Kind::True, true) | (Kind::False, false) => min,
            (Kind::True, false) | (Kind::False, true) => max,
            (Kind::Pred(p), _) => {
                if t < self.b.t0 || t > self.b.t1 {
                    max
                } else {
                    let eta = p.eval(&self.states[t - self.b.t0]);
                    // The range of −η is that of η, negated.
                    let (lo, hi) = affine_range(p, &self.b.boxes[t - self.b.t0]);
                    let eta_min = if pos { lo } else { -hi };
                    (if pos { eta } else { -eta }) - self.b.demand(eta_min, t, pos)
                }
            }
            (Kind::Term(_), _) => max,
            (Kind::Not(g), _) => self.value(g, t, !pos),
            (Kind::And(gs), true) | (Kind::Or(gs), false) => gs.iter().map(|g| self.value(g, t, pos)).fold(min, f64::min),
            (Kind::Or(gs), true) | (Kind::And(gs), false) => gs.iter().map(|g| self.value(g, t, pos)).fold(max, f64::max),
            (Kind::Always(i, g), true) | (Kind::Eventually(i, g), false) => self.b.clip(t, i.a, i.b).map(|s| self.value(g, s, pos)).fold(min, f64::min),
            (Kind::Eventually(i, g), true) | (Kind::Always(i, g), false) => self.b.clip(t, i.a, i.b).map(|s| self.value(g, s, pos)).fold(max, f64::max),
            (Kind::Until(a, i, b), true) => self
                .b
                .clip(t, i.a, i.b)
                .map(|s| {
                    let end = self.value(b, s, true);
                    (t..=s).map(|r| self.value(a, r, true)).fold(end, f64::min)
                })
                .fold(max, f64::max),
            (Kind::Until(a, i, b), false) => self
                .b
                .clip(t, i.a, i.b)
                .map(|s| {
                    let end = self.value(b, s, false);
                    (t..=s).map(|r| self.value(a, r, false)).fold(end, f64::max)
                })
                .fold(min, f64::min),
            (Kind::Historically(i, g), true) | (Kind::Once(i, g), false) => self.b.clip_past(t, i.a, i.b).map(|s| self.value(g, s, pos)).fold(min, f64::min),
            (Kind::Once(i, g), true) | (Kind::Historically(i, g), false) => self.b.clip_past(t, i.a, i.b).map(|s| self.value(g, s, pos)).fold(max, f64::max),
            (Kind::Since(a, i, b), true) => self
                .b
                .clip_past(t, i.a, i.b)
                .map(|s| {
                    let start = self.value(b, s, true);
                    (s..=t).map(|r| self.value(a, r, true)).fold(start, f64::min)
                })
                .fold(max, f64::max),
            (Kind::Since(a, i, b), false) => self
                .b
                .clip_past(t, i.a, i.b)
                .map(|s| {
                    let start = self.value(b, s, false);
                    (s..=t).map(|r| self.value(a, r, false)).fold(start, f64::max)
                })
                .fold(min, f64::min),
        };
        self.memo.insert(key, v);
        v
    }
}

/// The inputs as [`simulate`] applies them.
pub fn snapped_inputs(plant: &Plant<'_>, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    inputs.iter().map(|u| u.iter().zip(&plant.model.inputs).map(|(v, inp)| snap(*v, inp.lo, inp.hi)).collect()).collect()
}

fn snap(v: f64, lo: f64, hi: f64) -> f64 {
    to_grid(v).clamp(lo, hi)
}

/// `v` without solver round-off: the nearest point of the 1e-9 grid when `v` is
/// within 1e-12 of it (1e-15 off 0 or a region's bound, 0.49999999999999994 for
/// 0.5), else `v` itself, and never −0. This matters where a value is handed on
/// (an input applied to the model, a state that starts the next segment); a
/// value off the grid stays as the solver found it, as moving it would move
/// every state after it (by up to 10⁻⁷ over 25 steps of a double integrator).
pub fn to_grid(v: f64) -> f64 {
    const STEPS_PER_UNIT: f64 = 1e9;
    const NOISE: f64 = 1e-12;
    let s = (v * STEPS_PER_UNIT).round() / STEPS_PER_UNIT;
    let s = if (s - v).abs() <= NOISE { s } else { v };
    if s == 0.0 {
        0.0
    } else {
        s
    }
}

/// Simulate the dynamics from x0 with the given inputs (snapped and clamped into
/// their bounds, as [`snapped_inputs`]): the trajectory exactly as the model
/// defines it, free of solver drift.
pub fn simulate(plant: &Plant<'_>, x0: &[f64], inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut xs = Vec::with_capacity(inputs.len() + 1);
    xs.push(x0.to_vec());
    for u in snapped_inputs(plant, inputs) {
        let next = plant.next(&xs[xs.len() - 1], &u);
        xs.push(next);
    }
    xs
}

/// [`simulate`], with every state component put on the 1e-9 grid where it is
/// within 1e-12 of it ([`to_grid`]) before the next step is computed from it:
/// the simulation's own round-off removed. The dynamics then hold to 1e-12 per
/// step; a state the dynamics pin to a bound written in the spec (4, 14.1) is
/// that bound exactly, where floating-point sums of the inputs miss it by ulps.
pub fn simulate_on_grid(plant: &Plant<'_>, x0: &[f64], inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut xs = Vec::with_capacity(inputs.len() + 1);
    xs.push(x0.to_vec());
    for u in snapped_inputs(plant, inputs) {
        let next: Vec<f64> = plant.next(&xs[xs.len() - 1], &u).into_iter().map(to_grid).collect();
        xs.push(next);
    }
    xs
}

/// An upper bound on the constraint entries the encoding of `f` at one step adds,
/// computed from the formula alone (no memoisation assumed, windows not clipped),
/// saturating: what [`check_limits`] compares with the limit before building.
pub fn entries_bound(f: &Formula) -> u64 {
    match &f.kind {
        Kind::True | Kind::False | Kind::Term(_) => 1,
        Kind::Pred(p) => p.coeffs.len() as u64 + 3,
        Kind::Not(g) => entries_bound(g),
        Kind::And(gs) | Kind::Or(gs) => gs.iter().map(entries_bound).fold(gs.len() as u64, u64::saturating_add),
        Kind::Always(i, g) | Kind::Eventually(i, g) | Kind::Once(i, g) | Kind::Historically(i, g) => (i.b as u64 - i.a as u64 + 1).saturating_mul(entries_bound(g).saturating_add(1)),
        Kind::Until(a, i, b) | Kind::Since(a, i, b) => {
            let w = i.b as u64 - i.a as u64 + 1;
            let per = entries_bound(b).saturating_add((i.b as u64 + 1).saturating_mul(entries_bound(a)));
            w.saturating_mul(per.saturating_add(1))
        }
    }
}

/// Refuse, before anything is allocated, a MILP of `formulas` over `steps` steps
/// of `plant` larger than `limits.max_milp_entries`.
pub fn check_limits(plant: &Plant<'_>, formulas: &[&Formula], steps: usize, limits: &crate::check::Limits, span: crate::span::Span) -> Result<(), crate::diagnostics::Diagnostic> {
    let n = plant.states() as u64;
    let per_step = n * (n + plant.model.inputs.len() as u64 + 1) + 3 * plant.model.inputs.len() as u64;
    let entries = formulas.iter().map(|f| entries_bound(f)).fold((steps as u64).saturating_mul(per_step), u64::saturating_add);
    if entries <= limits.max_milp_entries {
        return Ok(());
    }
    Err(crate::diagnostics::Diagnostic::new(crate::diagnostics::codes::JOB_LIMIT, span, format!("the MILP would have up to {entries} constraint entries, beyond the limit of {}", limits.max_milp_entries))
        .label("nested windows of this formula multiply into a MILP too large to build")
        .help_asking("split the spec (modular synthesis builds one segment at a time), shorten the windows, or raise the limit", crate::diagnostics::Setting::MaxMilpEntries))
}
