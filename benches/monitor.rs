//! Monitoring throughput and peak memory, as a table (not a timed test).
//!
//!     cargo bench --bench monitor                      # 10^4 … 10^7 samples
//!     STLC_BENCH_MAX=1000000 cargo bench --bench monitor
//!
//! Needs `rustc`, `cc` and GNU time (`/usr/bin/time`, Debian package `time`).
//! For each formula (and the same with every window 10× longer) and trace length:
//! - `stlc monitor`: the release CLI end to end on a CSV file (parsing included),
//!   with the report only and with the whole signal (`--signal --format csv`);
//! - generated Rust / C: the monitor from `stlc compile --emit monitor-rust|monitor-c`,
//!   compiled with -O / -O2, fed samples computed in-process (monitor cost only).
//!
//! Samples per second and peak resident memory (GNU time's maximum RSS).

use std::path::{Path, PathBuf};
use std::process::Command;

const HEADER: &str = "model robot { state x, y; }
region SAFE    = box { x in [0, 8], y in [0, 7] };
region TARGET  = box { x in [1, 3], y in [4, 6] };
region HOME    = box { x in [5, 7], y in [4, 6] };
region CHARGER = box { x in [5, 7], y in [1, 3] };
";

fn specs(scale: u32) -> Vec<(String, String)> {
    let s = |v: u32| v * scale;
    vec![
        (format!("G[0,{}] x > 0", s(100)), format!("spec f = G[0,{}] x > 0;", s(100))),
        (format!("G[0,{}] F[0,{}] (1 <= x & x <= 3)", s(35), s(5)), format!("spec f = G[0,{}] F[0,{}] (1 <= x & x <= 3);", s(35), s(5))),
        (
            format!("case-study mission ×{scale}"),
            format!(
                "spec f = G[0,{}] F[0,{}] TARGET & G[{},{}] F[0,{}] HOME & F[{},{}] G[0,{}] CHARGER & G[0,{}] SAFE;",
                s(35), s(5), s(15), s(40), s(5), s(20), s(42), s(3), s(45)
            ),
        ),
    ]
}

/// The benchmark signal: a slow orbit through the room.
fn sample(k: usize) -> (f64, f64) {
    let t = k as f64 * 0.05;
    (4.0 + 3.5 * t.sin(), 3.5 + 3.0 * (0.7 * t).cos())
}

