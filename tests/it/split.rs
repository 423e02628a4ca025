//! The split passes: the case study against the paper's listing, the text form
//! read back, exhaustive soundness for single conjuncts, and properties on
//! generated specs against the reference semantics.

use proptest::prelude::*;

use stlc::check::{split::Given, Limits, Program, SplitRequest};
use stlc::driver::analyse;
use stlc::ir::print;
use stlc::lower::{lower, Form, SplitForm};
use stlc::semantics::{satisfies, support};

fn program(src: &str) -> Program {
    let a = analyse(src.as_bytes(), &Limits::default(), false);
    a.program().unwrap_or_else(|| panic!("{src}\n{:?}", a.diagnostics)).clone()
}

fn case_study() -> (Program, stlc::syntax::ast::File) {
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/specs/robot_monitoring.stl")).unwrap();
    let a = analyse(src.as_bytes(), &Limits::default(), false);
    (a.program().unwrap().clone(), a.file.unwrap())
}

fn texts(p: &Program, form: &SplitForm) -> Vec<(Vec<String>, Vec<String>)> {
    let names = &p.models[0].states;
    form.segments
        .iter()
        .map(|s| {
            (
                s.pieces.iter().map(|x| print::formula(&x.formula, names)).collect(),
                s.targets.iter().map(|t| t.as_ref().map_or("false".into(), |x| print::formula(&x.formula, names))).collect(),
            )
        })
        .collect()
}

/// The expected split of `algorithms.md` (the paper's, with the γ_S typo in φ̄ᵗ₂
/// corrected to the charger).
#[test]
fn case_study_complete_split_is_the_papers() {
    let (p, _) = case_study();
    let spec = p.spec("monitoring").unwrap();
    let form = lower(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap(), Form::Complete);
    let got = texts(&p, &form);
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert_eq!(got[0], (s(&["G[0,15] SAFE", "G[0,10] F[0,5] TARGET", "F[12,15] TARGET"]), s(&["false"])));
    assert_eq!(
        got[1],
        (
            s(&["G[15,30] SAFE", "F[15,17] TARGET", "G[15,25] F[0,5] TARGET", "F[27,30] TARGET", "G[15,25] F[0,5] HOME", "F[27,30] HOME"]),
            s(&["F[20,27] G[0,3] CHARGER"])
        )
    );
    assert_eq!(
        got[2],
        (
            s(&["G[30,45] SAFE", "F[30,32] TARGET", "G[30,35] F[0,5] TARGET", "F[30,32] HOME", "G[30,40] F[0,5] HOME"]),
            s(&["F[30,42] G[0,3] CHARGER"])
        )
    );
}

#[test]
fn case_study_syntactic_separation() {
    let (p, _) = case_study();
    let spec = p.spec("monitoring").unwrap();
    let form = lower(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap(), Form::Syntactic);
    let got = texts(&p, &form);
    assert_eq!(got[0].0, vec!["G[0,15] SAFE", "G[0,15] F[0,5] TARGET"]);
    assert_eq!(got[1].0, vec!["G[15,30] SAFE", "G[15,30] F[0,5] TARGET", "G[15,30] F[0,5] HOME"]);
    assert_eq!(got[2].0, vec!["G[30,45] SAFE", "G[30,35] F[0,5] TARGET", "G[30,40] F[0,5] HOME"]);
    assert_eq!(got.iter().map(|g| g.1[0].clone()).collect::<Vec<_>>(), vec!["false", "F[20,30] G[0,3] CHARGER", "F[30,42] G[0,3] CHARGER"]);
}

#[test]
fn text_form_parses_back_to_the_same_segments() {
    let (p, file) = case_study();
    let spec = p.spec("monitoring").unwrap();
    for form in [Form::Syntactic, Form::Complete] {
        let split = lower(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap(), form);
        let text = stlc::emit::split::text(&file, &p, spec, &split, "specs/robot_monitoring.stl");
        let back = analyse(text.as_bytes(), &Limits::default(), true);
        assert!(back.diagnostics.is_empty(), "{text}\n{:?}", back.diagnostics);
        let bp = back.program().unwrap();
        for (z, _) in split.segments.iter().enumerate() {
            let seg = bp.spec(&format!("monitoring_{}", z + 1)).unwrap();
            assert_eq!(seg.formula.conjuncts().len(), split.segments[z].pieces.len());
            let names = &bp.models[0].states;
            assert_eq!(print::formula(&seg.formula, names), print::formula(&split.segment_formula(z), names));
        }
    }
}

