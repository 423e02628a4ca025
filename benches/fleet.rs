//! Fleet throughput: `stlc monitor` (release CLI) over a directory of many small
//! logs with 1 and 2 jobs, paired runs, medians and the median of the paired
//! ratios.
//!
//! ```sh
//! cargo bench --bench fleet        # 400 logs of 3000 steps, the case-study mission
//! ```

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    assert!(Command::new("cargo").args(["build", "--release", "--quiet"]).current_dir(&root).status().unwrap().success());
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
    let stlc = target.join("release/stlc");
    // 400 logs of a robot wandering around the room (a fixed pseudo-random walk).
    let dir = std::env::temp_dir().join("stlc-bench-fleet");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (logs, steps) = (400, 3000);
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut step = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % 1000) as f64 / 10_000.0 - 0.05
    };
    for i in 0..logs {
        let (mut x, mut y) = (4.0f64, 4.0f64);
        let mut text = String::from("x,y\n");
        for _ in 0..steps {
            x = (x + step()).clamp(0.5, 7.5);
            y = (y + step()).clamp(0.5, 6.5);
            text.push_str(&format!("{x:.4},{y:.4}\n"));
        }
        std::fs::write(dir.join(format!("log-{i:03}.csv")), text).unwrap();
    }
    let spec = root.join("specs/robot_monitoring.stl");
    let run = |jobs: &str| {
        let t = Instant::now();
        let o = Command::new(&stlc).args(["monitor", spec.to_str().unwrap(), dir.to_str().unwrap(), "--jobs", jobs, "--format", "csv"]).output().unwrap();
        assert!(o.status.code().unwrap_or(2) <= 1, "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), logs + 1);
        t.elapsed().as_secs_f64()
    };
    let (mut one, mut two, mut ratio) = (vec![], vec![], vec![]);
    for _ in 0..9 {
        let (a, b) = (run("1"), run("2"));
        one.push(a);
        two.push(b);
        ratio.push(a / b);
    }
    println!("| logs × steps | 1 job | 2 jobs | speed-up (median of paired ratios) |");
    println!("|---|---:|---:|---:|");
    println!("| {logs} × {steps} | {:.3} s | {:.3} s | {:.2}× |", median(one), median(two), median(ratio));
}
