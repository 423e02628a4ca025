//! Modular vs monolithic synthesis, as a table (not a timed test).
//!
//!     cargo bench --bench synth --features highs            # HiGHS
//!     cargo bench --bench synth                             # microlp
//!     STLC_BENCH_TIME_LIMIT=30 STLC_BENCH_QUICK=1 cargo bench --bench synth
//!     STLC_BENCH_ONLY="case study" cargo bench --bench synth --features highs  # missions whose name contains it
//!
//! Monolithic runs twice: cold, and warm-started from the modular trajectory
//! (`Method::WarmMonolithic`; its time is the monolithic solve alone, the modular
//! run before it is the modular column).
//!
//! With `STLC_BENCH_STLPY` naming a Python that has stlpy 0.3 and highspy
//! (`pip install stlpy==0.3.0 highspy`), each mission is also solved through
//! stlpy's encoding on HiGHS (`benches/stlpy/stlpy_highs.py`, fed the mission as
//! JSON from stlc's IR), monolithic and modular over the same split:
//!
//!     STLC_BENCH_STLPY=/path/to/venv/bin/python cargo bench --bench synth --features highs
//!
//! Missions: the case study; the same mission tiled in time (L = 45 … 720, split
//! every 15 steps); and the case study with more conjuncts (N = 4, 8, 16), the extra
//! ones implied by the original ones (enlarged regions), so every point stays
//! feasible while the solver still has to find that out. Each row gives the sizes,
//! the wall time of each mode and the ratio; a solve that hits the time limit is
//! reported as such.

use std::time::Instant;

mod missions;

use missions::HEADER;
use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::milp::solve::Backend;
use stlc::ir::{Formula, Kind};
use stlc::synth::{synthesise, Method, Objective, Options, Outcome};


/// The case study stretched to length `l`: patrol and home visits all along, the
/// charger in the last 25 steps.
fn tiled(l: u32) -> String {
    let kappa: Vec<String> = (0..=l).step_by(15).map(|k| k.to_string()).collect();
    format!(
        "{HEADER}spec m = G[0,{}] F[0,5] TARGET & G[15,{}] F[0,5] HOME & F[{},{}] G[0,3] CHARGER & G[0,{l}] SAFE;\nsplit m at {} tau 3;\n",
        l - 10,
        l - 5,
        l - 25,
        l - 3,
        kappa.join(", ")
    )
}

/// The case study with `n` conjuncts: the extra ones use regions that contain
/// TARGET, HOME or SAFE, so the original four imply them.
fn wider(n: usize) -> String {
    let mut regions = String::new();
    let mut conjuncts = vec![
        "G[0,35] F[0,5] TARGET".to_string(),
        "G[15,40] F[0,5] HOME".to_string(),
        "F[20,42] G[0,3] CHARGER".to_string(),
        "G[0,45] SAFE".to_string(),
    ];
    for i in 0..n.saturating_sub(4) {
        let grow = 0.25 * (i / 2 + 1) as f64;
        match i % 2 {
            0 => {
                let (base, x0, x1, y0, y1, from, to) =
                    if i % 4 == 0 { ("TARGET", 1.0, 3.0, 4.0, 6.0, 0, 35) } else { ("HOME", 5.0, 7.0, 4.0, 6.0, 15, 40) };
                regions.push_str(&format!(
                    "region R{i} = box {{ x in [{}, {}], y in [{}, {}] }};\n",
                    x0 - grow,
                    x1 + grow,
                    y0 - grow,
                    y1 + grow
                ));
                // Windows no longer than 45 − to, so L stays 45.
                let c = if base == "TARGET" { 5 + i % 3 } else { 5 };
                conjuncts.push(format!("G[{from},{to}] F[0,{c}] R{i}"));
            }
            _ => {
                regions.push_str(&format!("region R{i} = box {{ x in [{}, {}], y in [{}, {}] }};\n", -grow, 8.0 + grow, -grow, 7.0 + grow));
                conjuncts.push(format!("G[0,45] R{i}"));
            }
        }
    }
    format!("{HEADER}{regions}spec m = {};\nsplit m at 0, 15, 30, 45 tau 3;\n", conjuncts.join(" & "))
}

struct Measured {
    seconds: f64,
    /// The last MILP's solve time (the monolithic one of a warm start).
    last_seconds: f64,
    /// The objective of the result.
    objective: Option<f64>,
    /// Some solve stopped at the time limit with a solution, not proven optimal.
    limited: bool,
    outcome: Outcome,
    binaries: usize,
    constraints: usize,
    problems: usize,
    /// MILPs answered from an identical earlier one.
    reused: usize,
}

#[derive(Clone, Copy, PartialEq)]
enum Run {
    Cold,
    Warm,
    Modular,
    /// Modular, every MILP solved (no answer reused for a repeat).
    ModularAll,
}

