//! Fragment classification (eq. 5 of the paper): each top-level conjunct of a spec
//! is safety `G[a,b] γ`, progress `G[a,b] F[0,c] γ`, target `F[a,b] G[0,c] γ`, or
//! general (with the reason), where γ has no temporal operator.
//!
//! Two equivalent spellings are accepted as well: a bare `F[a,b] γ` is the target
//! `F[a,b] G[0,0] γ`, and a bare boolean γ is the safety `G[0,0] γ`.
//!
//! Beyond the paper, a target's body may be any formula ψ without past operators
//! (`F[0,20] (G[0,5] T1 | G[0,5] T2)`): its truth at t reads steps t..=t+ℓ only,
//! ℓ = L(ψ), so a piece F\[p,q\] ψ clipped to q ≤ κ_z − ℓ is complete in its
//! segment exactly as F\[p,q\] G\[0,c\] γ is with c = ℓ (lower::complete).

use crate::ir::{Formula, Interval, Kind};

/// The class of a top-level conjunct (eq. 5 of the paper).
#[derive(Debug, Clone, PartialEq)]
pub enum Class {
    /// `G[a,b] γ`.
    Safety {
        /// \[a,b\].
        interval: Interval,
        /// γ, temporal-free.
        gamma: Formula,
    },
    /// `G[a,b] F[0,c] γ`, or beyond the paper `G[a,b] F[0,c] ψ` with a body ψ
    /// without past operators of length ℓ ≤ c.
    Progress {
        /// \[a,b\].
        interval: Interval,
        /// The window c.
        c: u32,
        /// γ, temporal-free, or the body ψ.
        gamma: Formula,
        /// ℓ = L(ψ): 0 for the paper's γ.
        length: u32,
    },
    /// `F[a,b] G[0,c] γ`.
    Target {
        /// \[a,b\].
        interval: Interval,
        /// The hold time c.
        c: u32,
        /// γ, temporal-free.
        gamma: Formula,
    },
    /// `F[a,b] ψ`, ψ temporal without past operators and not `G[0,c] γ`: a
    /// target whose body reads the ℓ = L(ψ) steps from its witness on.
    BoundedTarget {
        /// \[a,b\].
        interval: Interval,
        /// ℓ = L(ψ).
        length: u32,
        /// ψ.
        body: Formula,
    },
    /// `φ U[a,b] ψ`, φ and ψ temporal-free (beyond the paper): the witness
    /// segment meets ψ with φ held since its start, every earlier segment holds φ
    /// throughout.
    Until {
        /// \[a,b\].
        interval: Interval,
        /// φ, held until the witness.
        phi: Formula,
        /// ψ, met at the witness.
        psi: Formula,
    },
    /// `G[a,b] (γ₁ -> F[0,c] γ₂)`, γ₁ and γ₂ temporal-free (beyond the paper):
    /// the response pattern, written `G[a,b] (β | F[0,c] γ₂)` with β = ¬γ₁.
    Response {
        /// \[a,b\].
        interval: Interval,
        /// The window c.
        c: u32,
        /// β: where no response is asked (¬γ₁).
        quiet: Formula,
        /// γ₂, the response.
        response: Formula,
    },
    /// Outside the fragment, and why.
    General {
        /// Why, for the diagnostic.
        reason: String,
    },
}

/// A top-level conjunct with its class.
#[derive(Debug, Clone, PartialEq)]
pub struct Conjunct {
    /// The conjunct (names inlined).
    pub formula: Formula,
    /// Its class.
    pub class: Class,
}

impl Conjunct {
    /// `safety`, `progress`, `target` or `general`.
    pub fn kind_name(&self) -> &'static str {
        match self.class {
            Class::Safety { .. } => "safety",
            Class::Progress { .. } => "progress",
            Class::Target { .. } | Class::BoundedTarget { .. } => "target",
            Class::Until { .. } => "until",
            Class::Response { .. } => "response",
            Class::General { .. } => "general",
        }
    }

    /// The complete interval: \[a,b\] for safety, \[a,b+c\] for progress and target,
    /// [0, L] for a general conjunct.
    pub fn complete_interval(&self) -> Interval {
        match &self.class {
            Class::Safety { interval, .. } => *interval,
            Class::Progress { interval, c, length, .. } => Interval::new(interval.a, interval.b + c + length),
            Class::Target { interval, c, .. } => Interval::new(interval.a, interval.b + c),
            Class::BoundedTarget { interval, length, .. } => Interval::new(interval.a, interval.b + length),
            Class::Until { interval, .. } => Interval::new(0, interval.b),
            Class::Response { interval, c, .. } => Interval::new(interval.a, interval.b + c),
            Class::General { .. } => Interval::new(0, self.formula.length() as u32),
        }
    }
}

