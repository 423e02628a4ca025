//! MIP starts (`encode_with_start`, `stlc synth --mode monolithic --warm-start`):
//! the start built from a trajectory meets every row and bound of its MILP exactly
//! when the trajectory satisfies the formula, and a solver handed one keeps it.

use proptest::prelude::*;

use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::milp::{Model, Sense};
use stlc::semantics;
use stlc::synth::encode::{encode_with_start, simulate};
use stlc::synth::Objective;

use super::common::{code, scratch, stlc, text};
use super::gen::affine_formula_text;

/// The largest amount by which `values` misses a bound, an integrality or a row of `m`.
fn violation(m: &Model, values: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for (v, x) in m.vars.iter().zip(values) {
        worst = worst.max(v.lo - x).max(x - v.hi);
        if v.integer {
            worst = worst.max((x - x.round()).abs());
        }
    }
    for r in &m.rows {
        let a: f64 = r.terms.iter().map(|(v, c)| c * values[*v]).sum();
        worst = worst.max(match r.sense {
            Sense::Ge => r.rhs - a,
            Sense::Le => a - r.rhs,
            Sense::Eq => (a - r.rhs).abs(),
        });
    }
    worst
}

const PLANT: &str = "model m { state x, y; input ux in [-1, 1]; input uy in [-1, 1]; x' = x + ux; y' = y + uy; init x = 0, y = 0; }\n";

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// Over the whole horizon, a trajectory gives a start exactly when its
    /// robustness (the reference semantics) is positive — either way at 0 — and the
    /// start meets every row: the encoding accepts every satisfying trajectory,
    /// with every binary set from what it stands for.
    #[test]
    fn a_trajectory_starts_its_milp_exactly_when_its_robustness_is_positive(
        text in affine_formula_text(),
        // Formulas of four nested windows of at most 12 steps: L ≤ 48.
        steps in prop::collection::vec((-2i32..3, -2i32..3), 64),
        robustness in any::<bool>(),
    ) {
        let src = format!("{PLANT}spec s = {text};");
        let a = analyse(src.as_bytes(), &Limits::default(), false);
        let p = a.program().unwrap();
        let spec = &p.specs[0];
        let plant = p.model_of(spec).plant().unwrap();
        let l = spec.length as usize;
        prop_assume!(l <= steps.len());
        let inputs: Vec<Vec<f64>> = steps[..l].iter().map(|(a, b)| vec![f64::from(*a) / 2.0, f64::from(*b) / 2.0]).collect();
        let objective = if robustness { Objective::Robustness } else { Objective::Effort { weight: 1.0 } };
        let enc = encode_with_start(&plant, &[&spec.formula], 0, l, &[0.0, 0.0], objective, 0.0, &inputs);
        let states = simulate(&plant, &[0.0, 0.0], &inputs);
        // The MILP reads a formula by its robustness (ρ ≥ 0 holds), and a
        // negated predicate with a few 10⁻⁶ to spare (its strictness): compare
        // with the sign of the robustness away from 0, where that does not tell.
        let r = semantics::robustness(&spec.formula, &states, 0);
        if !(0.0..=1e-3).contains(&r) {
            prop_assert_eq!(enc.start.is_some(), r > 0.0, "{}: start {:?}, robustness {}", text, enc.start.is_some(), r);
        }
        if let Some(start) = &enc.start {
            let worst = violation(&enc.model, start);
            prop_assert!(worst <= 1e-9, "{}: the start misses a row or bound by {}", text, worst);
            // ρ is as large as the trajectory allows, within its bound: the
            // robustness itself, less a negated predicate's few 10⁻⁶.
            let rho = enc.model.vars.iter().position(|v| v.name == "rho").unwrap();
            let expected = semantics::robustness(&spec.formula, &states, 0).min(enc.model.vars[rho].hi);
            let short = expected - start[rho];
            let room = if text.contains('!') || text.contains("->") { 1e-3 } else { 1e-9 };
            prop_assert!((-1e-9..=room).contains(&short), "{}: ρ {} for robustness {}", text, start[rho], expected);
        }
    }
}

/// A segment's encoding (start after step 0, with a margin on every later
/// predicate) reads the margin as its rows do: a trajectory that holds with room
/// to spare starts it, one that holds only with less than the margin does not.
#[test]
fn a_start_respects_the_margin_after_the_first_step() {
    let src = format!("{PLANT}spec s = F[0,3] x >= 2;");
    let a = analyse(src.as_bytes(), &Limits::default(), false);
    let p = a.program().unwrap();
    let spec = &p.specs[0];
    let plant = p.model_of(spec).plant().unwrap();
    let up = |v: f64| vec![vec![v, 0.0], vec![v, 0.0], vec![0.0, 0.0]];
    // From x = 0, two steps of +1 reach x = 2 exactly: enough without a margin,
    // not with one of 1e-3; from x = 0.5 they reach 2.5, enough either way.
    let exact = encode_with_start(&plant, &[&spec.formula], 0, 3, &[0.0, 0.0], Objective::Feasibility, 0.0, &up(1.0));
    assert!(exact.start.is_some());
    let short = encode_with_start(&plant, &[&spec.formula], 0, 3, &[0.0, 0.0], Objective::Feasibility, 1e-3, &up(1.0));
    assert!(short.start.is_none());
    let room = encode_with_start(&plant, &[&spec.formula], 0, 3, &[0.5, 0.0], Objective::Feasibility, 1e-3, &up(1.0));
    let start = room.start.expect("x reaches 2.5");
    assert!(violation(&room.model, &start) <= 1e-12);
    // Inputs for the wrong number of steps give no start.
    assert!(encode_with_start(&plant, &[&spec.formula], 0, 3, &[0.0, 0.0], Objective::Feasibility, 0.0, &up(1.0)[..2]).start.is_none());
}

/// `stlc synth --mode monolithic --warm-start` runs modular synthesis, starts the
/// monolithic MILP from its trajectory and says so; the result is checked against
/// the spec like any other. With a second to solve, microlp returns the start's
/// objective or better instead of timing out.
#[test]
fn the_cli_warm_starts_the_monolithic_milp_from_the_modular_trajectory() {
    let dir = scratch("warm");
    let stats = dir.join("stats.json");
    let out = stlc(&["synth", "specs/robot_monitoring.stl", "--mode", "monolithic", "--warm-start", "--solver", "microlp", "--time-limit", "1", "--stats", stats.to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("(monolithic, solver microlp)") && stdout.contains("started from a solution of objective 19"), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let problems = json["problems"].as_array().unwrap();
    let last = problems.last().unwrap();
    assert_eq!(last["label"], "monolithic");
    assert_eq!(last["started_from"], 19.0);
    assert!(problems[..problems.len() - 1].iter().all(|p| p["label"].as_str().unwrap().starts_with("segment") && p["started_from"].is_null()));
    assert!(json["objective"].as_f64().unwrap() <= 19.0 + 1e-9);
    assert_eq!(json["status"], "satisfied");
    // Without modular mode to start from, the flag is a usage error.
    let out = stlc(&["synth", "specs/robot_monitoring.stl", "--warm-start"]);
    assert_eq!(code(&out), 2);
    assert!(text(&out.stderr).contains("--warm-start"));
    std::fs::remove_dir_all(&dir).unwrap();
}
