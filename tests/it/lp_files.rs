//! LP and MPS files read back by HiGHS (only in builds with `--features highs`):
//! the optimum from the file equals the optimum of the in-process solve.

#![cfg(feature = "highs")]

use std::ffi::CString;

use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::milp::solve::{solve, Backend, Status};
use stlc::milp::write;
use stlc::synth::encode::{encode, Objective};

// The only unsafe code in the project: HiGHS's C API, to read a written file back.
fn optimum_from_file(path: &std::path::Path) -> f64 {
    let (status, value) = solve_file(path);
    assert_eq!(status, MODEL_STATUS_OPTIMAL, "{}: HiGHS model status {status}", path.display());
    value
}

const MODEL_STATUS_OPTIMAL: i32 = highs_sys::kHighsModelStatusOptimal;
const MODEL_STATUS_INFEASIBLE: i32 = highs_sys::kHighsModelStatusInfeasible;

/// Read `path` with HiGHS and solve it: the model status and objective value.
#[allow(unsafe_code)]
fn solve_file(path: &std::path::Path) -> (i32, f64) {
    let c = CString::new(path.to_str().unwrap()).unwrap();
    let opt = CString::new("output_flag").unwrap();
    // SAFETY: a fresh HiGHS instance used and destroyed here; the strings outlive
    // the calls.
    unsafe {
        let h = highs_sys::Highs_create();
        highs_sys::Highs_setBoolOptionValue(h, opt.as_ptr(), 0);
        assert_eq!(highs_sys::Highs_readModel(h, c.as_ptr()), 0, "HiGHS could not read {}", path.display());
        assert_eq!(highs_sys::Highs_run(h), 0);
        let status = highs_sys::Highs_getModelStatus(h);
        let v = highs_sys::Highs_getObjectiveValue(h);
        highs_sys::Highs_destroy(h);
        (status, v)
    }
}

#[test]
fn highs_reads_our_files_and_finds_the_same_optimum() {
    let dir = std::env::temp_dir().join(format!("stlc-lp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (file, segment) in [("tests/data/synth_line.stl", None), ("specs/robot_monitoring.stl", Some((30usize, 45usize, vec![5.0, 5.0])))] {
        let src = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/").to_string() + file).unwrap();
        let a = analyse(&src, &Limits::default(), false);
        let p = a.program().unwrap();
        let spec = &p.specs[0];
        let plant = p.model_of(spec).plant().unwrap();
        let (t0, t1, x0, formulas) = match segment {
            None => (0, spec.length as usize, plant.init.to_vec(), vec![spec.formula.clone()]),
            Some((t0, t1, x0)) => {
                let split = stlc::lower::complete(&spec.fragment("test").unwrap(), spec.split.as_ref().unwrap());
                (t0, t1, x0, vec![split.segment_formula(2), split.segments[2].targets[0].clone().unwrap().formula])
            }
        };
        let refs: Vec<&stlc::ir::Formula> = formulas.iter().collect();
        let enc = encode(&plant, &refs, t0, t1, &x0, Objective::Effort { weight: 1.0 }, 0.0);
        let inproc = solve(&enc.model, Backend::Highs, 60.0);
        assert_eq!(inproc.status, Status::Optimal, "{file}");
        let expected = enc.model.objective_value(inproc.values.as_ref().unwrap());
        let micro = solve(&enc.model, Backend::Microlp, 60.0);
        assert!((enc.model.objective_value(micro.values.as_ref().unwrap()) - expected).abs() < 1e-6, "{file}: microlp agrees");
        for (ext, text) in [("lp", write::lp(&enc.model)), ("mps", write::mps(&enc.model))] {
            let path = dir.join(format!("m.{ext}"));
            std::fs::write(&path, text).unwrap();
            let got = optimum_from_file(&path);
            assert!((got - expected).abs() < 1e-6, "{file} .{ext}: {got} vs {expected}");
        }
    }
}

/// Every MILP file of `stlc compile`'s build directory reads back into HiGHS and
/// solves; the monolithic LP and MPS have the same optimum, and segment 1 (from
/// the initial state) is feasible, as modular synthesis finds.
#[test]
fn highs_reads_every_milp_of_a_build_directory() {
    let out = std::env::temp_dir().join(format!("stlc-lp-build-{}", std::process::id()));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_stlc"))
        .args(["compile", "specs/robot_monitoring.stl", "--out-dir"])
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = out.join("robot_monitoring/monitoring");
    let lp = optimum_from_file(&dir.join("monolithic.lp"));
    let mps = optimum_from_file(&dir.join("monolithic.mps"));
    assert!((lp - mps).abs() < 1e-6, "LP {lp} vs MPS {mps}");
    optimum_from_file(&dir.join("segment-1.lp"));
    for z in 2..=3 {
        let (status, _) = solve_file(&dir.join(format!("segment-{z}.lp")));
        assert!(status == MODEL_STATUS_OPTIMAL || status == MODEL_STATUS_INFEASIBLE, "segment {z}: status {status}");
    }
}
