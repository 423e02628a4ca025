//! `stlc compile`: the build directory, its manifest (hashes checked with
//! `sha256sum`), byte-identical rebuilds, warning-free monitors (compiled with
//! `cc -Werror` and `rustc -D warnings`), nothing written on errors, and
//! automatic splits for missions without a `split` declaration.

use std::path::Path;
use std::process::Command;

use super::common::{code, scratch, stlc, text};

fn sha256sum(path: &Path) -> String {
    let o = Command::new("sha256sum").arg(path).output().expect("sha256sum runs");
    text(&o.stdout).split_whitespace().next().unwrap().to_string()
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
}

/// Every file under `dir` with its content, sorted by path.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((p.display().to_string(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn the_manifest_matches_the_files_and_a_rebuild_is_identical() {
    let out = scratch("compile-manifest");
    let o = stlc(&["compile", "specs/robot_monitoring.stl", "--out-dir", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let dir = out.join("robot_monitoring");
    let m = manifest(&dir);
    let input = &m["inputs"][0];
    assert_eq!(input["path"], "specs/robot_monitoring.stl");
    assert_eq!(input["sha256"].as_str().unwrap(), sha256sum(&super::common::root().join("specs/robot_monitoring.stl")));
    let artifacts = m["artifacts"].as_array().unwrap();
    let kinds: Vec<&str> = artifacts.iter().map(|a| a["kind"].as_str().unwrap()).collect();
    // The declared split has three segments.
    for (kind, count) in [("summary", 1), ("split-json", 1), ("split-stl", 1), ("segment-lp", 3), ("monolithic-lp", 1), ("monolithic-mps", 1), ("monitor-rust", 1), ("monitor-c-header", 1), ("monitor-c-source", 1)] {
        assert_eq!(kinds.iter().filter(|k| **k == kind).count(), count, "{kind} in {kinds:?}");
    }
    for a in artifacts {
        let path = dir.join(a["path"].as_str().unwrap());
        assert_eq!(a["sha256"].as_str().unwrap(), sha256sum(&path), "{}", path.display());
        assert_eq!(a["bytes"].as_u64().unwrap(), std::fs::metadata(&path).unwrap().len());
    }
    // One line per artifact and the manifest.
    assert_eq!(text(&o.stdout).lines().filter(|l| l.starts_with("wrote")).count(), artifacts.len() + 1);
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("monitoring/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["length"], 45);
    assert_eq!(summary["split"]["source"], "declared");
    assert_eq!(summary["conjuncts"][2]["class"], "target");
    assert_eq!(summary["conjuncts"][2]["complete_interval"], serde_json::json!([20, 45]));
    let before = snapshot(&dir);
    let again = stlc(&["compile", "specs/robot_monitoring.stl", "--out-dir", out.to_str().unwrap()]);
    assert_eq!(code(&again), 0);
    assert!(text(&again.stdout).lines().all(|l| l.starts_with("unchanged")), "{}", text(&again.stdout));
    assert_eq!(before, snapshot(&dir), "a rebuild changed the build directory");
}

#[test]
fn every_shipped_specs_monitors_compile_without_warnings() {
    let out = scratch("compile-monitors");
    let mut args = vec!["compile".to_string(), "--out-dir".into(), out.display().to_string()];
    for e in std::fs::read_dir(super::common::root().join("specs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "stl") {
            args.push(format!("specs/{}", p.file_name().unwrap().to_string_lossy()));
        }
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = stlc(&refs);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let mut built = 0;
    for (path, _) in snapshot(&out) {
        let p = Path::new(&path);
        if p.file_name().is_some_and(|n| n == "monitor.c") {
            let c = Command::new("cc").args(["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-c"]).arg(p).arg("-o").arg(p.with_extension("o")).output().unwrap();
            assert!(c.status.success(), "{path}:\n{}", text(&c.stderr));
            built += 1;
        }
        if p.file_name().is_some_and(|n| n == "monitor.rs") {
            let r = Command::new("rustc").args(["--edition", "2021", "--crate-type", "lib", "-D", "warnings"]).arg(p).arg("-o").arg(p.with_extension("rlib")).output().unwrap();
            assert!(r.status.success(), "{path}:\n{}", text(&r.stderr));
            built += 1;
        }
    }
    // Six shipped specs, two monitors each.
    assert_eq!(built, 12);
}

#[test]
fn a_file_with_errors_writes_nothing() {
    let out = scratch("compile-errors");
    let bad = out.join("bad.stl");
    std::fs::write(&bad, "model m { state x; }\nspec s = G[0,5] y > 1;\n").unwrap();
    let root = out.join("build");
    let o = stlc(&["compile", "specs/robot_monitoring.stl", bad.to_str().unwrap(), "--out-dir", root.to_str().unwrap()]);
    assert_eq!(code(&o), 1, "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("E0"), "{}", text(&o.stderr));
    assert!(!root.exists(), "something was written");
}

/// A mission as a user would write it, with no `split` declaration.
const PATROL: &str = "// A rover patrols two stations and parks.
model rover {
    state x, y;
    input vx in [-1, 1];
    input vy in [-1, 1];
    x' = x + vx;
    y' = y + vy;
    init x = 0, y = 0;
}
region YARD    = box { x in [0, 10], y in [0, 10] };
region ALPHA   = box { x in [0, 2], y in [0, 2] };
region BRAVO   = box { x in [6, 8], y in [0, 2] };
region PARKING = box { x in [8, 10], y in [8, 10] };

spec patrol for rover =
      G[0,40] F[0,12] ALPHA
    & G[0,40] F[0,12] BRAVO
    & F[45,55] G[0,4] PARKING
    & G[0,60] YARD;
";

#[test]
fn a_mission_without_a_split_is_built_with_an_automatic_one() {
    let out = scratch("compile-auto");
    let file = out.join("patrol.stl");
    std::fs::write(&file, PATROL).unwrap();
    let o = stlc(&["compile", file.to_str().unwrap(), "--out-dir", out.join("build").to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("split chosen automatically: 0,"), "{}", text(&o.stderr));
    let dir = out.join("build/patrol/patrol");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["split"]["source"], "automatic");
    let kappa: Vec<u64> = summary["split"]["kappa"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    assert!(kappa.len() > 2 && kappa[0] == 0 && *kappa.last().unwrap() == 60);
    let lps = std::fs::read_dir(&dir).unwrap().filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("segment-")).count();
    assert_eq!(lps, kappa.len() - 1);
    // The split's text form checks.
    let back = stlc(&["check", dir.join("split.stl").to_str().unwrap()]);
    assert_eq!(code(&back), 0, "{}", text(&back.stderr));
}