/// Classify every top-level conjunct of `f` (names already inlined).
pub fn classify(f: &Formula) -> Vec<Conjunct> {
    f.conjuncts().into_iter().map(|c| Conjunct { formula: c.clone(), class: class_of(c) }).collect()
}

fn general(reason: &str) -> Class {
    Class::General { reason: reason.to_string() }
}

fn class_of(f: &Formula) -> Class {
    match &f.kind {
        Kind::Always(i, g) if g.is_boolean() => Class::Safety { interval: *i, gamma: (**g).clone() },
        Kind::Always(i, g) if response(g).is_some() => {
            let (quiet, c, response) = response(g).expect("matched");
            Class::Response { interval: *i, c, quiet, response }
        }
        Kind::Always(i, g) => match &g.kind {
            Kind::Eventually(j, h) if h.is_boolean() && j.a == 0 => Class::Progress { interval: *i, c: j.b, gamma: (**h).clone(), length: 0 },
            Kind::Eventually(_, h) if h.is_boolean() => general("the F inside G must start at 0, as in G[a,b] F[0,c] γ"),
            Kind::Eventually(j, h) if j.a == 0 && !h.has_past() && h.length() <= j.b as u64 => {
                Class::Progress { interval: *i, c: j.b, gamma: (**h).clone(), length: h.length() as u32 }
            }
            Kind::Eventually(j, h) if j.a == 0 && !h.has_past() => general(&format!(
                "the body of G[a,b] F[0,{}] ψ reads {} steps, more than the window {}: no split can hand it across a segment boundary",
                j.b,
                h.length(),
                j.b
            )),
            _ => general("G applies to a formula that is neither temporal-free nor F[0,c] ψ"),
        },
        Kind::Eventually(i, g) if g.is_boolean() => Class::Target { interval: *i, c: 0, gamma: (**g).clone() },
        Kind::Eventually(i, g) => match &g.kind {
            Kind::Always(j, h) if h.is_boolean() && j.a == 0 => Class::Target { interval: *i, c: j.b, gamma: (**h).clone() },
            _ if g.has_past() => general("the body of a target F[a,b] ψ has past operators (O, H, S)"),
            // The body's length fits the horizon: it is part of the spec's, which was checked.
            _ => Class::BoundedTarget { interval: *i, length: g.length() as u32, body: (**g).clone() },
        },
        Kind::Until(phi, i, psi) if phi.is_boolean() && psi.is_boolean() => Class::Until { interval: *i, phi: (**phi).clone(), psi: (**psi).clone() },
        Kind::Until(..) => general("until with temporal operands is not part of the fragment (φ U[a,b] ψ needs φ and ψ temporal-free)"),
        _ if f.has_past() => general("past operators (O, H, S) are not part of the fragment"),
        _ if f.is_boolean() => Class::Safety { interval: Interval::new(0, 0), gamma: f.clone() },
        Kind::Not(_) => general("a negated temporal formula (push the negation inside: !G f is F !f)"),
        Kind::Or(_) => general("a disjunction of temporal formulas"),
        _ => general("not of the form G[a,b] γ, G[a,b] F[0,c] γ or F[a,b] G[0,c] γ"),
    }
}

/// `β | F[0,c] γ₂` (`γ₁ -> F[0,c] γ₂` lowers to it) with β and γ₂ temporal-free:
/// (β as one formula, c, γ₂).
fn response(g: &Formula) -> Option<(Formula, u32, Formula)> {
    let Kind::Or(items) = &g.kind else { return None };
    let (temporal, quiet): (Vec<&Formula>, Vec<&Formula>) = items.iter().partition(|f| !f.is_boolean());
    let [f] = temporal[..] else { return None };
    match &f.kind {
        Kind::Eventually(j, h) if j.a == 0 && h.is_boolean() && !quiet.is_empty() => Some((Formula::or(quiet.into_iter().cloned().collect(), g.span), j.b, (**h).clone())),
        _ => None,
    }
}

