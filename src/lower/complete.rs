//! The complete split (eq. 9): the syntactic separation, then every progress piece
//! whose window reaches past its segment's end κ_z is cut back and its obligation
//! handed across the boundary, and every target piece is clipped so that it ends in
//! its segment. Sound: a trace that satisfies the split satisfies the spec.
//!
//! For a progress piece G\[p,q\] F\[0,c\] γ in segment z with q + c > κ_z:
//!   segment z keeps   G[p, min(q, κ_z − c)] F\[0,c\] γ  (dropped when empty)
//!                   ∧ F\[κ_z − τ, κ_z\] γ                 (carry-out)
//!   segment z+1 gets  F\[κ_z, κ_z + c − τ\] γ             (carry-in)
//! Every step k in (κ_z − c, q] is then covered: by the carry-out's witness t₁ when
//! k ≤ t₁ (t₁ ≤ κ_z < k + c), and otherwise by the carry-in's t₂ (k > t₁ ≥ κ_z − τ
//! gives k + c > κ_z + c − τ ≥ t₂, and t₂ ≥ κ_z ≥ k). So every τ in 0..=c is sound,
//! not only the paper's \[κ_z − b, c\]; the property tests check this exhaustively.
//! A target piece F\[p,q\] G\[0,c\] γ becomes F[p, min(q, κ_z − c)] G\[0,c\] γ, or false.
//!
//! Beyond the paper, γ may be a body ψ whose truth at t reads t..t+ℓ (ℓ = L(ψ)):
//! a target F\[p,q\] ψ is clipped to q ≤ κ_z − ℓ, and a progress piece keeps
//! G[p, min(q, κ_z − c − ℓ)] F\[0,c\] ψ with carry-out F\[κ_z − ℓ − τ, κ_z − ℓ\] ψ
//! and carry-in F\[κ_z, κ_z + c − ℓ − τ\] ψ, τ in 0..=c − ℓ. The argument above
//! holds with κ_z − ℓ in the part of κ_z on the carry-out's side: every step k in
//! (κ_z − c − ℓ, q] has the carry-out's witness t₁ ≤ κ_z − ℓ < k + c when k ≤ t₁,
//! and otherwise the carry-in's t₂ ≥ κ_z ≥ k with t₂ ≤ κ_z + c − ℓ − τ < k + c;
//! each witness's ψ reads only its own segment.
//!
//! A response G\[a,b\] (β | F\[0,c\] γ₂) (γ₁ -> F\[0,c\] γ₂ with β = ¬γ₁) hands
//! nothing across: its steps k within c of the segment's end κ_z answer by κ_z,
//! `G[k,k] (β | F[0, κ_z − k] γ₂)`, a strengthening (the window shrinks), so a
//! trace that meets the split meets the response.
//!
//! An until φ U\[a,b\] ψ (φ, ψ temporal-free) is a target whose piece in segment
//! z is φ held from κ_{z−1} up to a witness of ψ in the piece's steps, with every
//! earlier segment's pending piece G\[κ_{y−1}, κ_y\] φ: its steps need no clip
//! (ℓ = 0), and the separation already has it as φ U\[a,b\] ψ means.

use super::{separate, CompleteSplit, Piece, Role};
use crate::check::{FragmentSpec, SplitPlan};
use crate::ir::Interval;