fn measure(src: &str, run: Run, time_limit: f64, backend: Backend) -> Measured {
    let a = analyse(src.as_bytes(), &Limits::default(), false);
    let p = a.program().unwrap_or_else(|| panic!("{:?}", a.diagnostics));
    let spec = &p.specs[0];
    let options = Options { objective: Objective::Effort { weight: 1.0 }, time_limit, backend, reuse_repeats: run != Run::ModularAll, interrupt: None };
    let plant = p.model_of(spec).plant().unwrap();
    let split = spec.split.as_ref().map(|plan| stlc::lower::complete(&spec.fragment("bench").unwrap(), plan));
    let method = match (run, &split) {
        (Run::Modular | Run::ModularAll, Some(s)) => Method::Modular(s),
        (Run::Warm, Some(s)) => Method::WarmMonolithic(s),
        _ => Method::Monolithic,
    };
    let start = Instant::now();
    let r = synthesise(&plant, spec, method, &options, &Limits::default(), &mut |_| {}).unwrap();
    Measured {
        seconds: start.elapsed().as_secs_f64(),
        last_seconds: r.problems.last().map_or(0.0, |p| p.seconds),
        objective: r.objective,
        limited: r.problems.iter().any(|p| p.status == stlc::milp::solve::Status::Feasible),
        outcome: r.outcome,
        binaries: r.problems.iter().map(|p| p.binaries).max().unwrap_or(0),
        constraints: r.problems.iter().map(|p| p.constraints).max().unwrap_or(0),
        problems: r.problems.len(),
        reused: r.problems.iter().filter(|p| p.reused_from.is_some()).count(),
    }
}

/// An IR formula as the stlpy script reads it.
fn ir_json(f: &Formula) -> serde_json::Value {
    use serde_json::json;
    match &f.kind {
        Kind::True => json!({"op": "true"}),
        Kind::False => json!({"op": "false"}),
        Kind::Pred(p) => json!({"op": "pred", "coeffs": p.coeffs, "constant": p.constant}),
        Kind::Not(g) => json!({"op": "not", "arg": ir_json(g)}),
        Kind::And(gs) => json!({"op": "and", "args": gs.iter().map(ir_json).collect::<Vec<_>>()}),
        Kind::Or(gs) => json!({"op": "or", "args": gs.iter().map(ir_json).collect::<Vec<_>>()}),
        Kind::Always(i, g) => json!({"op": "always", "a": i.a, "b": i.b, "arg": ir_json(g)}),
        Kind::Eventually(i, g) => json!({"op": "eventually", "a": i.a, "b": i.b, "arg": ir_json(g)}),
        Kind::Until(..) => json!({"op": "until"}),
        // The bench missions are in the fragment and affine: no past operator
        // or non-affine term reaches stlpy.
        Kind::Once(..) | Kind::Historically(..) | Kind::Since(..) => json!({"op": "past"}),
        Kind::Term(_) => json!({"op": "term"}),
    }
}

