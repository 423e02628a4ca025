//! Automatic split points: the search is optimal for its documented cost
//! (checked against brute force over every split of short specs), its prices are
//! the real encoder's sizes, its splits are valid and read back, and on the case
//! study it does no worse than the paper's split.

use proptest::prelude::*;

use stlc::check::{Limits, Program};
use stlc::driver::analyse;
use stlc::synth::autosplit::{choose, Cost, Pricer, PricingModel};
use stlc::synth::{segment_encoding, Objective};

const EFFORT: Objective = Objective::Effort { weight: 1.0 };

fn program(src: &str) -> Program {
    let a = analyse(src.as_bytes(), &Limits::default(), false);
    a.program().unwrap_or_else(|| panic!("{src}\n{:?}", a.diagnostics)).clone()
}

fn shipped(name: &str) -> Program {
    program(&std::fs::read_to_string(format!("{}/specs/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap())
}

/// The documented order: largest binaries, then segments, then largest rows.
fn key(costs: &[Cost]) -> (usize, usize, usize) {
    (costs.iter().map(|c| c.binaries).max().unwrap(), costs.len(), costs.iter().map(|c| c.rows).max().unwrap())
}

#[test]
fn prices_are_the_real_encoders_sizes() {
    for name in ["robot_monitoring.stl", "double_integrator.stl", "thermal_zone.stl", "warehouse_patrol.stl"] {
        let p = shipped(name);
        let spec = &p.specs[0];
        let model = p.model_of(spec);
        let plant = model.plant().unwrap();
        let fragment = spec.fragment("test").unwrap();
        let auto = choose(&fragment, model, None, EFFORT, &Limits::default()).unwrap();
        let split = stlc::lower::complete(&fragment, &auto.plan);
        assert_eq!(auto.segments.len(), split.segments.len());
        for (z, priced) in auto.segments.iter().enumerate() {
            let size = segment_encoding(&plant, &split, z, plant.init, EFFORT).model.size();
            assert_eq!((priced.cost.binaries, priced.cost.rows), (size.binaries, size.constraints), "{name} segment {}", z + 1);
        }
    }
}

#[test]
fn case_study_split_is_no_larger_than_the_papers() {
    let p = shipped("robot_monitoring.stl");
    let spec = &p.specs[0];
    let fragment = spec.fragment("test").unwrap();
    let auto = choose(&fragment, p.model_of(spec), None, EFFORT, &Limits::default()).unwrap();
    let alternatives = stlc::synth::autosplit::alternatives(&fragment, p.model_of(spec), &auto.plan, EFFORT, &Limits::default());
    let declared = alternatives.iter().find(|c| c.label == "declared").expect("the declared split is compared");
    assert_eq!(declared.points, vec![0, 15, 30, 45]);
    let paper = declared.largest().unwrap();
    assert!(auto.largest().binaries <= paper.binaries, "{:?} vs the paper's {paper:?}", auto.largest());
    // Every alternative that is a candidate costs at least as much.
    let chosen = key(&auto.segments.iter().map(|s| s.cost).collect::<Vec<_>>());
    assert!(alternatives.len() >= 5, "{alternatives:?}");
    for c in &alternatives {
        if let Ok(segs) = &c.priced {
            assert!(chosen <= key(&segs.iter().map(|s| s.cost).collect::<Vec<_>>()), "{} beats the choice", c.label);
        }
    }
    assert_eq!(auto.plan.tau(), &[3, 3]);
}

/// Every split of [0, L] (2^(L−1) of them) that Lemma 2 allows, priced; the best
/// by the documented key, and whether every target keeps a piece in it.
fn brute_force(pricer: &mut Pricer<'_>, l: u32) -> Option<((usize, usize, usize), bool)> {
    let mut best: Option<((usize, usize, usize), bool)> = None;
    for mask in 0u32..(1 << (l - 1)) {
        let mut points = vec![0];
        points.extend((1..l).filter(|k| mask & (1 << (k - 1)) != 0));
        points.push(l);
        if let Ok(segs) = pricer.price_segments(&points) {
            let k = key(&segs.iter().map(|s| s.cost).collect::<Vec<_>>());
            if best.is_none_or(|b| k < b.0) {
                best = Some((k, pricer.price_split(&points).is_ok()));
            }
        }
    }
    best
}

const GAMMAS: &[&str] = &["x > 0.5", "y > 0.5", "(x > 0.5 & y > 0.5)", "(x > 0.5 | y < 0.5)"];

fn conjunct() -> impl Strategy<Value = String> {
    let g = prop::sample::select(GAMMAS);
    prop_oneof![
        (0u32..6, 0u32..6, g.clone()).prop_map(|(a, w, g)| format!("G[{a},{}] {g}", a + w)),
        (0u32..6, 0u32..6, 1u32..4, g.clone()).prop_map(|(a, w, c, g)| format!("G[{a},{}] F[0,{c}] {g}", a + w)),
        (0u32..6, 0u32..6, 0u32..3, g).prop_map(|(a, w, c, g)| format!("F[{a},{}] G[0,{c}] {g}", a + w)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, .. ProptestConfig::default() })]

    /// On specs short enough to enumerate every split, the search finds the
    /// optimum of its cost, and its split is valid and reads back as text.
    #[test]
    fn the_search_finds_the_cheapest_split(cs in prop::collection::vec(conjunct(), 1..4)) {
        let src = format!("model m {{ state x, y; input u in [-1, 1]; x' = x + u; y' = y - u; init x = 0, y = 0; }}\nspec s for m = {};", cs.join(" & "));
        let p = program(&src);
        let spec = &p.specs[0];
        prop_assume!(spec.length >= 2 && spec.length <= 14);
        let model = p.model_of(spec);
        let fragment = spec.fragment("test").unwrap();
        let auto = choose(&fragment, model, None, EFFORT, &Limits::default()).unwrap();
        let pricing = PricingModel::new(model);
        let mut pricer = Pricer::new(&fragment, model, &pricing, None, EFFORT, &Limits::default()).unwrap();
        let (optimum, serves_targets) = brute_force(&mut pricer, spec.length).expect("one segment is always a candidate");
        let chosen = key(&auto.segments.iter().map(|s| s.cost).collect::<Vec<_>>());
        prop_assert!(pricer.price_split(auto.plan.points()).is_ok(), "{} chose {:?}, not a candidate", src, auto.plan.points());
        // The optimum over Lemma-2 splits is found exactly when it keeps every
        // target; otherwise the choice is a candidate no cheaper than it.
        if serves_targets {
            prop_assert_eq!(chosen, optimum, "{} chose {:?}", src, auto.plan.points());
        } else {
            prop_assert!(chosen >= optimum);
        }
        // Its text form checks, with one spec per segment.
        let split = stlc::lower::complete(&fragment, &auto.plan);
        let a = analyse(src.as_bytes(), &Limits::default(), false);
        let text = stlc::emit::split::text(a.file.as_ref().unwrap(), &p, spec, &split, "gen.stl");
        let back = program(&text);
        prop_assert!(back.specs.len() >= auto.segments.len());
    }
}

/// Synthesise `file` (no `split` declaration) with an automatic split, then
/// check the trajectory with `stlc monitor`, which evaluates the original spec
/// with the reference semantics.
fn synth_and_monitor(file: &str, extra: &[&str]) -> (String, String) {
    use super::common::{code, scratch, stlc, text};
    let dir = scratch(&format!("auto-{}", file.replace(['/', '.'], "_")));
    let csv = dir.join("t.csv");
    // microlp in every build: which merges happen depends on the solutions found.
    let mut args = vec!["synth", file, "--solver", "microlp", "--out", csv.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = stlc(&args);
    assert_eq!(code(&o), 0, "{}\n{}", text(&o.stdout), text(&o.stderr));
    let m = stlc(&["monitor", file, csv.to_str().unwrap()]);
    assert_eq!(code(&m), 0, "{}", text(&m.stdout));
    assert!(text(&m.stdout).contains("at step 0: satisfied"), "{}", text(&m.stdout));
    (text(&o.stdout), text(&o.stderr))
}

#[test]
fn a_split_whose_target_is_never_met_is_made_coarser_until_it_is() {
    let (out, err) = synth_and_monitor("tests/data/far_dock.stl", &[]);
    assert!(err.contains("split chosen automatically: 0,"), "{err}");
    assert!(err.contains("failed (a target was not met); merging segments into"), "{err}");
    assert!(out.contains("split that worked: 0,"), "{out}");
}

#[test]
fn a_split_with_an_infeasible_segment_is_made_coarser_until_it_is_not() {
    // The case study without its split: with the robustness objective the
    // finest split leaves a segment with no solution.
    let dir = super::common::scratch("auto-case");
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/specs/robot_monitoring.stl")).unwrap();
    let file = dir.join("case.stl");
    std::fs::write(&file, src.lines().filter(|l| !l.starts_with("split")).collect::<Vec<_>>().join("\n")).unwrap();
    let (out, err) = synth_and_monitor(file.to_str().unwrap(), &["--objective", "robustness"]);
    assert!(err.contains("failed (a segment has no solution); merging segments into"), "{err}");
    assert!(out.contains("split that worked: 0,"), "{out}");
}

/// A trajectory that meets a split only up to round-off is merged where it
/// misses the split exactly: the first segment it fails, else the first target
/// none of whose pieces it meets.
#[test]
fn round_off_is_located_at_the_segment_or_target_it_misses() {
    use stlc::synth::autosplit::Failure;
    use stlc::synth::round_off_failure;
    let src = "model m { state x; }\nspec s = G[0,5] x >= 0 & G[6,11] x >= 1 & F[0,9] G[0,1] x >= 3;\nsplit s at 0, 6, 11;\n";
    let p = program(src);
    let spec = &p.specs[0];
    let fragment = spec.fragment("test").unwrap();
    let plan = spec.split.clone().expect("declared");
    let split = stlc::lower::complete(&fragment, &plan);
    let trace = |xs: &[f64]| xs.iter().map(|x| vec![*x]).collect::<Vec<_>>();
    let good = [0.0, 3.0, 3.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
    assert!(stlc::semantics::satisfies(&spec.formula, &trace(&good), 0));
    assert_eq!(round_off_failure(&split, &trace(&good)), None);
    // Step 8 a hair below 1: the second segment.
    let mut second = good;
    second[8] = 1.0 - 1e-12;
    assert_eq!(round_off_failure(&split, &trace(&second)), Some(Failure::Segment(1)));
    // Step 0 a hair below 0: the first, though the second fails too.
    let mut first = second;
    first[0] = -1e-12;
    assert_eq!(round_off_failure(&split, &trace(&first)), Some(Failure::Segment(0)));
    // The target held for one step instead of two: conjunct 2.
    let mut target = good;
    target[2] = 3.0 - 1e-12;
    assert_eq!(round_off_failure(&split, &trace(&target)), Some(Failure::Target(2)));
}

/// A reach-avoid mission (no progress conjuncts): the goal is at least 6 steps
/// away by the reachable boxes (p ≥ 7 from 1 with |a| ≤ 0.5 needs
/// 0.25 t (t − 1) ≥ 6), so no segment is shorter — one-step segments, the
/// cheapest, would each be solved from where the last stopped and never head
/// for the goal — and modular synthesis meets it on the first split tried.
#[test]
fn reach_only_missions_start_from_segments_that_can_reach_a_target() {
    let src = "model di { state px, py, vx, vy; input ux in [-0.5, 0.5]; input uy in [-0.5, 0.5];\n\
               px' = px + vx; py' = py + vy; vx' = vx + ux; vy' = vy + uy; init px = 1, py = 2, vx = 0, vy = 0; }\n\
               region GOAL = box { px in [7, 8], py in [8, 9] };\n\
               region WALL = box { px in [3, 5], py in [4, 6] };\n\
               spec reach for di = G[0,14] !WALL & F[0,14] GOAL;\n";
    let p = program(src);
    let spec = &p.specs[0];
    let model = p.model_of(spec);
    let fragment = spec.fragment("test").unwrap();
    assert_eq!(stlc::synth::autosplit::reach_steps(&fragment, model), 6);
    let auto = choose(&fragment, model, None, EFFORT, &Limits::default()).unwrap();
    let points = auto.plan.points();
    assert!(points.windows(2).all(|w| w[1] - w[0] >= 6), "{points:?}");
    let options = stlc::synth::Options { objective: EFFORT, time_limit: 20.0, backend: stlc::milp::solve::Backend::best_available(), reuse_repeats: true, interrupt: None };
    let (r, _, tried) = stlc::synth::synthesise_coarsening(&model.plant().unwrap(), &fragment, auto.plan.clone(), true, &options, &Limits::default(), &mut |_| {}, &mut |_| {}).unwrap();
    assert_eq!(r.outcome, stlc::synth::Outcome::Satisfied, "{}", r.message);
    assert!(stlc::semantics::satisfies(&spec.formula, &r.trajectory.unwrap().states, 0));
    assert!(tried.len() <= 1, "{} splits failed first", tried.len());
    // A goal beyond reach of the boxes by the deadline: no limit is invented.
    let far = program(&src.replace("px in [7, 8], py in [8, 9]", "px in [70, 80], py in [8, 9]"));
    let fragment = far.specs[0].fragment("test").unwrap();
    assert_eq!(stlc::synth::autosplit::reach_steps(&fragment, far.model_of(&far.specs[0])), 1);
}
