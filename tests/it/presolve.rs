//! Infeasibility proofs before branching (`milp::presolve`): never a proof for a
//! model that has a solution (brute force over binaries; microlp on encodings of
//! generated formulas), and a proof where the case study needs one.

use proptest::prelude::*;

use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::milp::presolve::{refute, Verdict};
use stlc::milp::solve::{solve, Backend, Status};
use stlc::milp::{Model, Sense};
use stlc::synth::Objective;

use super::common::{code, scratch, stlc, text};
use super::gen::affine_formula_text;

/// Whether some 0/1 assignment meets every row (brute force).
fn has_solution(m: &Model) -> bool {
    let n = m.vars.len();
    (0u32..1 << n).any(|bits| {
        let x = |v: usize| f64::from((bits >> v) & 1);
        m.rows.iter().all(|r| {
            let a: f64 = r.terms.iter().map(|(v, c)| c * x(*v)).sum();
            match r.sense {
                Sense::Ge => a >= r.rhs,
                Sense::Le => a <= r.rhs,
                Sense::Eq => a == r.rhs,
            }
        })
    })
}

fn binary_model() -> impl Strategy<Value = Model> {
    let row = (prop::collection::vec((0usize..8, -3i32..4), 1..5), prop::sample::select(vec![Sense::Ge, Sense::Le, Sense::Eq]), -3i32..4);
    (1usize..9, prop::collection::vec(row, 1..7)).prop_map(|(n, rows)| {
        let mut m = Model::default();
        for i in 0..n {
            m.binary(format!("b{i}"));
        }
        for (i, (terms, sense, rhs)) in rows.into_iter().enumerate() {
            m.row(format!("r{i}"), terms.into_iter().map(|(v, c)| (v % n, f64::from(c))).collect(), sense, f64::from(rhs));
        }
        m
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// A refuted 0/1 model has no solution.
    #[test]
    fn a_refuted_binary_model_has_no_solution(m in binary_model()) {
        if refute(&m) == Verdict::Infeasible {
            prop_assert!(!has_solution(&m), "{:?}", m.rows);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// The encoding of a generated formula over a two-integrator robot: refuted
    /// only where microlp finds no solution either.
    #[test]
    fn a_refuted_encoding_has_no_solution(text in affine_formula_text()) {
        let src = format!("model m {{ state x, y; input ux in [-1, 1]; input uy in [-1, 1]; x' = x + ux; y' = y + uy; init x = 0, y = 0; }}\nspec s = {text};");
        let a = analyse(src.as_bytes(), &Limits::default(), false);
        let p = a.program().unwrap();
        let spec = &p.specs[0];
        let plant = p.model_of(spec).plant().unwrap();
        let enc = stlc::synth::monolithic_encoding(&plant, spec, &[0.0, 0.0], Objective::Feasibility);
        if refute(&enc.model) == Verdict::Infeasible {
            let out = solve(&enc.model, Backend::Microlp, 5.0);
            prop_assert!(matches!(out.status, Status::Infeasible | Status::Timeout), "{}: refuted, but microlp: {:?}", text, out.status);
        }
    }
}

/// It refutes what it should: rows no 0/1 point meets, propagated through a chain.
#[test]
fn chains_of_implications_are_refuted() {
    let mut m = Model::default();
    let b: Vec<usize> = (0..6).map(|i| m.binary(format!("b{i}"))).collect();
    // b0 = 1; b_{i+1} ≥ b_i; b5 = 0.
    m.row("start", vec![(b[0], 1.0)], Sense::Ge, 1.0);
    for i in 0..5 {
        m.row(format!("chain{i}"), vec![(b[i + 1], 1.0), (b[i], -1.0)], Sense::Ge, 0.0);
    }
    m.row("end", vec![(b[5], 1.0)], Sense::Le, 0.0);
    assert_eq!(refute(&m), Verdict::Infeasible);
    // Without the last row it has a solution and is not refuted.
    m.rows.pop();
    assert_eq!(refute(&m), Verdict::Open);
    // A continuous x ∈ [0, 10] with x ≥ 3 + 4 b0 and x ≤ 6: b0 = 1 is impossible;
    // with b0 forced it is refuted by probing's propagation.
    let mut m = Model::default();
    let b0 = m.binary("b0");
    let x = m.var("x", 0.0, 10.0);
    m.row("lift", vec![(x, 1.0), (b0, -4.0)], Sense::Ge, 3.0);
    m.row("cap", vec![(x, 1.0)], Sense::Le, 6.0);
    assert_eq!(refute(&m), Verdict::Open);
    m.row("force", vec![(b0, 1.0)], Sense::Ge, 1.0);
    assert_eq!(refute(&m), Verdict::Infeasible);
}

/// The case study's "segment 2 with target" (the charger cannot be held for
/// four steps between two TARGET visits at most five steps apart) is refuted
/// before branching, and the run's statistics say so.
#[test]
fn the_case_studys_second_segment_with_target_is_refuted() {
    let dir = scratch("presolve");
    let stats = dir.join("stats.json");
    let out = stlc(&["synth", "specs/robot_monitoring.stl", "--stats", stats.to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("segment 2 with target") && stdout.contains("refuted by probing"));
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let problems = json["problems"].as_array().unwrap();
    let refuted: Vec<&str> = problems.iter().filter(|p| p["refuted"] == true).map(|p| p["label"].as_str().unwrap()).collect();
    assert_eq!(refuted, ["segment 2 with target"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// With HiGHS, the refuted model is infeasible for the solver too.
#[cfg(feature = "highs")]
#[test]
fn highs_agrees_with_the_case_study_refutation() {
    let a = analyse(&std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/specs/robot_monitoring.stl")).unwrap(), &Limits::default(), false);
    let p = a.program().unwrap();
    let spec = &p.specs[0];
    let plant = p.model_of(spec).plant().unwrap();
    let split = stlc::lower::complete(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap());
    // Segment 1's end state as synthesised by the run above is not needed: from
    // any start reachable at step 15 the segment cannot meet its target.
    let enc = stlc::synth::segment_encoding_from_reachable(&plant, &split, 1, Objective::Feasibility);
    assert_eq!(refute(&enc.model), Verdict::Infeasible);
    assert_eq!(solve(&enc.model, Backend::Highs, 60.0).status, Status::Infeasible);
}