fn timed(cmd: &mut Command) -> (f64, u64) {
    let out = cmd.output().expect("runs");
    assert!(out.status.success() || out.status.code() == Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    let last = err.lines().last().unwrap_or("");
    let mut parts = last.split_whitespace();
    let secs: f64 = parts.next().and_then(|s| s.parse().ok()).unwrap_or(f64::NAN);
    let kb: u64 = parts.next().and_then(|s| s.parse().ok()).unwrap_or(0);
    (secs, kb)
}

fn time_cmd(program: &Path) -> Command {
    let mut c = Command::new("/usr/bin/time");
    c.args(["-f", "%e %M"]).arg(program);
    c
}

fn main() {
    let max: usize = std::env::var("STLC_BENCH_MAX").ok().and_then(|s| s.parse().ok()).unwrap_or(10_000_000);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join("stlc-bench-monitor");
    std::fs::create_dir_all(&dir).unwrap();
    assert!(Command::new("cargo").args(["build", "--release", "--quiet"]).current_dir(&root).status().unwrap().success());
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
    let stlc = target.join("release/stlc");
    let sizes: Vec<usize> = [10_000usize, 100_000, 1_000_000, 10_000_000].into_iter().filter(|n| *n <= max).collect();
    // CSV traces, written once.
    for n in &sizes {
        let p = dir.join(format!("trace{n}.csv"));
        if !p.exists() {
            let mut s = String::with_capacity(n * 24);
            s.push_str("x,y\n");
            for k in 0..*n {
                let (x, y) = sample(k);
                s.push_str(&format!("{x:.4},{y:.4}\n"));
            }
            std::fs::write(&p, s).unwrap();
        }
    }
    println!("| formula | samples | stlc monitor (CLI, CSV) | stlc monitor --signal --format csv | generated Rust | generated C |");
    println!("|---|---|---|---|---|---|");
    for scale in [1u32, 10] {
        for (i, (label, spec)) in specs(scale).into_iter().enumerate() {
            let stl = dir.join(format!("f{scale}_{i}.stl"));
            std::fs::write(&stl, format!("{HEADER}{spec}\n")).unwrap();
            // Generated monitors with a driver that computes samples in-process.
            let rs = dir.join(format!("m{scale}_{i}.rs"));
            assert!(Command::new(&stlc).args(["compile", stl.to_str().unwrap(), "--emit", "monitor-rust", "-o", rs.to_str().unwrap()]).status().unwrap().success());
            let main_rs = dir.join(format!("main{scale}_{i}.rs"));
            std::fs::write(
                &main_rs,
                format!(
                    "#[path = \"{}\"] mod m;\nfn main() {{ let n: usize = std::env::args().nth(1).unwrap().parse().unwrap(); let mut mon = m::Monitor::new(); let mut sat = 0u64; let mut acc = 0.0f64; for k in 0..n {{ let t = k as f64 * 0.05; let x = [4.0 + 3.5 * t.sin(), 3.5 + 3.0 * (0.7 * t).cos()]; if let Some(v) = mon.push(&x) {{ sat += v.satisfied as u64; acc += v.robustness.max(-1e9).min(1e9); }} }} println!(\"{{sat}} {{acc}}\"); }}\n",
                    rs.display()
                ),
            )
            .unwrap();
            let rexe = dir.join(format!("rust{scale}_{i}"));
            assert!(Command::new("rustc").args(["--edition", "2021", "-O"]).arg(&main_rs).arg("-o").arg(&rexe).status().unwrap().success());
            let base = dir.join(format!("c{scale}_{i}"));
            assert!(Command::new(&stlc).args(["compile", stl.to_str().unwrap(), "--emit", "monitor-c", "-o", base.to_str().unwrap()]).status().unwrap().success());
            let main_c = dir.join(format!("main{scale}_{i}.c"));
            std::fs::write(
                &main_c,
                format!(
                    "#include <stdio.h>\n#include <stdlib.h>\n#include <math.h>\n#include \"c{scale}_{i}.h\"\nint main(int argc, char **argv) {{ long n = atol(argv[1]), k; stl_f_monitor m; stl_f_verdict v; unsigned long long sat = 0; double acc = 0; (void)argc; stl_f_init(&m); for (k = 0; k < n; k++) {{ double t = k * 0.05; double x[2]; x[0] = 4.0 + 3.5 * sin(t); x[1] = 3.5 + 3.0 * cos(0.7 * t); if (stl_f_push(&m, x, &v)) {{ sat += v.satisfied; acc += fmax(-1e9, fmin(1e9, v.robustness)); }} }} printf(\"%llu %g\\n\", sat, acc); return 0; }}\n"
                ),
            )
            .unwrap();
            let cexe = dir.join(format!("cexe{scale}_{i}"));
            assert!(Command::new("cc").args(["-std=c99", "-O2"]).arg(&main_c).arg(base.with_extension("c")).arg("-lm").arg("-o").arg(&cexe).status().unwrap().success());
            for n in &sizes {
                let trace = dir.join(format!("trace{n}.csv"));
                let (s1, m1) = timed(time_cmd(&stlc).args(["monitor", stl.to_str().unwrap(), trace.to_str().unwrap()]));
                let (s4, m4) = timed(time_cmd(&stlc).args(["monitor", stl.to_str().unwrap(), trace.to_str().unwrap(), "--signal", "--format", "csv"]));
                let (s2, m2) = timed(time_cmd(&rexe).arg(n.to_string()));
                let (s3, m3) = timed(time_cmd(&cexe).arg(n.to_string()));
                let rate = |s: f64| if s > 0.0 { format!("{:.2} M/s", *n as f64 / s / 1e6) } else { "< 10 ms".into() };
                println!(
                    "| {label} | {n} | {} , {} MB | {} , {} MB | {} , {} MB | {} , {} MB |",
                    rate(s1), m1 / 1024, rate(s4), m4 / 1024, rate(s2), m2 / 1024, rate(s3), m3 / 1024
                );
            }
        }
    }
}
