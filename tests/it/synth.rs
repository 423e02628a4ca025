//! Synthesis end to end: trajectories re-checked here independently of the
//! synthesiser's own check (dynamics, input bounds, the reference semantics on the
//! original formula), failures reported as failures.

use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::milp::solve::Backend;
use stlc::semantics::robustness;
use stlc::synth::{Method, Mode, Objective, Options, Outcome, Synthesis};

use super::common::{code, root, scratch, stlc, text};

fn load(src: &str) -> stlc::check::Program {
    let a = analyse(src.as_bytes(), &Limits::default(), false);
    a.program().unwrap_or_else(|| panic!("{:?}", a.diagnostics)).clone()
}

fn options(objective: Objective) -> Options {
    Options { objective, time_limit: 20.0, backend: Backend::best_available(), reuse_repeats: true, interrupt: None }
}

/// Synthesise `spec` of `p` in `mode` with the file's own split.
fn synthesise(p: &stlc::check::Program, spec: &stlc::check::Spec, mode: Mode, options: &Options) -> Synthesis {
    let plant = p.model_of(spec).plant().unwrap();
    let split = spec.split.as_ref().map(|plan| stlc::lower::complete(&spec.fragment("test").unwrap(), plan));
    let method = match (mode, &split) {
        (Mode::Monolithic, _) => Method::Monolithic,
        (Mode::Modular, Some(s)) => Method::Modular(s),
        (Mode::Algorithm1, Some(s)) => Method::Algorithm1(s),
        _ => panic!("modular synthesis needs the file's split"),
    };
    stlc::synth::synthesise(&plant, spec, method, options, &Limits::default(), &mut |_| {}).unwrap()
}

/// Check a trajectory against the model and the spec, independently of synth.
fn recheck(p: &stlc::check::Program, traj: &stlc::synth::Trajectory) -> f64 {
    let spec = &p.specs[0];
    let sys = p.model_of(spec);
    assert_eq!(traj.states.len(), spec.length as usize + 1);
    assert_eq!(traj.inputs.len(), spec.length as usize);
    assert_eq!(traj.states[0], sys.init.clone().unwrap());
    let dyn_rows = &sys.dynamics.as_ref().unwrap().rows;
    let n = sys.states.len();
    for k in 0..traj.inputs.len() {
        for (j, inp) in sys.inputs.iter().enumerate() {
            assert!(traj.inputs[k][j] >= inp.lo - 1e-9 && traj.inputs[k][j] <= inp.hi + 1e-9);
        }
        for (i, row) in dyn_rows.iter().enumerate() {
            let mut v = row.constant;
            for (j, c) in row.coeffs.iter().enumerate() {
                v += c * if j < n { traj.states[k][j] } else { traj.inputs[k][j - n] };
            }
            assert!((v - traj.states[k + 1][i]).abs() < 1e-9, "dynamics at k={k}");
        }
    }
    robustness(&spec.formula, &traj.states, 0)
}

#[test]
fn small_mission_in_every_mode_and_objective() {
    let p = load(&std::fs::read_to_string(root().join("tests/data/synth_line.stl")).unwrap());
    let spec = &p.specs[0];
    for mode in [Mode::Monolithic, Mode::Algorithm1, Mode::Modular] {
        for objective in [Objective::Effort { weight: 1.0 }, Objective::Robustness, Objective::Feasibility] {
            let r = synthesise(&p, spec, mode, &options(objective));
            assert_eq!(r.outcome, Outcome::Satisfied, "{mode:?} {objective:?}: {}", r.message);
            let rho = recheck(&p, r.trajectory.as_ref().unwrap());
            assert!(rho >= -1e-6, "{mode:?} {objective:?}: robustness {rho}");
            assert!((rho - r.robustness.unwrap()).abs() < 1e-9);
            assert!(!r.problems.is_empty() && r.problems.iter().all(|p| p.continuous > 0 && p.constraints > 0));
        }
    }
    // The robustness objective finds the most robust trajectory.
    let best = synthesise(&p, spec, Mode::Monolithic, &options(Objective::Robustness)).robustness.unwrap();
    for objective in [Objective::Effort { weight: 1.0 }, Objective::Feasibility] {
        let other = synthesise(&p, spec, Mode::Monolithic, &options(objective)).robustness.unwrap();
        assert!(best >= other - 1e-6, "{best} < {other}");
    }
    // F[2,4] x >= 1 from 0 at speed 1: at best x_4 = 4, a margin of 3.
    let q = load("model m { state x; input u in [-1, 1]; x' = x + u; init x = 0; }\nspec s = F[2,4] x >= 1 & G[0,4] x <= 10;");
    let r = synthesise(&q, &q.specs[0], Mode::Monolithic, &options(Objective::Robustness));
    assert!((r.robustness.unwrap() - 3.0).abs() < 1e-6, "{:?}", r.robustness);
}

