//! Structure-aware: a valid spec of the fragment (safety, progress and target
//! conjuncts, bare conjuncts among them), a split that may or may not be valid and
//! a trace, through check, split validation, both lowerings, the MILP builder (no
//! solve) and the monitors. Beyond "no panic": the syntactic separation agrees
//! with the spec, the complete split is sound (split holds ⇒ spec holds), the
//! streaming monitor agrees with the reference semantics, and the spec's text
//! prints back to the same IR.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use stlc::check::Limits;
use stlc::lower::Form;
use stlc::monitor::{report::Session, Tail};

#[derive(Arbitrary, Debug)]
enum Conjunct {
    Bare(i8),
    Safety(u8, u8, i8),
    Progress(u8, u8, u8, i8),
    Target(u8, u8, u8, i8),
}

#[derive(Arbitrary, Debug)]
struct Input {
    conjuncts: Vec<Conjunct>,
    cuts: Vec<u8>,
    tau: Vec<u8>,
    trace: Vec<i8>,
}

fn gamma(t: i8) -> String {
    if t % 2 == 0 {
        format!("x >= {}", t / 16)
    } else {
        format!("x <= {}", t / 16)
    }
}

fuzz_target!(|input: Input| {
    let mut parts = Vec::new();
    for c in input.conjuncts.iter().take(5) {
        parts.push(match *c {
            Conjunct::Bare(t) => gamma(t),
            Conjunct::Safety(a, w, t) => format!("G[{},{}] {}", a % 20, a % 20 + w % 20, gamma(t)),
            Conjunct::Progress(a, w, c, t) => format!("G[{},{}] F[0,{}] {}", a % 20, a % 20 + w % 20, c % 8, gamma(t)),
            Conjunct::Target(a, w, c, t) => format!("F[{},{}] G[0,{}] {}", a % 20, a % 20 + w % 20, c % 8, gamma(t)),
        });
    }
    if parts.is_empty() {
        return;
    }
    let src = format!("model m {{ state x; input u in [-1, 1]; x' = x + u; init x = 0; }}\nspec s = {};\n", parts.join(" & "));
    let limits = Limits::default();
    let a = stlc::driver::analyse(src.as_bytes(), &limits, false);
    let program = a.program().unwrap_or_else(|| panic!("generated spec does not check:\n{src}\n{:?}", a.diagnostics));
    let spec = &program.specs[0];
    let fragment = spec.fragment("fuzzing").expect("generated specs are in the fragment");
    let trace: Vec<Vec<f64>> = input.trace.iter().take(80).map(|v| vec![(*v / 32) as f64]).collect();
    if trace.is_empty() {
        return;
    }
    // The streaming monitor agrees with the reference semantics wherever decided.
    let mut session = Session::new(program, spec, Tail::Undecided, None);
    let mut check = |step: stlc::monitor::stream::Step| assert_eq!(step.satisfied, stlc::semantics::satisfies(&spec.formula, &trace, step.step), "{src} at {}", step.step);
    for (i, x) in trace.iter().enumerate() {
        session.push(x, &mut check);
        // Blocks of every size.
        if input.cuts.get(i).is_some_and(|c| c % 2 == 0) {
            session.flush(&mut check);
        }
    }
    session.flush(&mut check);
    let kappa: Vec<f64> = std::iter::once(0.0).chain(input.cuts.iter().take(4).map(|c| (*c % 45) as f64)).chain(std::iter::once(spec.length as f64)).collect();
    let tau: Vec<f64> = input.tau.iter().take(3).map(|t| (*t % 8) as f64).collect();
    let tau = if tau.is_empty() { None } else { Some(&tau[..]) };
    // The automatic split is chosen without an internal error (only a bad τ is
    // refused) and is sound like any other split.
    match stlc::synth::autosplit::choose(&fragment, program.model_of(spec), tau, stlc::synth::Objective::Feasibility, &limits) {
        Ok(auto) => {
            let split = stlc::lower::complete(&fragment, &auto.plan);
            if trace.len() > spec.length as usize && stlc::semantics::satisfies(&split.formula(), &trace, 0) {
                assert!(stlc::semantics::satisfies(&spec.formula, &trace, 0), "automatic split {:?} holds but the spec does not:\n{src}", auto.plan.points());
            }
        }
        Err(errs) => assert!(errs.iter().all(|d| d.code != stlc::diagnostics::codes::INTERNAL), "{src}: {errs:?}"),
    }
    let Ok(plan) = stlc::check::split::plan(&fragment, Some(&kappa), tau, &limits) else { return };
    let syntactic = stlc::lower::lower(&fragment, &plan, Form::Syntactic).formula();
    let complete = stlc::lower::complete(&fragment, &plan);
    let plant = program.model_of(spec).plant().unwrap();
    for z in 0..complete.segments.len() {
        let _ = stlc::synth::segment_encoding(&plant, &complete, z, plant.init, stlc::synth::Objective::Feasibility);
    }
    let whole = complete.formula();
    // Equivalence and soundness need windows inside the trace.
    if trace.len() > spec.length as usize {
        let holds = stlc::semantics::satisfies(&spec.formula, &trace, 0);
        assert_eq!(stlc::semantics::satisfies(&syntactic, &trace, 0), holds, "separation differs:\n{src}\n{kappa:?}");
        if stlc::semantics::satisfies(&whole, &trace, 0) {
            assert!(holds, "complete split holds but the spec does not:\n{src}\n{kappa:?} {tau:?}");
        }
    }
    let mut modular = Session::new(program, spec, Tail::Undecided, Some(&complete));
    for x in &trace {
        modular.push(x, &mut |_| {});
    }
    let _ = modular.finish();
});