/// The shape of a conjunct in the fragment, with its inner window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// `G[a,b] γ` (a bare γ is `G[0,0] γ`).
    Safety,
    /// `G[a,b] F[0,c] γ`, or `G[a,b] F[0,c] ψ` with a body of length ℓ ≤ c.
    Progress {
        /// The window c of the inner `F[0,c]`.
        c: u32,
        /// ℓ = L(ψ) (0 for γ).
        length: u32,
    },
    /// `F[a,b] G[0,c] γ` (a bare `F[a,b] γ` has c = 0).
    Target {
        /// The hold time c of the inner `G[0,c]`.
        c: u32,
    },
    /// `F[a,b] ψ` with a temporal body ψ of length ℓ (the conjunct's `gamma` is ψ).
    BoundedTarget {
        /// ℓ = L(ψ).
        length: u32,
    },
    /// `φ U[a,b] ψ` (the conjunct's `gamma` is ψ, its `phi` φ).
    Until,
    /// `G[a,b] (β | F[0,c] γ₂)` (the conjunct's `gamma` is γ₂, its `phi` β).
    Response {
        /// The window c.
        c: u32,
    },
}

impl Shape {
    /// A target, of either kind: one piece of it must hold, in some segment.
    pub fn is_target(self) -> bool {
        matches!(self, Shape::Target { .. } | Shape::BoundedTarget { .. } | Shape::Until)
    }
}

/// A conjunct proven to be safety, progress or target: what the split and the MILP
/// need, with no other case left to handle.
#[derive(Debug, Clone, Copy)]
pub struct FragmentConjunct<'s> {
    /// Its index among the spec's conjuncts.
    pub index: usize,
    /// Safety, progress or target.
    pub shape: Shape,
    /// The outer interval \[a,b\].
    pub interval: Interval,
    /// The temporal-free γ (for a [`Shape::BoundedTarget`], the body ψ; for
    /// [`Shape::Until`], ψ).
    pub gamma: &'s Formula,
    /// φ of an until, held until the witness; β of a response, where no answer is asked.
    pub phi: Option<&'s Formula>,
    /// Where the user wrote the conjunct.
    pub span: crate::span::Span,
}

impl FragmentConjunct<'_> {
    /// The conjunct with its outer interval replaced by `i`: `G[i] γ`,
    /// `G[i] F[0,c] γ` or `F[i] G[0,c] γ` (`F[i] γ` when c = 0). Pieces keep the
    /// conjunct's span, so a diagnostic on a piece points at what the user wrote.
    pub fn over(&self, i: Interval) -> Formula {
        let gamma = self.gamma.clone();
        match self.shape {
            Shape::Safety => Formula::always(i, gamma, self.span),
            Shape::Progress { c, .. } => Formula::always(i, Formula::eventually(Interval::new(0, c), gamma, self.span), self.span),
            Shape::Target { c: 0 } => Formula::eventually(i, gamma, self.span),
            Shape::Target { c } => Formula::eventually(i, Formula::always(Interval::new(0, c), gamma, self.span), self.span),
            Shape::BoundedTarget { .. } => Formula::eventually(i, gamma, self.span),
            Shape::Until => self.until_piece(0, i),
            Shape::Response { c } => self.response_piece(i, c),
        }
    }

    /// `G[i] (β | F[0,w] γ₂)`: a response piece whose answer must come within w steps.
    pub fn response_piece(&self, i: Interval, w: u32) -> Formula {
        let quiet = self.phi.cloned().unwrap_or_else(|| Formula::new(crate::ir::Kind::False, self.span));
        let answer = Formula::eventually(Interval::new(0, w), self.gamma.clone(), self.span);
        Formula::always(i, Formula::or(vec![quiet, answer], self.span), self.span)
    }

    /// An until's piece in the segment starting at `start`, `i` its witness
    /// steps: `G[s,s] (φ U[i.a − s, i.b − s] ψ)`, φ from the segment's start to
    /// the witness (`φ U[i] ψ` itself when s = 0). For any other class, `over(i)`.
    pub fn until_piece(&self, start: u32, i: Interval) -> Formula {
        let (Shape::Until, Some(phi)) = (self.shape, self.phi) else { return self.over(i) };
        let local = Interval::new(i.a - start, i.b - start);
        let until = Formula::new(crate::ir::Kind::Until(Box::new(phi.clone()), local, Box::new(self.gamma.clone())), self.span);
        if start == 0 {
            until
        } else {
            Formula::always(Interval::new(start, start), until, self.span)
        }
    }

    /// `G[s,e] φ`: what an open until asks of a segment \[s,e\] without its witness.
    pub fn until_pending(&self, s: u32, e: u32) -> Option<Formula> {
        self.phi.filter(|_| self.shape == Shape::Until).map(|phi| Formula::always(Interval::new(s, e), phi.clone(), self.span))
    }

    /// ℓ = L(ψ) of a progress conjunct's body (0 for γ and every other class):
    /// a carry's witness must have ℓ steps after it in its segment.
    pub fn body_length(&self) -> u32 {
        match self.shape {
            Shape::Progress { length, .. } => length,
            _ => 0,
        }
    }

    /// How far past a piece's outer interval its truth reads: c + ℓ for
    /// progress, the window otherwise.
    pub fn reach(&self) -> u32 {
        self.window() + self.body_length()
    }

    /// `F[i] γ`: a progress obligation handed across a split point.
    pub fn gamma_eventually(&self, i: Interval) -> Formula {
        Formula::eventually(i, self.gamma.clone(), self.span)
    }

    /// The inner window c (0 for safety; ℓ = L(ψ) for a bounded target): how far
    /// past a piece's outer interval its truth reads.
    pub fn window(&self) -> u32 {
        match self.shape {
            Shape::Safety => 0,
            Shape::Progress { c, .. } | Shape::Target { c } => c,
            Shape::BoundedTarget { length } => length,
            Shape::Until => 0,
            Shape::Response { c } => c,
        }
    }
}

