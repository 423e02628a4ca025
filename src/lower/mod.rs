//! Lowering passes over checked specs in the fragment: the syntactic timing
//! separation (Definition 1, equivalent to the spec) and the complete split
//! (eq. 9, sound for it). Both produce a [`SplitForm`]: per segment, the
//! conjunction of its pieces, and per target conjunct one piece (or `false`).
//!
//! Every piece keeps the span of the conjunct it came from.

pub mod complete;
pub mod separate;

use crate::check::{FragmentSpec, SplitPlan};
use crate::ir::{Formula, Interval};
use crate::span::Span;

/// Which lowering produced a split.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Form {
    /// The syntactic separation (Definition 1): equivalent to the spec.
    Syntactic,
    /// The complete split (eq. 9): sound for the spec.
    Complete,
}

impl Form {
    /// Both forms, in the order the front ends list them.
    pub const ALL: [Form; 2] = [Form::Complete, Form::Syntactic];

    /// Its name, as `--form` and `form=` take it.
    pub fn name(self) -> &'static str {
        match self {
            Form::Syntactic => "syntactic",
            Form::Complete => "complete",
        }
    }
}

impl std::str::FromStr for Form {
    type Err = String;
    fn from_str(s: &str) -> Result<Form, String> {
        Form::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| format!("`{s}` is not a form: complete or syntactic"))
    }
}

/// What a piece does in its segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// A piece of a safety conjunct.
    Safety,
    /// A piece of a progress conjunct.
    Progress,
    /// `F[κ_z − τ, κ_z] γ`: the progress obligation met before the boundary.
    CarryOut,
    /// `F[κ_z, κ_z + c − τ] γ`: the rest of it, met after the boundary.
    CarryIn,
    /// A piece of a target conjunct.
    Target,
    /// `G[κ_{z−1}, κ_z] φ`: what an until not yet met asks of a segment.
    Pending,
    /// A piece of a response conjunct `G[p,q] (β | F[0,w] γ₂)`.
    Response,
}

/// A piece of a conjunct in one segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// The piece as a formula.
    pub formula: Formula,
    /// Its outer interval (for a carry-in or carry-out, the F's interval).
    pub interval: Interval,
    /// What the piece does.
    pub role: Role,
    /// Index of the spec's conjunct this piece comes from.
    pub conjunct: usize,
}

/// One segment [κ_{z−1}, κ_z] of a split.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// κ_{z−1}.
    pub start: u32,
    /// κ_z.
    pub end: u32,
    /// φ_z: all must hold.
    pub pieces: Vec<Piece>,
    /// φᵗ_z: one entry per target conjunct (in conjunct order), `None` = `false`.
    pub targets: Vec<Option<Piece>>,
    /// Per target conjunct, what the segment must hold while that target is
    /// still to be met in a later segment: `G[κ_{z−1}, κ_z] φ` for an until,
    /// `None` (nothing) for the other targets.
    pub pending: Vec<Option<Piece>>,
}

/// A spec split in time, in either form.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitForm {
    /// Syntactic or complete.
    pub form: Form,
    /// The validated split points and τ.
    pub plan: SplitPlan,
    /// The segments in order.
    pub segments: Vec<Segment>,
    /// Indices of the target conjuncts, in order.
    pub target_conjuncts: Vec<usize>,
    /// The spec's span.
    pub span: Span,
}

impl SplitForm {
    /// φ_z ∧ … as one formula for segment `z` (without its target piece).
    pub fn segment_formula(&self, z: usize) -> Formula {
        Formula::and(self.segments[z].pieces.iter().map(|p| p.formula.clone()).collect(), self.span)
    }

    /// ⋀_z φ_z ∧ ⋀_t ⋁_z (φᵗ_{t,z} ∧ ⋀_{y<z} πᵗ_{t,y}): the whole split as one
    /// formula, π the pending pieces (an until's φ before its witness segment).
    pub fn formula(&self) -> Formula {
        let mut all: Vec<Formula> = self.segments.iter().flat_map(|s| s.pieces.iter().map(|p| p.formula.clone())).collect();
        for t in 0..self.target_conjuncts.len() {
            let options: Vec<Formula> = (0..self.segments.len())
                .filter_map(|z| {
                    let piece = self.segments[z].targets[t].as_ref()?;
                    let before = self.segments[..z].iter().filter_map(|s| s.pending[t].as_ref().map(|p| p.formula.clone()));
                    Some(Formula::and(before.chain([piece.formula.clone()]).collect(), self.span))
                })
                .collect();
            all.push(Formula::or(options, self.span));
        }
        Formula::and(all, self.span)
    }
}

/// A split in the complete form (eq. 9): sound for the spec, what modular
/// synthesis and modular monitoring need. Made only by [`complete()`].
#[derive(Debug, Clone, PartialEq)]
pub struct CompleteSplit(SplitForm);

impl std::ops::Deref for CompleteSplit {
    type Target = SplitForm;
    fn deref(&self) -> &SplitForm {
        &self.0
    }
}

impl CompleteSplit {
    /// The split form itself.
    pub fn into_form(self) -> SplitForm {
        self.0
    }
}

/// The syntactic timing separation of `fragment` at `plan` (equivalent to the spec).
pub fn separate(fragment: &FragmentSpec<'_>, plan: &SplitPlan) -> SplitForm {
    separate::separate(fragment, plan, &|_| true)
}

/// The complete split of `fragment` at `plan` (sound for the spec).
pub fn complete(fragment: &FragmentSpec<'_>, plan: &SplitPlan) -> CompleteSplit {
    complete::split(fragment, plan, &|_| true)
}

/// The segment \[j, k\] of the complete split of `fragment` at any points where
/// j and k are neighbours (its content depends on nothing else: a carry-in on
/// j and τ), lowered from the conjuncts whose complete intervals reach it
/// only, not the whole spec: what pricing a candidate segment needs. Its
/// targets are indexed as in the whole split.
pub fn complete_segment(fragment: &FragmentSpec<'_>, j: u32, k: u32, tau: &[u32]) -> Segment {
    let mut points = vec![0, j, k, fragment.spec().length];
    points.dedup();
    let plan = SplitPlan::unvalidated(points, tau.to_vec());
    let conjuncts = fragment.conjuncts();
    // [a, b + c]: the steps a conjunct's pieces, carry-ins and held windows span.
    let reaches = |i: usize| {
        let c = &conjuncts[i];
        // An until asks φ of every segment from 0 until its witness.
        let start = if c.shape == crate::check::Shape::Until { 0 } else { c.interval.a };
        start <= k && c.interval.b + c.reach() >= j
    };
    let split = complete::split(fragment, &plan, &reaches);
    let mut segments = split.0.segments.into_iter();
    let n = split.0.target_conjuncts.len();
    segments.find(|s| s.start == j).unwrap_or(Segment { start: j, end: k, pieces: vec![], targets: vec![None; n], pending: vec![None; n] })
}

/// `fragment` in the form asked for.
pub fn lower(fragment: &FragmentSpec<'_>, plan: &SplitPlan, form: Form) -> SplitForm {
    match form {
        Form::Syntactic => separate(fragment, plan),
        Form::Complete => complete(fragment, plan).into_form(),
    }
}