/// Every trace that satisfies `split` satisfies `spec` (else a panic naming
/// `what` and the trace): how many traces were checked, and how many satisfied
/// the split.
fn assert_sound(split: &stlc::ir::Formula, spec: &stlc::ir::Formula, traces: &[Vec<Vec<f64>>], what: &str) -> (u64, u64) {
    let mut held = 0;
    for x in traces {
        if satisfies(split, x, 0) {
            held += 1;
            assert!(satisfies(spec, x, 0), "{what} unsound on {x:?}");
        }
    }
    (traces.len() as u64, held)
}

fn all_bit_traces(len: usize) -> impl Iterator<Item = Vec<Vec<f64>>> {
    (0u32..(1 << len)).map(move |bits| (0..len).map(|k| vec![((bits >> k) & 1) as f64]).collect())
}

/// All interior split point sets of size ≤ 2 for length `l`.
fn kappas(l: u32) -> Vec<Vec<u32>> {
    let mut out = vec![vec![0, l]];
    for a in 1..l {
        out.push(vec![0, a, l]);
        for b in a + 1..l {
            out.push(vec![0, a, b, l]);
        }
    }
    out
}

/// Soundness of the complete split, exhaustively: every single progress or
/// target conjunct with small bounds, every split the tool accepts (≤ 2 interior
/// points), every τ in 0..=c, every 0/1 trace.
#[test]
fn complete_split_is_sound_for_every_accepted_tau_exhaustively() {
    let mut checked = 0u64;
    let mut antecedent_held = 0u64;
    for (template, max_c) in [
        ("G[{a},{b}] F[0,{c}] x >= 1", 3u32),
        ("F[{a},{b}] G[0,{c}] x >= 1", 2),
        // Bounded bodies (beyond the paper): ℓ = L(ψ) plays the part of c.
        ("F[{a},{b}] (x >= 1 & F[1,{c}] x <= 0)", 2),
        ("F[{a},{b}] G[1,{c}] x >= 1", 2),
        ("G[{a},{b}] F[0,{c}] (x >= 1 & F[1,1] x <= 0)", 3),
        // An until (beyond the paper): no window c, one pass.
        ("x >= 1 U[{a},{b}] x <= 0", 1),
        // A response (beyond the paper): answers near a segment's end come by it.
        ("G[{a},{b}] (x >= 1 -> F[0,{c}] x <= 0)", 3),
    ] {
        for a in 0..=4u32 {
            for b in a..=5 {
                for c in 1..=max_c {
                    let f = template.replace("{a}", &a.to_string()).replace("{b}", &b.to_string()).replace("{c}", &c.to_string());
                    let p = program(&format!("model m {{ state x; }}\nspec s = {f};"));
                    let spec = &p.specs[0];
                    let l = spec.length;
                    let fragment = spec.fragment("test").unwrap();
                    let traces: Vec<Vec<Vec<f64>>> = all_bit_traces(l as usize + 1).collect();
                    for ks in kappas(l) {
                        for tau in 0..=c {
                            let given = |v: &[u32]| v.iter().map(|k| Given { value: *k as f64, span: spec.span }).collect::<Vec<_>>();
                            let Ok(plan) = stlc::check::split::validate(&fragment, &SplitRequest { points: given(&ks), tau: given(&[tau]), at: spec.span }, &Limits::default()) else {
                                continue;
                            };
                            let split = lower(&fragment, &plan, Form::Complete).formula();
                            let (n, held) = assert_sound(&split, &spec.formula, &traces, &format!("{f} split at {ks:?} tau {tau}"));
                            checked += n;
                            antecedent_held += held;
                        }
                    }
                }
            }
        }
    }
    assert!(checked > 100_000, "{checked}");
    assert!(antecedent_held > 10_000, "the check must see satisfying traces: {antecedent_held}");
}

// ----------------------------------------------------------------- generated specs

const GAMMAS: &[&str] = &["x >= 1", "x <= 0", "y >= 1", "(x >= 1 | y >= 1)", "(x >= 1 & y <= 0)", "!(y >= 1)"];

#[derive(Debug, Clone)]
struct Case {
    source: String,
    cuts: Vec<u32>,
    tau: Vec<u32>,
    traces: Vec<Vec<Vec<f64>>>,
}