/// The complete split of `fragment` at `plan`, of the conjuncts `keep` keeps.
pub fn split(fragment: &FragmentSpec<'_>, plan: &SplitPlan, keep: &dyn Fn(usize) -> bool) -> CompleteSplit {
    let mut form = separate::separate(fragment, plan, keep);
    form.form = super::Form::Complete;
    let conjuncts = fragment.conjuncts();
    let segments = form.segments.len();
    // Each progress conjunct's position among the progress conjuncts (its τ).
    let mut ordinal = vec![usize::MAX; conjuncts.len()];
    for (j, c) in fragment.progress().enumerate() {
        ordinal[c.index] = j;
    }
    let mut carry_in: Vec<Vec<Piece>> = vec![Vec::new(); segments];
    for z in 0..segments {
        let end = form.segments[z].end;
        let old = std::mem::take(&mut form.segments[z].pieces);
        let mut new = Vec::new();
        // Safety pieces stay.
        new.extend(old.iter().filter(|p| p.role == Role::Safety).cloned());
        // The progress conjuncts present in this segment, in conjunct order:
        // carry-in, the (cut) piece, carry-out. Both lists are in conjunct order
        // (separation emits conjuncts in order, and so does this loop for the
        // carry-ins it hands on), so one merge walks them: linear in the pieces,
        // not the spec's progress conjuncts times the pieces.
        let incoming = std::mem::take(&mut carry_in[z]);
        let progress: Vec<&Piece> = old.iter().filter(|p| p.role == Role::Progress).collect();
        debug_assert!(incoming.windows(2).all(|w| w[0].conjunct <= w[1].conjunct) && progress.windows(2).all(|w| w[0].conjunct <= w[1].conjunct));
        let (mut ci, mut pi) = (0, 0);
        while ci < incoming.len() || pi < progress.len() {
            let n = match (incoming.get(ci), progress.get(pi)) {
                (Some(a), Some(b)) => a.conjunct.min(b.conjunct),
                (Some(a), None) => a.conjunct,
                (None, Some(b)) => b.conjunct,
                (None, None) => break,
            };
            let (j, c) = (ordinal[n], &conjuncts[n]);
            let (window, body, tau) = (c.window(), c.body_length(), plan.tau()[j]);
            while ci < incoming.len() && incoming[ci].conjunct == n {
                new.push(incoming[ci].clone());
                ci += 1;
            }
            while pi < progress.len() && progress[pi].conjunct == n {
                let p = progress[pi];
                pi += 1;
                let i = p.interval;
                if i.b + window + body <= end {
                    new.push(p.clone());
                    continue;
                }
                let hi = (end as i64 - window as i64 - body as i64).min(i.b as i64);
                if hi >= i.a as i64 {
                    let cut = Interval::new(i.a, hi as u32);
                    new.push(Piece { formula: c.over(cut), interval: cut, role: Role::Progress, conjunct: n });
                }
                // τ ≤ c − ℓ and segments at least c long (validated) keep these in range.
                let out = Interval::new(end.saturating_sub(body + tau), end.saturating_sub(body));
                new.push(Piece { formula: c.gamma_eventually(out), interval: out, role: Role::CarryOut, conjunct: n });
                if z + 1 < segments {
                    let into = Interval::new(end, end + window.saturating_sub(body + tau));
                    carry_in[z + 1].push(Piece { formula: c.gamma_eventually(into), interval: into, role: Role::CarryIn, conjunct: n });
                }
            }
        }
        // A response piece G[p,q] (β | F[0,c] γ₂) whose answers could come after
        // κ_z keeps G[p, κ_z − c] (…) and, for each later step k, G[k,k]
        // (β | F[0, κ_z − k] γ₂): a trigger there is answered by κ_z.
        for p in old.iter().filter(|p| p.role == Role::Response) {
            let c = &conjuncts[p.conjunct];
            let (i, w) = (p.interval, c.window());
            if i.b + w <= end {
                new.push(p.clone());
                continue;
            }
            let hi = end as i64 - w as i64;
            if hi >= i.a as i64 {
                let cut = Interval::new(i.a, hi as u32);
                new.push(Piece { formula: c.over(cut), interval: cut, ..p.clone() });
            }
            for k in (hi + 1).max(i.a as i64) as u32..=i.b {
                let at = Interval::new(k, k);
                new.push(Piece { formula: c.response_piece(at, end - k), interval: at, ..p.clone() });
            }
        }
        form.segments[z].pieces = new;
        let start = form.segments[z].start;
        for target in form.segments[z].targets.iter_mut() {
            let Some(p) = target.take() else { continue };
            let c = &conjuncts[p.conjunct];
            let hold = c.window();
            let i = p.interval;
            let hi = (end as i64 - hold as i64).min(i.b as i64);
            if hi >= i.a as i64 {
                let cut = Interval::new(i.a, hi as u32);
                *target = Some(Piece { formula: c.until_piece(start, cut), interval: cut, ..p });
            }
        }
    }
    CompleteSplit(form)
}
