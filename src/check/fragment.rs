//! Fragment classification (eq. 5 of the paper): each top-level conjunct of a spec
//! is safety `G[a,b] γ`, progress `G[a,b] F[0,c] γ`, target `F[a,b] G[0,c] γ`, or
//! general (with the reason), where γ has no temporal operator.
//!
//! Two equivalent spellings are accepted as well: a bare `F[a,b] γ` is the target
//! `F[a,b] G[0,0] γ`, and a bare boolean γ is the safety `G[0,0] γ`.

use crate::ir::{Formula, Interval, Kind};

#[derive(Debug, Clone, PartialEq)]
pub enum Class {
    Safety { interval: Interval, gamma: Formula },
    Progress { interval: Interval, c: u32, gamma: Formula },
    Target { interval: Interval, c: u32, gamma: Formula },
    General { reason: String },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Conjunct {
    pub formula: Formula,
    pub class: Class,
}

impl Conjunct {
    pub fn kind_name(&self) -> &'static str {
        match self.class {
            Class::Safety { .. } => "safety",
            Class::Progress { .. } => "progress",
            Class::Target { .. } => "target",
            Class::General { .. } => "general",
        }
    }

    /// The complete interval: [a,b] for safety, [a,b+c] for progress and target,
    /// [0, L] for a general conjunct.
    pub fn complete_interval(&self) -> Interval {
        match &self.class {
            Class::Safety { interval, .. } => *interval,
            Class::Progress { interval, c, .. } | Class::Target { interval, c, .. } => Interval::new(interval.a, interval.b + c),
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
        Kind::Always(i, g) => match &g.kind {
            Kind::Eventually(j, h) if h.is_boolean() && j.a == 0 => Class::Progress { interval: *i, c: j.b, gamma: (**h).clone() },
            Kind::Eventually(j, h) if h.is_boolean() => {
                let _ = j;
                general("the F inside G must start at 0, as in G[a,b] F[0,c] γ")
            }
            _ => general("G applies to a formula that is neither temporal-free nor F[0,c] γ"),
        },
        Kind::Eventually(i, g) if g.is_boolean() => Class::Target { interval: *i, c: 0, gamma: (**g).clone() },
        Kind::Eventually(i, g) => match &g.kind {
            Kind::Always(j, h) if h.is_boolean() && j.a == 0 => Class::Target { interval: *i, c: j.b, gamma: (**h).clone() },
            Kind::Always(_, h) if h.is_boolean() => general("the G inside F must start at 0, as in F[a,b] G[0,c] γ"),
            _ => general("F applies to a formula that is neither temporal-free nor G[0,c] γ"),
        },
        Kind::Until(..) => general("until is not part of the fragment"),
        _ if f.is_boolean() => Class::Safety { interval: Interval::new(0, 0), gamma: f.clone() },
        Kind::Not(_) => general("a negated temporal formula (push the negation inside: !G f is F !f)"),
        Kind::Or(_) => general("a disjunction of temporal formulas"),
        _ => general("not of the form G[a,b] γ, G[a,b] F[0,c] γ or F[a,b] G[0,c] γ"),
    }
}