fn conjunct() -> impl Strategy<Value = String> {
    let g = prop::sample::select(GAMMAS);
    prop_oneof![
        (0u32..12, 0u32..10, g.clone()).prop_map(|(a, w, g)| format!("G[{a},{}] {g}", a + w)),
        (0u32..12, 0u32..10, 1u32..5, g.clone()).prop_map(|(a, w, c, g)| format!("G[{a},{}] F[0,{c}] {g}", a + w)),
        (0u32..12, 0u32..10, 0u32..4, g.clone()).prop_map(|(a, w, c, g)| format!("F[{a},{}] G[0,{c}] {g}", a + w)),
        (0u32..12, 0u32..10, bounded_body()).prop_map(|(a, w, body)| format!("F[{a},{}] ({body})", a + w)),
        (0u32..12, 0u32..10, g.clone(), g.clone()).prop_map(|(a, w, g1, g2)| format!("({g1} U[{a},{}] {g2})", a + w)),
        (0u32..12, 0u32..10, 1u32..5, g.clone(), g.clone()).prop_map(|(a, w, c, g1, g2)| format!("G[{a},{}] ({g1} -> F[0,{c}] {g2})", a + w)),
        // A body longer than c is outside the fragment: such cases are skipped.
        (0u32..12, 0u32..10, 1u32..6, bounded_body()).prop_map(|(a, w, c, body)| format!("G[{a},{}] F[0,{c}] ({body})", a + w)),
    ]
}

/// Target bodies beyond the paper's G[0,c] γ: disjunctions of holds, until,
/// a G that starts late, a γ followed by an F.
fn bounded_body() -> impl Strategy<Value = String> {
    let g = || prop::sample::select(GAMMAS);
    prop_oneof![
        (0u32..4, g(), 0u32..4, g()).prop_map(|(c, g1, d, g2)| format!("G[0,{c}] {g1} | G[0,{d}] {g2}")),
        (0u32..4, g(), g()).prop_map(|(c, g1, g2)| format!("{g1} U[0,{c}] {g2}")),
        (1u32..3, 0u32..3, g()).prop_map(|(a, w, g)| format!("G[{a},{}] {g}", a + w)),
        (g(), 1u32..4, g()).prop_map(|(g1, c, g2)| format!("{g1} & F[1,{c}] {g2}")),
    ]
}

fn case() -> impl Strategy<Value = Case> {
    (prop::collection::vec(conjunct(), 1..5), prop::collection::vec(1u32..30, 0..4), prop::collection::vec(0u32..5, 4), 0.4f64..1.0)
        .prop_flat_map(|(cs, cuts, tau, p)| {
            let source = format!("model m {{ state x, y; }}\nspec s = {};", cs.join(" & "));
            let traces = prop::collection::vec(prop::collection::vec(prop::collection::vec(prop::bool::weighted(p), 2), 40), 24)
                .prop_map(|ts| ts.into_iter().map(|t| t.into_iter().map(|s| s.into_iter().map(|b| b as u8 as f64).collect()).collect()).collect());
            (Just(source), Just(cuts), Just(tau), traces)
        })
        .prop_map(|(source, cuts, tau, traces)| Case { source, cuts, tau, traces })
}