#[test]
fn compact_encoding_of_the_case_study() {
    let src = std::fs::read_to_string(root().join("specs/robot_monitoring.stl")).unwrap();
    let p = load(&src);
    let spec = &p.specs[0];
    let plant = p.model_of(spec).plant().unwrap();
    let enc = stlc::synth::encode::encode(&plant, &[&spec.formula], 0, 45, &[0.0, 5.0], Objective::Effort { weight: 1.0 }, 0.0);
    let size = enc.model.size();
    // One binary per time step for each progress γ (41 + 31) and per start time
    // for the target (23); safety needs none.
    assert_eq!(size.binaries, 41 + 31 + 23);
}

#[test]
fn case_study_modular_effort() {
    let o = stlc(&["synth", "specs/robot_monitoring.stl", "--time-limit", "20", "--stats", "/dev/stdout"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("spec monitoring: satisfied (modular"), "{out}");
    let json_start = out.find('{').unwrap();
    let v: serde_json::Value = serde_json::from_str(&out[json_start..]).unwrap();
    assert_eq!(v["status"], "satisfied");
    assert_eq!(v["mode"], "modular");
    assert!(v["robustness"].as_f64().unwrap() >= -1e-6);
    for k in ["objective", "solve_seconds"] {
        assert!(v[k].is_number(), "{k}");
    }
    for p in v["problems"].as_array().unwrap() {
        for k in ["binaries", "continuous", "constraints", "seconds"] {
            assert!(p[k].is_number(), "{k}");
        }
        assert!(p["status"].is_string());
    }
    assert!(String::from_utf8_lossy(&o.stderr).contains("segment 3 of 3"), "progress on stderr");
}

/// The literal Algorithm 1 commits to a segment's end state without looking
/// ahead; backtracking does not. The mission is built so that every solver
/// paints greedy into the same corner: the least effort that meets the target
/// of segment 1 (Σ|u| = 1, the weight of ρ 0) ends it at x = 1, from where
/// x ≥ 4 at step 4 is out of reach. Segments 1 and 2 solved together end
/// segment 1 at x = 3 instead. (On the case study greedy gets stuck or not
/// depending on which feasible point the solver returns, algorithms.md.)
#[test]
fn greedy_algorithm1_fails_where_backtracking_succeeds() {
    let src = "model m { state x; input u in [-1, 1]; x' = x + u; init x = 0; }\n\
               spec corner for m = F[0,3] x >= 1 & G[4,4] x >= 4 & G[0,6] x <= 10;\n\
               split corner at 0, 3, 6;";
    let p = load(src);
    let spec = &p.specs[0];
    let opts = options(Objective::Effort { weight: 0.0 });
    let greedy = synthesise(&p, spec, Mode::Algorithm1, &opts);
    assert_eq!(greedy.outcome, Outcome::Infeasible, "{}", greedy.message);
    assert_eq!(greedy.failed_segment, Some(2));
    assert!(greedy.trajectory.is_none());
    let robust = synthesise(&p, spec, Mode::Modular, &opts);
    assert_eq!(robust.outcome, Outcome::Satisfied, "{}", robust.message);
    let traj = robust.trajectory.as_ref().unwrap();
    assert!(recheck(&p, traj) >= -1e-6);
    assert!(traj.states[4][0] >= 4.0 - 1e-9);
    assert!(robust.problems.iter().any(|p| p.label.starts_with("segments ")), "it backtracked");
    // And the case study still synthesises by backtracking where greedy may not.
    let case = load(&std::fs::read_to_string(root().join("specs/robot_monitoring.stl")).unwrap());
    let mut feasibility = options(Objective::Feasibility);
    feasibility.time_limit = 4.0;
    let modular = synthesise(&case, &case.specs[0], Mode::Modular, &feasibility);
    assert_eq!(modular.outcome, Outcome::Satisfied, "{}", modular.message);
    assert!(recheck(&case, modular.trajectory.as_ref().unwrap()) >= -1e-6);
}

#[test]
fn infeasible_and_unreachable_missions_fail_clearly() {
    let infeasible = "model m { state x; input u in [-1, 1]; x' = x + u; init x = 0; }\nspec s = G[0,6] x <= 5 & F[0,3] x >= 4;\nsplit s at 0, 3, 6;";
    let p = load(infeasible);
    for mode in [Mode::Monolithic, Mode::Modular, Mode::Algorithm1] {
        let r = synthesise(&p, &p.specs[0], mode, &options(Objective::Feasibility));
        assert!(matches!(r.outcome, Outcome::Infeasible | Outcome::TargetNotMet), "{mode:?}: {:?}", r.outcome);
        assert!(r.outcome != Outcome::Satisfied);
    }
    let dir = std::env::temp_dir().join(format!("stlc-synth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("inf.stl");
    std::fs::write(&f, infeasible).unwrap();
    let o = stlc(&["synth", f.to_str().unwrap(), "--mode", "monolithic", "--out", dir.join("t.csv").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).contains("infeasible"));
    assert!(!dir.join("t.csv").exists(), "no trajectory is written for a failed run");
    let o = stlc(&["synth", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("target_not_met") || out.contains("segment"), "{out}");
}

#[test]
fn synth_needs_a_dynamic_model() {
    let o = stlc(&["synth", "--color", "never", "specs/recorded_log.stl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("[E0204]"));
}

#[test]
fn csv_and_plot_files() {
    let dir = std::env::temp_dir().join(format!("stlc-synth-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, svg) = (dir.join("t.csv"), dir.join("t.svg"));
    let o = stlc(&["synth", "tests/data/synth_line.stl", "--out", csv.to_str().unwrap(), "--plot", svg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("k,x,u"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 13);
    assert_eq!(rows[12][2], "", "no input after the last state");
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("HIGH") && svg.contains("x over time"));
}

#[test]
fn compile_writes_lp_and_mps() {
    let dir = std::env::temp_dir().join(format!("stlc-compile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let lp = dir.join("m.lp");
    let o = stlc(&["compile", "specs/robot_monitoring.stl", "--emit", "lp", "-o", lp.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&lp).unwrap();
    for section in ["Minimize", "Subject To", "Bounds", "General", "End"] {
        assert!(text.contains(section), "{section}");
    }
    assert!(String::from_utf8_lossy(&o.stderr).contains("95 binaries"));
    let o = stlc(&["compile", "specs/robot_monitoring.stl", "--emit", "mps", "--segment", "3", "--start", "2,5"]);
    assert_eq!(o.status.code(), Some(0));
    let mps = String::from_utf8_lossy(&o.stdout);
    for section in ["NAME", "ROWS", "COLUMNS", "RHS", "BOUNDS", "ENDATA", "MARKER"] {
        assert!(mps.contains(section), "{section}");
    }
    assert!(mps.contains("FX bnd x_x_30 2"), "the segment starts at the given state");
    assert_eq!(stlc(&["compile", "specs/robot_monitoring.stl", "--emit", "lp", "--segment", "4"]).status.code(), Some(2));
    assert_eq!(stlc(&["compile", "specs/robot_monitoring.stl", "--emit", "lp", "--start", "1"]).status.code(), Some(2));
}

#[cfg(not(feature = "highs"))]
#[test]
fn asking_for_highs_without_it_is_a_usage_error() {
    let o = stlc(&["synth", "tests/data/synth_line.stl", "--solver", "highs"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--features highs") && e.contains("E0603"), "{e}");
}

#[test]
fn synth_flags_are_checked() {
    for args in [vec!["--time-limit", "x"], vec!["--mode", "greedy"], vec!["--objective", "speed"], vec!["--kappa", "0,5"]] {
        let mut all = vec!["synth", "--color", "never", "tests/data/synth_line.stl"];
        all.extend(args.iter());
        let o = stlc(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
}

/// The case study tiled in time, `tiles` × 45 steps, split every 15: its middle
/// segments are the same MILP shifted in time once the robot settles into a cycle.
fn tiled(tiles: u32) -> String {
    let src = std::fs::read_to_string(root().join("specs/robot_monitoring.stl")).unwrap();
    let model_and_regions = &src[..src.find("spec monitoring").unwrap()];
    let l = 45 * tiles;
    let kappa: Vec<String> = (0..=l).step_by(15).map(|k| k.to_string()).collect();
    format!(
        "{model_and_regions}spec m for robot = G[0,{}] F[0,5] TARGET & G[15,{}] F[0,5] HOME & F[{},{}] G[0,3] CHARGER & G[0,{l}] SAFE;\nsplit m at {} tau 3;\n",
        l - 10,
        l - 5,
        l - 25,
        l - 3,
        kappa.join(", ")
    )
}

/// A repeated MILP is answered from the first one: the same trajectory and
/// objective as solving every MILP, each reuse naming an earlier problem of the
/// same size and outcome, and the trajectory rechecked against the spec.
#[test]
fn a_periodic_mission_solves_each_repeated_segment_once() {
    let p = load(&tiled(3));
    let spec = &p.specs[0];
    let reusing = synthesise(&p, spec, Mode::Modular, &options(Objective::Effort { weight: 1.0 }));
    let every = synthesise(&p, spec, Mode::Modular, &Options { reuse_repeats: false, ..options(Objective::Effort { weight: 1.0 }) });
    assert_eq!(reusing.outcome, Outcome::Satisfied, "{}", reusing.message);
    assert_eq!(every.outcome, Outcome::Satisfied, "{}", every.message);
    let (a, b) = (reusing.trajectory.as_ref().unwrap(), every.trajectory.as_ref().unwrap());
    assert_eq!(a.states, b.states);
    assert_eq!(a.inputs, b.inputs);
    assert_eq!(reusing.objective, every.objective);
    assert!(recheck(&p, a) >= 0.0);
    assert!(every.problems.iter().all(|q| q.reused_from.is_none()));
    let reused: Vec<_> = reusing.problems.iter().enumerate().filter(|(_, q)| q.reused_from.is_some()).collect();
    assert!(reused.len() >= 3, "{:?}", reusing.problems.iter().map(|q| (&q.label, &q.reused_from)).collect::<Vec<_>>());
    for (i, q) in reused {
        let from = reusing.problems[..i].iter().find(|e| Some(&e.label) == q.reused_from.as_ref()).expect("reused from an earlier problem");
        assert_eq!((from.binaries, from.continuous, from.constraints, from.status), (q.binaries, q.continuous, q.constraints, q.status));
    }
    // Same numbers, other names: one fingerprint; one number changed: another.
    let enc = |x0: f64| stlc::synth::encode::encode(&p.model_of(spec).plant().unwrap(), &[&spec.formula], 0, 20, &[x0, 5.0], Objective::Effort { weight: 1.0 }, 0.0).model;
    let mut renamed = enc(0.0);
    renamed.vars.iter_mut().for_each(|v| v.name.push('_'));
    renamed.rows.iter_mut().for_each(|r| r.name.push('_'));
    assert_eq!(renamed.fingerprint(), enc(0.0).fingerprint());
    assert_ne!(enc(0.5).fingerprint(), enc(0.0).fingerprint());
    let mut flipped = enc(0.0);
    flipped.rows[7].sense = stlc::milp::Sense::Le;
    assert_ne!(flipped.fingerprint(), enc(0.0).fingerprint());
    let mut moved = enc(0.0);
    moved.vars[0].hi += 1.0;
    assert_ne!(moved.fingerprint(), enc(0.0).fingerprint());
    let mut integral = enc(0.0);
    integral.vars[0].integer = true;
    assert_ne!(integral.fingerprint(), enc(0.0).fingerprint());
}

/// HiGHS' lighter search for segment MILPs reaches the optima of its default
/// search (on each segment of the case study, its start free in the reachable box).
#[cfg(feature = "highs")]
#[test]
fn light_search_finds_the_default_searchs_optima() {
    use stlc::milp::solve::{solve_from, Search, Status};
    let p = load(&std::fs::read_to_string(root().join("specs/robot_monitoring.stl")).unwrap());
    let spec = &p.specs[0];
    let plant = p.model_of(spec).plant().unwrap();
    let split = stlc::lower::complete(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap());
    for z in 0..split.segments.len() {
        let enc = stlc::synth::segment_encoding_from_reachable(&plant, &split, z, Objective::Effort { weight: 1.0 });
        let full = solve_from(&enc.model, Backend::Highs, 60.0, None, Search::Full);
        let light = solve_from(&enc.model, Backend::Highs, 60.0, None, Search::Light);
        assert_eq!(full.status, light.status, "segment {}", z + 1);
        assert!(matches!(full.status, Status::Optimal | Status::Infeasible), "segment {}: {:?} {:?}", z + 1, full.status, full.message);
        if let (Some(a), Some(b)) = (&full.values, &light.values) {
            let (a, b) = (enc.model.objective_value(a), enc.model.objective_value(b));
            assert!((a - b).abs() <= 1e-6 * (1.0 + a.abs()), "segment {}: {a} vs {b}", z + 1);
        }
    }
}

/// A negated predicate is strict (¬(η ≥ 0) is η < 0), and the MILP says so
/// itself: here the cheapest route grazes the closed WALL at y = −0.5, which the
/// boolean semantics forbids, and reaching x ≥ 3 in three steps leaves no room
/// for a margin on the positive predicates, so the run must get strictness
/// right the first time (a non-strict encoding ends `round_off`).
#[test]
fn a_route_past_a_negated_region_keeps_strictly_off_its_boundary() {
    let dir = scratch("strict");
    let spec = dir.join("wall.stl");
    std::fs::write(
        &spec,
        "model m { state x, y; input ux in [-1, 1]; input uy in [-1, 1]; x' = x + ux; y' = y + uy; init x = 0, y = 0; }\n\
         region WALL = box { x in [1, 2], y in [-0.5, 0.5] };\n\
         spec s = F[0,3] x >= 3 & G[0,3] !WALL;\n",
    )
    .unwrap();
    let out = dir.join("route.csv");
    let o = stlc(&["synth", spec.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}{}", text(&o.stdout), text(&o.stderr));
    assert!(text(&o.stdout).contains("satisfied") && !text(&o.stdout).contains("solved again"), "{}", text(&o.stdout));
    // Off the wall by a little, not by a lot: the route still costs about 3.5.
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(&out).unwrap().lines().skip(1).map(|l| l.split(',').map(|c| c.parse().unwrap_or(0.0)).collect()).collect();
    let y1 = rows[1][2];
    assert!(y1.abs() > 0.5 && y1.abs() < 0.5 + 1e-4, "y at step 1: {y1}");
    let o = stlc(&["monitor", spec.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", text(&o.stdout));
}

/// The warehouse patrol's cheapest route passes LANE's corner, which `!LANE`
/// excludes: with HiGHS (whose binaries may sit 10⁻⁶ from 0 or 1, a give a
/// big-M row multiplies) it synthesises, and the monitor confirms the route.
#[cfg(feature = "highs")]
#[test]
fn the_warehouse_patrol_synthesises_with_highs() {
    let out = scratch("warehouse").join("route.csv");
    let o = stlc(&["synth", "specs/warehouse_patrol.stl", "--solver", "highs", "--out", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}{}", text(&o.stdout), text(&o.stderr));
    let o = stlc(&["monitor", "specs/warehouse_patrol.stl", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", text(&o.stdout));
}

/// Monolithic and modular synthesis with every objective on `src`: satisfied
/// on the first run (no retry with a margin), the trajectory re-checked here
/// and within the declared bounds. (Greedy Algorithm 1 may end a segment where
/// the next cannot go on.)
fn satisfied_first_time_everywhere(src: &str) {
    let p = load(src);
    let spec = &p.specs[0];
    let model = p.model_of(spec);
    for mode in [Mode::Monolithic, Mode::Modular] {
        for objective in [Objective::Effort { weight: 1.0 }, Objective::Robustness, Objective::Feasibility] {
            let r = synthesise(&p, spec, mode, &options(objective));
            assert_eq!(r.outcome, Outcome::Satisfied, "{mode:?} {objective:?}: {}", r.message);
            assert!(!r.message.contains("solved again"), "{mode:?} {objective:?}: {}", r.message);
            let traj = r.trajectory.as_ref().unwrap();
            assert!(stlc::semantics::satisfies(&spec.formula, &traj.states, 0), "{mode:?} {objective:?}");
            recheck(&p, traj);
            for x in &traj.states {
                for (v, (lo, hi)) in x.iter().zip(&model.state_bounds) {
                    assert!(lo <= v && v <= hi, "{mode:?} {objective:?}: {v} outside [{lo}, {hi}]");
                }
            }
        }
    }
}

/// The dynamics pin z to the region's edge: z_1 = z_0 + vz_0 = 0 whatever the
/// input, so no margin can be had at step 1, and the solver's answer (a
/// binary 10⁻⁶ from 1, an input of −10⁻¹⁷) would put z a hair below 0 later:
/// the polish gives every other predicate its margin and leaves this one at
/// its exact value.
#[test]
fn a_state_the_dynamics_pin_to_a_region_edge_synthesises_exactly() {
    satisfied_first_time_everywhere(
        "model drone { state z, vz; input az in [-0.5, 0.5]; z' = z + vz; vz' = vz + az; init z = 0, vz = 0; }\n\
         region SKY = box { z in [0, 6] };\n\
         spec hover for drone = G[0,20] SKY & F[5,10] z >= 3 & G[12,20] z <= 1;\n\
         split hover at 0, 10, 20;\n",
    );
}

/// `state v in [lo, hi]` bounds every trajectory synthesis writes: the fastest
/// way to x ≥ 5 would run v up to 1, the bound holds it at 0.6; at 0.5 the
/// target is out of reach (x_10 ≤ 4.5), which synthesis reports as infeasible.
#[test]
fn declared_state_bounds_hold_on_every_trajectory() {
    let src = |vmax: f64| {
        format!(
            "model cart {{ state x, v in [-{vmax}, {vmax}]; input a in [-0.5, 0.5]; x' = x + v; v' = v + a; init x = 0, v = 0; }}\n\
             spec go for cart = F[8,10] x >= 5 & G[0,10] x <= 6;\nsplit go at 0, 10;\n"
        )
    };
    satisfied_first_time_everywhere(&src(0.6));
    let p = load(&src(0.5));
    let r = synthesise(&p, &p.specs[0], Mode::Monolithic, &options(Objective::Feasibility));
    assert_eq!(r.outcome, Outcome::Infeasible, "{}", r.message);
    // Without the bound, v exceeds 0.6 on the cheapest route in robustness.
    let free = load(&src(0.6).replace(" in [-0.6, 0.6]", ""));
    let r = synthesise(&free, &free.specs[0], Mode::Monolithic, &options(Objective::Robustness));
    let vmax = r.trajectory.unwrap().states.iter().map(|x| x[1]).fold(f64::MIN, f64::max);
    assert!(vmax > 0.6 + 1e-6, "the bound must matter: v reaches only {vmax}");
}

/// Bounds that are empty or do not contain the initial value are E0208, and
/// the formatter keeps the bounds.
#[test]
fn state_bounds_are_checked_and_formatted() {
    for src in [
        "model m { state x in [1, 0]; input u in [-1, 1]; x' = x + u; init x = 0; }\nspec s = G[0,2] x >= 0;",
        "model m { state x in [0, 1]; input u in [-1, 1]; x' = x + u; init x = 2; }\nspec s = G[0,2] x >= 0;",
    ] {
        let a = analyse(src.as_bytes(), &Limits::default(), false);
        assert!(a.diagnostics.iter().any(|d| d.code.0 == "E0208"), "{src}: {:?}", a.diagnostics);
    }
    let dir = scratch("state-bounds-fmt");
    let file = dir.join("b.stl");
    std::fs::write(&file, "model m { state x in [0,10], y; input u in [-1,1]; x' = x + u; y' = y; init x = 0, y = 0; }\nspec s = G[0,2] x >= 0;\n").unwrap();
    let o = stlc(&["fmt", file.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let formatted = std::fs::read_to_string(&file).unwrap();
    assert!(formatted.contains("state x in [0, 10], y;"), "{formatted}");
}

/// Floating-point sums of the inputs miss a state the dynamics pin to a bound
/// (0.1 + 0.1 + 0.1 is 0.30000000000000004); simulated on the grid, the same
/// inputs give the bound exactly, and synthesis reports the pinned mission
/// satisfied in one MILP whichever inputs the solver picks.
#[test]
fn a_state_pinned_by_sums_of_inputs_lands_on_its_bound() {
    let p = load("model m { state x; input u in [-1, 1]; x' = x + u; init x = 0; }\nspec s for m = G[3,3] (x >= 0.3 & x <= 0.3) & G[1,2] x >= 0.05;");
    let plant = p.models[0].plant().unwrap();
    let inputs = vec![vec![0.1]; 3];
    let plain = stlc::synth::encode::simulate(&plant, &[0.0], &inputs);
    let gridded = stlc::synth::encode::simulate_on_grid(&plant, &[0.0], &inputs);
    assert_ne!(plain[3][0], 0.3, "the sum of three 0.1s is not 0.3 in floating point");
    assert_eq!(gridded[3][0], 0.3);
    assert!(gridded.iter().zip(&plain).all(|(g, s)| (g[0] - s[0]).abs() <= 1e-12));
    for objective in [Objective::Feasibility, Objective::Effort { weight: 1.0 }, Objective::Robustness] {
        let r = synthesise(&p, &p.specs[0], Mode::Monolithic, &options(objective));
        assert_eq!(r.outcome, Outcome::Satisfied, "{objective:?}: {}", r.message);
        assert_eq!(r.problems.len(), 1, "{objective:?}: no second solve");
        let traj = r.trajectory.as_ref().unwrap();
        assert_eq!(traj.states[3][0], 0.3);
        assert!(recheck(&p, traj) >= 0.0);
    }
}

/// Two targets open in a segment that can meet only one: the segment meets as
/// many as it can (one MILP), where all-or-none met neither and left both to
/// later segments (here: too late for the second).
#[test]
fn a_segment_meets_as_many_open_targets_as_it_can() {
    let p = load("model m { state x; input u in [-1, 1]; x' = x + u; init x = 0; }\nspec two for m = F[0,9] x >= 3 & F[0,9] x >= 6 & G[0,9] x <= 6;\nsplit two at 0, 3, 6, 9;");
    let spec = &p.specs[0];
    for objective in [Objective::Feasibility, Objective::Effort { weight: 1.0 }] {
        let r = synthesise(&p, spec, Mode::Algorithm1, &options(objective));
        assert_eq!(r.outcome, Outcome::Satisfied, "{objective:?}: {}", r.message);
        assert_eq!(r.problems[0].label, "segment 1 with targets");
        assert!(r.problems.len() <= 3, "{objective:?}: one MILP per segment, not {}", r.problems.len());
        let traj = r.trajectory.as_ref().unwrap();
        assert!(traj.states[..=3].iter().any(|x| x[0] >= 3.0), "segment 1 met the first target");
        assert!(recheck(&p, traj) >= 0.0);
    }
}

/// Monitoring takes any term; synthesis encodes affine predicates only, and says
/// which construct it cannot encode, where (in every mode, and for `compile --milp`).
#[test]
fn a_term_that_is_not_affine_is_refused_by_synthesis_and_named() {
    let dir = scratch("non-affine-synth");
    let spec = dir.join("plane.stl");
    let src = "model plane { state x, y; input u in [-1, 1]; x' = x + u; y' = y + u; init x = 0, y = 0; }\nregion NEAR = abs(x - 2) <= 1;\nspec s = G[0,6] x <= 5 & F[0,6] NEAR & G[0,6] x * y <= 9;\n";
    std::fs::write(&spec, src).unwrap();
    let path = spec.to_str().unwrap();
    for mode in ["modular", "monolithic", "algorithm1"] {
        let o = stlc(&["synth", "--color", "never", path, "--mode", mode, "--kappa", "0,3,6"]);
        let e = text(&o.stderr);
        assert_eq!(code(&o), 1, "{mode}: {e}");
        // The first construct in the formula, inside the region's definition.
        assert!(e.contains("E0201") && e.contains("`abs` of a state") && e.contains("abs(x - 2)"), "{mode}: {e}");
    }
    let o = stlc(&["compile", "--color", "never", path, "--emit", "lp", "-o", dir.join("m.lp").to_str().unwrap()]);
    assert_eq!(code(&o), 1, "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("E0201"), "{}", text(&o.stderr));
    assert!(!dir.join("m.lp").exists());
    // The affine rewriting the help suggests synthesises.
    std::fs::write(&spec, src.replace("abs(x - 2) <= 1", "x - 2 <= 1 & x - 2 >= -1").replace(" & G[0,6] x * y <= 9", "")).unwrap();
    let o = stlc(&["synth", path, "--mode", "monolithic"]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
}

/// A target whose body is temporal (beyond the paper's G[0,c] γ), as stlpy's
/// EitherOr has it: reach A or B and stay 3 steps, then the goal. Modular
/// synthesis splits it, each segment's MILP holds the body's whole window, and
/// every mode's trajectory satisfies the spec (re-checked here).
#[test]
fn a_target_with_a_temporal_body_is_synthesised_modularly() {
    let src = "model plane { state x, y; input ux in [-1, 1]; input uy in [-1, 1]; x' = x + ux; y' = y + uy; init x = 0, y = 0; }
region A = box { x in [4, 5], y in [4, 5] };
region B = box { x in [6, 7], y in [-1, 0] };
region GOAL = box { x in [0, 1], y in [6, 7] };
spec s = F[0,12] (G[0,3] A | G[0,3] B) & G[0,24] x <= 8 & F[16,24] GOAL;
split s at 0, 8, 16, 24;
";
    let p = load(src);
    let spec = &p.specs[0];
    let classes: Vec<&str> = spec.conjuncts.iter().map(|c| c.kind_name()).collect();
    assert_eq!(classes, ["target", "safety", "target"]);
    assert_eq!(spec.conjuncts[0].complete_interval(), stlc::ir::Interval::new(0, 15));
    for mode in [Mode::Algorithm1, Mode::Modular, Mode::Monolithic] {
        let r = synthesise(&p, spec, mode, &options(Objective::Effort { weight: 1.0 }));
        assert_eq!(r.outcome, Outcome::Satisfied, "{mode:?}: {}", r.message);
        assert!(recheck(&p, r.trajectory.as_ref().unwrap()) >= -1e-6, "{mode:?}");
    }
    // The pieces: clipped to end ℓ = 3 steps before their segment does.
    let split = stlc::lower::complete(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap());
    let names = &p.models[0].states;
    let pieces: Vec<String> = split.segments.iter().map(|s| s.targets[0].as_ref().map_or("false".into(), |t| stlc::ir::print::formula(&t.formula, names))).collect();
    assert_eq!(pieces, ["F[0,5] (G[0,3] A | G[0,3] B)", "F[8,12] (G[0,3] A | G[0,3] B)", "false"]);
}

/// An until conjunct (beyond the paper), as stlpy's DoorPuzzle has them: keep
/// out of the door until the key is reached. Segments before the witness's hold
/// φ throughout (pending pieces), the witness segment holds it up to ψ, later
/// ones are free of it: the route goes through the door after the key.
#[test]
fn an_until_is_synthesised_modularly() {
    let src = "model plane { state x, y; input ux in [-1, 1]; input uy in [-1, 1]; x' = x + ux; y' = y + uy; init x = 0, y = 0; }
region DOOR = box { x in [3, 4], y in [-5, 5] };
region KEY = box { x in [0, 1], y in [4, 5] };
region GOAL = box { x in [6, 7], y in [0, 1] };
spec s = (!DOOR U[0,14] KEY) & F[10,24] GOAL & G[0,24] y <= 6;
split s at 0, 8, 16, 24;
";
    let p = load(src);
    let spec = &p.specs[0];
    assert_eq!(spec.conjuncts[0].kind_name(), "until");
    assert_eq!(spec.conjuncts[0].complete_interval(), stlc::ir::Interval::new(0, 14));
    for mode in [Mode::Algorithm1, Mode::Modular, Mode::Monolithic] {
        let r = synthesise(&p, spec, mode, &options(Objective::Effort { weight: 1.0 }));
        assert_eq!(r.outcome, Outcome::Satisfied, "{mode:?}: {}", r.message);
        let traj = r.trajectory.as_ref().unwrap();
        assert!(recheck(&p, traj) >= -1e-6, "{mode:?}");
        // The goal lies past the door: the route crosses it, after the key.
        assert!(traj.states.iter().any(|s| (3.0..=4.0).contains(&s[0])), "{mode:?}");
    }
    let split = stlc::lower::complete(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap());
    let names = &p.models[0].states;
    let text = |t: &Option<stlc::lower::Piece>| t.as_ref().map_or("-".into(), |t| stlc::ir::print::formula(&t.formula, names));
    let rows: Vec<(String, String)> = split.segments.iter().map(|s| (text(&s.targets[0]), text(&s.pending[0]))).collect();
    assert_eq!(rows, [("!DOOR U[0,8] KEY".into(), "G[0,8] !DOOR".into()), ("G[8,8] (!DOOR U[0,6] KEY)".into(), "G[8,16] !DOOR".into()), ("-".into(), "-".into())]);
}

/// A spec outside the fragment whose disjunction makes alternatives in it
/// (either/or missions): modular synthesis tries them in order, each over an
/// automatic split, and the answer satisfies the original spec (re-monitored).
#[test]
fn an_either_or_mission_is_synthesised_through_its_alternatives() {
    let dir = scratch("alternatives");
    let spec = dir.join("either.stl");
    // A is behind the wall, B is not: the first alternative fails, the second answers.
    std::fs::write(&spec, "model plane { state x, y; input ux in [-1, 1]; input uy in [-1, 1]; x' = x + ux; y' = y + uy; init x = 0, y = 0; }
region A = box { x in [4, 5], y in [4, 5] };
region B = box { x in [-6, -5], y in [0, 1] };
region WALL = box { x in [2, 3], y in [-9, 9] };
spec s = G[0,20] !WALL & (F[0,10] G[0,2] A | F[0,10] G[0,2] B) & G[0,20] y <= 8;
").unwrap();
    let check = stlc(&["check", spec.to_str().unwrap()]);
    assert!(text(&check.stdout).contains("its disjunctions make 2 alternatives in it"), "{}", text(&check.stdout));
    let traj = dir.join("t.csv");
    let o = stlc(&["synth", spec.to_str().unwrap(), "--out", traj.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert_eq!(code(&o), 0, "{err}");
    assert!(err.contains("alternative 1: G[0,20] !WALL & F[0,10] G[0,2] A") && err.contains("alternative 2 answered"), "{err}");
    assert!(text(&o.stdout).contains("satisfied (modular"), "{}", text(&o.stdout));
    let m = stlc(&["monitor", spec.to_str().unwrap(), traj.to_str().unwrap()]);
    assert_eq!(code(&m), 0, "{}", text(&m.stdout));
}

/// A response pattern (beyond the paper): whenever at home, reach the charger
/// within 4 steps. Near each split point a visit home must be answered before
/// the segment ends; the trajectory satisfies the spec. (The monolithic MILP of
/// this mission is beyond microlp's 20 s.)
#[test]
fn a_response_pattern_is_synthesised_modularly() {
    let src = "model robot { state x, y; input ux in [-1, 1]; input uy in [-1, 1]; x' = x + ux; y' = y + uy; init x = 0, y = 5; }
region HOME    = box { x in [5, 7], y in [4, 6] };
region CHARGER = box { x in [5, 7], y in [1, 3] };
region TARGET  = box { x in [1, 3], y in [4, 6] };
spec s = G[0,20] (HOME -> F[0,4] CHARGER) & G[0,16] F[0,8] HOME & G[0,16] F[0,8] TARGET & G[0,24] (x >= 0 & y >= 0 & x <= 8 & y <= 7);
split s at 0, 8, 16, 24;
";
    let p = load(src);
    let spec = &p.specs[0];
    assert_eq!(spec.conjuncts[0].kind_name(), "response");
    assert_eq!(spec.conjuncts[0].complete_interval(), stlc::ir::Interval::new(0, 24));
    let r = synthesise(&p, spec, Mode::Modular, &options(Objective::Effort { weight: 1.0 }));
    assert_eq!(r.outcome, Outcome::Satisfied, "{}", r.message);
    assert!(recheck(&p, r.trajectory.as_ref().unwrap()) >= -1e-6);
    // Segment 1 keeps G[0,4] (…) and answers steps 5..8 by step 8.
    let split = stlc::lower::complete(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap());
    let names = &p.models[0].states;
    let first: Vec<String> = split.segments[0].pieces.iter().filter(|x| x.conjunct == 0).map(|x| stlc::ir::print::formula(&x.formula, names)).collect();
    assert_eq!(first, ["G[0,4] (!HOME | F[0,4] CHARGER)", "G[5,5] (!HOME | F[0,3] CHARGER)", "G[6,6] (!HOME | F[0,2] CHARGER)", "G[7,7] (!HOME | F[0,1] CHARGER)", "G[8,8] (!HOME | F[0,0] CHARGER)"]);
}