/// What the stlpy script reported, as table cells: encoding size, monolithic, modular.
fn stlpy(python: &str, src: &str, time_limit: f64) -> [String; 3] {
    use serde_json::json;
    let a = analyse(src.as_bytes(), &Limits::default(), false);
    let p = a.program().unwrap_or_else(|| panic!("{:?}", a.diagnostics));
    let spec = &p.specs[0];
    let plant = p.model_of(spec).plant().unwrap();
    let split = stlc::lower::complete(&spec.fragment("bench").unwrap(), spec.split.as_ref().unwrap());
    let segments: Vec<serde_json::Value> = (0..split.segments.len())
        .map(|z| {
            let seg = &split.segments[z];
            let targets: Vec<serde_json::Value> = seg.targets.iter().map(|t| t.as_ref().map_or(serde_json::Value::Null, |p| ir_json(&p.formula))).collect();
            json!({"start": seg.start, "end": seg.end, "formula": ir_json(&split.segment_formula(z)), "targets": targets})
        })
        .collect();
    let mission = json!({
        "init": plant.init,
        "inputs": plant.model.inputs.iter().map(|i| [i.lo, i.hi]).collect::<Vec<_>>(),
        "dynamics": plant.dynamics.rows.iter().map(|r| json!({"coeffs": r.coeffs, "constant": r.constant})).collect::<Vec<_>>(),
        "length": spec.length,
        "formula": ir_json(&spec.formula),
        "segments": segments,
        "time_limit": time_limit,
    });
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/stlpy/stlpy_highs.py");
    let mut child = std::process::Command::new(python)
        .arg(script)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{python}: {e}"));
    {
        use std::io::Write;
        child.stdin.take().unwrap().write_all(mission.to_string().as_bytes()).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    // HiGHS prints its banner on standard output; the report is the last line.
    let Ok(r) = serde_json::from_str::<serde_json::Value>(text.lines().last().unwrap_or_default()) else {
        return ["—".into(), format!("script failed: {}", text.trim()), String::new()];
    };
    let (mono, modular) = (&r["monolithic"], &r["modular"]);
    let time = |v: &serde_json::Value, ok: &str| {
        let status = v["status"].as_str().unwrap_or("?");
        let seconds = v["seconds"].as_f64().unwrap_or(f64::NAN);
        let objective = v["objective"].as_f64().map(|o| format!(", objective {o:.3}")).unwrap_or_default();
        if status == ok {
            format!("{seconds:.2} s{objective}")
        } else {
            format!("{status} ({seconds:.1} s{objective})")
        }
    };
    [format!("{} / {}", mono["binaries"], mono["rows"]), time(mono, "optimal"), format!("{} ({} problems)", time(modular, "ok"), modular["problems"])]
}

fn outcome(o: Outcome) -> &'static str {
    match o {
        Outcome::Satisfied => "ok",
        Outcome::Timeout => "timeout",
        Outcome::Infeasible => "infeasible",
        Outcome::TargetNotMet => "target not met",
        Outcome::RoundOff => "round-off",
        Outcome::CheckFailed => "CHECK FAILED",
        Outcome::Error => "error",
    }
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is read from the command line.
    let time_limit: f64 = std::env::var("STLC_BENCH_TIME_LIMIT").ok().and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let quick = std::env::var_os("STLC_BENCH_QUICK").is_some();
    let python = std::env::var("STLC_BENCH_STLPY").ok();
    let backend = Backend::best_available();
    println!("solver: {}, time limit per solve: {time_limit} s, objective: effort (weight 1)\n", backend.name());
    let peer = if python.is_some() { " stlpy encoding: binaries / rows | stlpy monolithic | stlpy modular |" } else { "" };
    println!("| mission | L | N | monolithic: binaries / rows | monolithic, cold | monolithic, warm-started | modular: max binaries / rows per problem (problems, repeats) | modular | modular, every MILP solved | cold ÷ modular |{peer}");
    println!("|---|---|---|---|---|---|---|---|---|---|{}", if python.is_some() { "---|---|---|" } else { "" });
    let mut points: Vec<(String, u32, usize, String)> = Vec::new();
    for l in [45u32, 90, 180, 360, 720] {
        if quick && l > 90 {
            continue;
        }
        points.push((if l == 45 { "case study (tiled ×1)".into() } else { format!("tiled ×{}", l / 45) }, l, 4, tiled(l)));
    }
    for n in [8usize, 16] {
        points.push((format!("{n} conjuncts"), 45, n, wider(n)));
    }
    let only = std::env::var("STLC_BENCH_ONLY").ok();
    for (name, l, n, src) in points {
        if only.as_deref().is_some_and(|o| !name.contains(o)) {
            continue;
        }
        let mono = measure(&src, Run::Cold, time_limit, backend);
        let warm = measure(&src, Run::Warm, time_limit, backend);
        let modular = measure(&src, Run::Modular, time_limit, backend);
        let every = measure(&src, Run::ModularAll, time_limit, backend);
        let fmt_time = |m: &Measured, seconds: f64| {
            let objective = m.objective.map(|o| format!(", objective {o:.3}")).unwrap_or_default();
            if m.outcome == Outcome::Satisfied && m.limited {
                format!("{seconds:.2} s (time limit; feasible, not proven optimal{objective})")
            } else if m.outcome == Outcome::Satisfied {
                format!("{seconds:.2} s{objective}")
            } else {
                format!("{} ({seconds:.0} s)", outcome(m.outcome))
            }
        };
        let fmt = |m: &Measured| fmt_time(m, m.seconds);
        let ratio = if mono.outcome == Outcome::Satisfied && !mono.limited && modular.outcome == Outcome::Satisfied {
            format!("{:.1}×", mono.seconds / modular.seconds)
        } else if modular.outcome == Outcome::Satisfied {
            format!("> {:.1}×", mono.seconds / modular.seconds)
        } else {
            "—".into()
        };
        println!(
            "| {name} | {l} | {n} | {} / {} | {} | {} | {} / {} ({}, {}) | {} | {} | {ratio} |{}",
            mono.binaries,
            mono.constraints,
            fmt(&mono),
            fmt_time(&warm, warm.last_seconds),
            modular.binaries,
            modular.constraints,
            modular.problems,
            modular.reused,
            fmt(&modular),
            fmt(&every),
            python.as_deref().map(|py| format!(" {} |", stlpy(py, &src, time_limit).join(" | "))).unwrap_or_default()
        );
    }
}