/// The split for a generated case, or `None` when the tool rejects its κ/τ.
fn split_of(c: &Case, p: &Program, form: Form) -> Option<SplitForm> {
    let spec = &p.specs[0];
    let l = spec.length;
    let mut ks: Vec<u32> = c.cuts.iter().copied().filter(|k| *k < l).collect();
    ks.push(0);
    ks.push(l);
    ks.sort();
    ks.dedup();
    let progress = spec.conjuncts.iter().filter(|c| c.kind_name() == "progress").count();
    let given = |v: &[u32]| v.iter().map(|k| Given { value: *k as f64, span: spec.span }).collect::<Vec<_>>();
    let fragment = spec.fragment("test").ok()?;
    let request = SplitRequest { points: given(&ks), tau: given(&c.tau[..progress.min(c.tau.len())]), at: spec.span };
    let plan = stlc::check::split::validate(&fragment, &request, &Limits::default()).ok()?;
    Some(lower(&fragment, &plan, form))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// (1) x ⊨ φ ⇔ x ⊨ syntactic separation of φ.
    #[test]
    fn syntactic_separation_is_equivalent(c in case()) {
        let p = program(&c.source);
        if let Some(sep) = split_of(&c, &p, Form::Syntactic) {
            let f = sep.formula();
            for x in &c.traces {
                prop_assert_eq!(satisfies(&p.specs[0].formula, x, 0), satisfies(&f, x, 0), "{} at {:?}", c.source, sep.plan);
            }
        }
    }

    /// (2) x ⊨ complete split ⇒ x ⊨ φ; (3) the segments' complete intervals lie in
    /// their segments, so they do not overlap (Lemma 2); (4) L(split) ≤ L(φ), and
    /// the split never needs a sample past L(φ). (Equality, which the paper states,
    /// fails when a carry-in F[κ, κ + c − τ] with τ > 0 replaces a progress window
    /// that ended at L: see `length_of_the_split_can_be_shorter`.)
    #[test]
    fn complete_split_is_sound_and_confined(c in case()) {
        let p = program(&c.source);
        let spec = &p.specs[0];
        if let Some(split) = split_of(&c, &p, Form::Complete) {
            let f = split.formula();
            for x in &c.traces {
                if satisfies(&f, x, 0) {
                    prop_assert!(satisfies(&spec.formula, x, 0), "{} at {:?} unsound on {:?}", c.source, split.plan, x);
                }
            }
            for s in &split.segments {
                for piece in s.pieces.iter().chain(s.targets.iter().flatten()).chain(s.pending.iter().flatten()).map(|p| &p.formula) {
                    let i = support(piece);
                    prop_assert!(s.start <= i.a && i.b <= s.end, "{} reads [{},{}] outside [{},{}]", c.source, i.a, i.b, s.start, s.end);
                }
            }
            prop_assert!(f.length() <= spec.length as u64);
        }
    }

    /// (5) A segment lowered alone from the conjuncts that reach it (what the
    /// automatic split prices) is the segment of the whole complete split.
    #[test]
    fn a_segment_lowered_alone_is_the_whole_splits(c in case()) {
        let p = program(&c.source);
        if let Some(split) = split_of(&c, &p, Form::Complete) {
            let fragment = p.specs[0].fragment("test").unwrap();
            for s in &split.segments {
                let alone = stlc::lower::complete_segment(&fragment, s.start, s.end, split.plan.tau());
                prop_assert_eq!(&alone, s, "{} at {:?}", c.source, split.plan);
            }
        }
    }
}

#[test]
fn length_of_the_split_can_be_shorter() {
    let p = program("model m { state x; }\nspec s = G[0,10] F[0,5] x >= 1;\nsplit s at 0, 10, 15 tau 3;");
    let spec = &p.specs[0];
    let split = lower(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap(), Form::Complete);
    assert_eq!(spec.length, 15);
    assert_eq!(split.formula().length(), 12, "the carry-in F[10,12] ends before L");
    let (cp, _) = case_study();
    let cs = cp.spec("monitoring").unwrap();
    assert_eq!(lower(&cs.fragment("test").unwrap(), cs.split.as_ref().unwrap(), Form::Complete).formula().length(), 45);
}

#[test]
fn target_ending_at_a_split_point_stays_in_its_segment() {
    // As eq. 9 has it: the piece [4,10] lies in segment 1 and is clipped to end by
    // κ₁ − c = 8; segment 2 has no piece (conservative: a start at 10 is lost).
    let p = program("model m { state x; }\nspec s = G[0,20] x >= 0 & F[4,10] G[0,2] x >= 1;\nsplit s at 0, 10, 20;");
    let spec = &p.specs[0];
    let split = lower(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap(), Form::Complete);
    let t = texts(&p, &split);
    assert_eq!(t[0].1, vec!["F[4,8] G[0,2] x >= 1"]);
    assert_eq!(t[1].1, vec!["false"]);
}

/// The separation's cut of one interval, read off its definition: every point
/// strictly inside cuts it, and each piece goes to the segment holding its
/// start (the last segment from the last point on).
fn pieces_by_definition(a: u32, b: u32, points: &[u32]) -> Vec<(usize, stlc::ir::Interval)> {
    let segments = points.len() - 1;
    let mut cuts = vec![a];
    cuts.extend(points.iter().copied().filter(|k| *k > a && *k < b));
    cuts.push(b);
    let mut out: Vec<_> = cuts.windows(2).map(|w| (points.windows(2).position(|s| s[0] <= w[0] && w[0] < s[1]).unwrap_or(segments - 1), stlc::ir::Interval::new(w[0], w[1]))).collect();
    if a == b {
        out.truncate(1);
    }
    out
}

proptest! {
    /// `pieces` (binary searches) cuts as the definition does, at and between
    /// points, for point intervals and intervals past the last point.
    #[test]
    fn pieces_cut_as_the_definition_does(gaps in prop::collection::vec(1u32..6, 1..12), a in 0u32..70, len in 0u32..30) {
        let mut points = vec![0];
        for g in gaps {
            points.push(points.last().unwrap() + g);
        }
        let b = a + len;
        prop_assert_eq!(stlc::check::split::pieces(stlc::ir::Interval::new(a, b), &points), pieces_by_definition(a, b, &points));
    }
}