/// A spec proven to lie in the safety/progress/target fragment (made by
/// [`super::Spec::fragment`]). Splitting and modular synthesis take this type, so
/// a general conjunct cannot reach them.
#[derive(Debug, Clone)]
pub struct FragmentSpec<'s> {
    spec: &'s super::Spec,
    conjuncts: Vec<FragmentConjunct<'s>>,
}

impl<'s> FragmentSpec<'s> {
    /// The typed view of `spec`, or the first conjunct outside the fragment and why.
    pub(super) fn new(spec: &'s super::Spec) -> Result<Self, (&'s Conjunct, &'s str)> {
        let mut conjuncts = Vec::with_capacity(spec.conjuncts.len());
        for (index, c) in spec.conjuncts.iter().enumerate() {
            let (shape, interval, gamma) = match &c.class {
                Class::Safety { interval, gamma } => (Shape::Safety, *interval, gamma),
                Class::Progress { interval, c, gamma, length } => (Shape::Progress { c: *c, length: *length }, *interval, gamma),
                Class::Target { interval, c, gamma } => (Shape::Target { c: *c }, *interval, gamma),
                Class::BoundedTarget { interval, length, body } => (Shape::BoundedTarget { length: *length }, *interval, body),
                Class::Until { interval, psi, .. } => (Shape::Until, *interval, psi),
                Class::Response { interval, c, response, .. } => (Shape::Response { c: *c }, *interval, response),
                Class::General { reason } => return Err((c, reason)),
            };
            let phi = match &c.class {
                Class::Until { phi, .. } => Some(phi),
                Class::Response { quiet, .. } => Some(quiet),
                _ => None,
            };
            conjuncts.push(FragmentConjunct { index, shape, interval, gamma, phi, span: c.formula.span });
        }
        Ok(FragmentSpec { spec, conjuncts })
    }

    /// The checked spec this view is of.
    pub fn spec(&self) -> &'s super::Spec {
        self.spec
    }

    /// Every conjunct, in the spec's order.
    pub fn conjuncts(&self) -> &[FragmentConjunct<'s>] {
        &self.conjuncts
    }

    /// The progress conjuncts, in order (τ values are given in this order).
    pub fn progress(&self) -> impl Iterator<Item = &FragmentConjunct<'s>> + '_ {
        self.conjuncts.iter().filter(|c| matches!(c.shape, Shape::Progress { .. }))
    }

    /// The target conjuncts, in order.
    pub fn targets(&self) -> impl Iterator<Item = &FragmentConjunct<'s>> + '_ {
        self.conjuncts.iter().filter(|c| c.shape.is_target())
    }
}