/// Soundness of the carries of a progress conjunct whose body reads ℓ = 2 steps
/// (beyond the paper), exhaustively: every accepted split and τ (0..=c − ℓ, the
/// bound that makes the carry-in reach far enough), every 0/1 trace.
#[test]
fn progress_with_a_body_is_sound_for_every_accepted_tau_exhaustively() {
    let (mut checked, mut antecedent_held) = (0u64, 0u64);
    for a in 0..=2u32 {
        for b in a..=5 {
            for c in 2..=4u32 {
                let f = format!("G[{a},{b}] F[0,{c}] (x >= 1 & F[2,2] x <= 0)");
                let p = program(&format!("model m {{ state x; }}\nspec s = {f};"));
                let spec = &p.specs[0];
                let fragment = spec.fragment("test").unwrap();
                let traces: Vec<Vec<Vec<f64>>> = all_bit_traces(spec.length as usize + 1).collect();
                for ks in kappas(spec.length) {
                    for tau in 0..=c {
                        let given = |v: &[u32]| v.iter().map(|k| Given { value: *k as f64, span: spec.span }).collect::<Vec<_>>();
                        let request = SplitRequest { points: given(&ks), tau: given(&[tau]), at: spec.span };
                        let Ok(plan) = stlc::check::split::validate(&fragment, &request, &Limits::default()) else { continue };
                        assert!(tau + 2 <= c, "{f}: τ = {tau} accepted");
                        let split = lower(&fragment, &plan, Form::Complete).formula();
                        let (n, held) = assert_sound(&split, &spec.formula, &traces, &format!("{f} split at {ks:?} tau {tau}"));
                        checked += n;
                        antecedent_held += held;
                    }
                }
            }
        }
    }
    assert!(checked > 100_000 && antecedent_held > 1_000, "{checked} {antecedent_held}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// A spec's alternatives (its top-level disjunctions distributed) each
    /// imply it, are in the fragment and keep its length; when none was left
    /// out, their disjunction is the spec.
    #[test]
    fn alternatives_imply_the_spec(cs in prop::collection::vec(conjunct(), 1..3), either in prop::collection::vec(conjunct(), 2..4), c in case()) {
        let source = format!("model m {{ state x, y; }}\nspec s = {} & ({});", cs.join(" & "), either.join(" | "));
        let p = program(&source);
        let spec = &p.specs[0];
        let alternatives = spec.alternatives();
        for alt in &alternatives {
            prop_assert!(alt.in_fragment());
            prop_assert_eq!(alt.length, spec.length);
        }
        let whole = alternatives.len() == either.len();
        for x in &c.traces {
            let any = alternatives.iter().any(|a| satisfies(&a.formula, x, 0));
            if any {
                prop_assert!(satisfies(&spec.formula, x, 0), "{} alternative holds, spec does not on {:?}", source, x);
            }
            if whole && !spec.in_fragment() {
                prop_assert_eq!(any, satisfies(&spec.formula, x, 0), "{}", source);
            }
        }
    }
}

/// A progress conjunct with a body of length ℓ: τ above c − ℓ and segments
/// shorter than c + ℓ are refused with their codes, naming the body.
#[test]
fn a_progress_body_bounds_tau_and_segment_lengths() {
    let p = program("model m { state x; }\nspec s = G[0,10] F[0,4] (x >= 1 & F[1,2] x <= 0);");
    let spec = &p.specs[0];
    let fragment = spec.fragment("test").unwrap();
    let given = |v: &[u32]| v.iter().map(|k| Given { value: *k as f64, span: spec.span }).collect::<Vec<_>>();
    let try_split = |ks: &[u32], tau: &[u32]| stlc::check::split::validate(&fragment, &SplitRequest { points: given(ks), tau: given(tau), at: spec.span }, &Limits::default());
    let errs = try_split(&[0, 8, 16], &[3]).unwrap_err();
    assert_eq!(errs[0].code.0, "E0406");
    assert!(errs[0].message.contains("outside 0..2"), "{}", errs[0].message);
    let errs = try_split(&[0, 5, 16], &[1]).unwrap_err();
    assert_eq!(errs[0].code.0, "E0405");
    assert!(errs[0].message.contains("c + ℓ = 6 (window 4, body 2 steps)"), "{}", errs[0].message);
    assert_eq!(try_split(&[0, 8, 16], &[2]).unwrap().tau(), [2]);
}
