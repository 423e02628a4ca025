//! Monitoring throughput and peak memory over trace families, as a table (not a
//! timed test):
//!
//!     cargo bench --bench monitor                        # 10^6 and 10^7 samples
//!     STLC_BENCH_MAX=1000000 cargo bench --bench monitor
//!     STLC_BENCH_BASELINE=/path/to/old/stlc cargo bench --bench monitor
//!
//! Needs `rustc`, `cc` and GNU time (`/usr/bin/time`, Debian package `time`).
//! Four trace families of the case study's room, because speed that holds on
//! one kind of signal only is not speed users see:
//! - `smooth`: a slow orbit, x = 4 + 3.5 sin(0.05k), y = 3.5 + 3 cos(0.035k), 4 decimals;
//! - `walk`: a random walk alternating with noisy patrols of the mission's
//!   regions (mixed verdicts; region edges crossed all the time), 5 decimals;
//! - `ties`: the same walk quantised to 2 decimals, so samples sit exactly on
//!   the regions' round-number bounds and some steps have robustness exactly 0
//!   (the ±1 network starts); `ties+1e-7` is it nudged off the bounds, and the
//!   ratio of the two is the cost of the tie path;
//! - `violation`: long stretches outside the room, then inside, 4 decimals.
//!
//! For each formula (and the case-study mission with every window 10× longer),
//! family and length: `stlc monitor` (the release CLI end to end on a CSV file,
//! report only and with `--signal --format csv`, best of 3 runs (5 against a
//! baseline), peak memory
//! from GNU time), and the monitors `stlc compile --emit monitor-rust|monitor-c`
//! generates, compiled with `rustc -O` / `cc -O2` as the header says, driven
//! through their push API by a harness that reads the same samples from a
//! binary file first and times the push loop only.
//!
//! With `STLC_BENCH_BASELINE` (another build's `stlc`, e.g. the previous
//! release's: `benches/compare-monitor.sh REV` builds one), every figure is
//! also measured with it, on the same traces, and each row gets the ratio of
//! the two (> 1: this build is faster). The bench exits 1 when a ratio is below
//! `STLC_BENCH_FLOOR` (default 0.67: a loss of 1.5× on any family and path).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

const HEADER: &str = "model robot { state x, y; }
region SAFE    = box { x in [0, 8], y in [0, 7] };
region TARGET  = box { x in [1, 3], y in [4, 6] };
region HOME    = box { x in [5, 7], y in [4, 6] };
region CHARGER = box { x in [5, 7], y in [1, 3] };
";

fn specs() -> Vec<(String, String)> {
    let mission = |s: u32| {
        format!(
            "spec f = G[0,{}] F[0,{}] TARGET & G[{},{}] F[0,{}] HOME & F[{},{}] G[0,{}] CHARGER & G[0,{}] SAFE;",
            35 * s, 5 * s, 15 * s, 40 * s, 5 * s, 20 * s, 42 * s, 3 * s, 45 * s
        )
    };
    vec![
        ("G[0,100] x > 0".into(), "spec f = G[0,100] x > 0;".into()),
        ("G[0,35] F[0,5] (1 <= x & x <= 3)".into(), "spec f = G[0,35] F[0,5] (1 <= x & x <= 3);".into()),
        ("case-study mission ×1".into(), mission(1)),
        ("case-study mission ×10".into(), mission(10)),
    ]
}

/// A small xorshift generator: the same traces on every machine.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The patrol the mission asks for, one 45-step cycle: TARGET and HOME in turn
/// every two steps, HOME at the end, then four steps in the CHARGER.
fn patrol(k: usize) -> (f64, f64) {
    match k {
        0..=38 if k % 4 == 0 => (2.0, 5.0),
        0..=38 if k % 4 == 2 => (6.0, 5.0),
        0..=38 => (4.0, 5.0),
        39 | 40 => (6.0, 5.0),
        _ => (6.0, 2.0),
    }
}

/// A family's samples and the decimals its log is written with.
fn family(name: &str, n: usize) -> (Vec<(f64, f64)>, usize) {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let walk = |rng: &mut Rng| {
        let (mut x, mut y) = (4.0, 3.5);
        (0..n)
            .map(|k| {
                if (k / 900) % 2 == 1 {
                    let (px, py) = patrol(k % 45);
                    (x, y) = (px + rng.uniform(-0.4, 0.4), py + rng.uniform(-0.4, 0.4));
                } else {
                    x = (x + rng.uniform(-0.3, 0.3)).clamp(-0.5, 8.5);
                    y = (y + rng.uniform(-0.3, 0.3)).clamp(-0.5, 7.5);
                }
                (x, y)
            })
            .collect::<Vec<_>>()
    };
    match name {
        "smooth" => ((0..n).map(|k| (4.0 + 3.5 * (k as f64 * 0.05).sin(), 3.5 + 3.0 * (k as f64 * 0.035).cos())).collect(), 4),
        "walk" => (walk(&mut rng), 5),
        "ties" => (walk(&mut rng), 2),
        "ties+1e-7" => (walk(&mut rng).into_iter().map(|(x, y)| (round(x, 2) + 1e-7, round(y, 2) + 1e-7)).collect(), 7),
        "violation" => (
            (0..n)
                .map(|k| {
                    let t = k as f64 * 0.05;
                    let x = if (k / 5000) % 2 == 0 { 9.0 + t.sin() } else { 4.0 + 3.5 * t.sin() };
                    (x, 3.5 + 3.0 * (0.7 * t).cos())
                })
                .collect(),
            4,
        ),
        _ => unreachable!("a family named above"),
    }
}

fn round(v: f64, decimals: usize) -> f64 {
    format!("{v:.decimals$}").parse().expect("a number")
}

const FAMILIES: [&str; 5] = ["smooth", "walk", "ties", "ties+1e-7", "violation"];

/// Write the family's CSV log and the same numbers (as parsed from it) as
/// little-endian f64 pairs for the harnesses.
fn write_trace(dir: &Path, name: &str, n: usize) -> (PathBuf, PathBuf) {
    let (csv, bin) = (dir.join(format!("{name}-{n}.csv")), dir.join(format!("{name}-{n}.f64")));
    if csv.exists() && bin.exists() {
        return (csv, bin);
    }
    let (samples, decimals) = family(name, n);
    let mut text = std::io::BufWriter::new(std::fs::File::create(&csv).unwrap());
    let mut raw = std::io::BufWriter::new(std::fs::File::create(&bin).unwrap());
    writeln!(text, "x,y").unwrap();
    for (x, y) in samples {
        let (xs, ys) = (format!("{x:.decimals$}"), format!("{y:.decimals$}"));
        writeln!(text, "{xs},{ys}").unwrap();
        for v in [xs, ys] {
            raw.write_all(&v.parse::<f64>().unwrap().to_le_bytes()).unwrap();
        }
    }
    (csv, bin)
}

/// Wall seconds (best of `runs`) and peak resident kB of a command.
fn timed(program: &Path, args: &[&str], runs: usize) -> (f64, u64) {
    let mut best = (f64::INFINITY, 0);
    for _ in 0..runs {
        let out = Command::new("/usr/bin/time").args(["-f", "%e %M"]).arg(program).args(args).output().expect("runs");
        assert!(out.status.success() || out.status.code() == Some(1), "{}", String::from_utf8_lossy(&out.stderr));
        let err = String::from_utf8_lossy(&out.stderr);
        let mut parts = err.lines().last().unwrap_or("").split_whitespace();
        let secs: f64 = parts.next().and_then(|s| s.parse().ok()).unwrap_or(f64::NAN);
        let kb: u64 = parts.next().and_then(|s| s.parse().ok()).unwrap_or(0);
        if secs < best.0 {
            best = (secs, kb);
        }
    }
    best
}

/// Samples per second of a harness's push loop (best of `runs`), which prints it.
fn pushed(harness: &Path, bin: &Path, runs: usize) -> f64 {
    (0..runs)
        .map(|_| {
            let out = Command::new(harness).arg(bin).output().expect("runs");
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
            String::from_utf8_lossy(&out.stdout).split_whitespace().next().and_then(|s| s.parse::<f64>().ok()).unwrap_or(f64::NAN)
        })
        .fold(0.0, f64::max)
}

/// The generated Rust and C monitors of `stl`, with harnesses: `(rust, c)`.
fn harnesses(stlc: &Path, stl: &Path, dir: &Path, tag: &str) -> (PathBuf, PathBuf) {
    let rs = dir.join(format!("m{tag}.rs"));
    assert!(Command::new(stlc).args(["compile", stl.to_str().unwrap(), "--emit", "monitor-rust", "-o", rs.to_str().unwrap()]).status().unwrap().success());
    let main_rs = dir.join(format!("main{tag}.rs"));
    std::fs::write(
        &main_rs,
        format!(
            "#[path = \"{}\"] mod m;
fn main() {{
    let bytes = std::fs::read(std::env::args().nth(1).unwrap()).unwrap();
    let xs: Vec<[f64; 2]> = bytes.chunks_exact(16).map(|c| [f64::from_le_bytes(c[..8].try_into().unwrap()), f64::from_le_bytes(c[8..].try_into().unwrap())]).collect();
    let mut mon = m::Monitor::new();
    let (mut sat, mut acc) = (0u64, 0.0f64);
    let start = std::time::Instant::now();
    for x in &xs {{ if let Some(v) = mon.push(x) {{ sat += v.satisfied as u64; acc += v.robustness.clamp(-1e9, 1e9); }} }}
    let secs = start.elapsed().as_secs_f64();
    println!(\"{{}} {{sat}} {{acc}}\", xs.len() as f64 / secs);
}}\n",
            rs.display()
        ),
    )
    .unwrap();
    let rexe = dir.join(format!("rust{tag}"));
    assert!(Command::new("rustc").args(["--edition", "2021", "-O"]).arg(&main_rs).arg("-o").arg(&rexe).status().unwrap().success());
    let base = dir.join(format!("c{tag}"));
    assert!(Command::new(stlc).args(["compile", stl.to_str().unwrap(), "--emit", "monitor-c", "-o", base.to_str().unwrap()]).status().unwrap().success());
    let main_c = dir.join(format!("main{tag}.c"));
    std::fs::write(
        &main_c,
        format!(
            "#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include \"c{tag}.h\"
int main(int argc, char **argv) {{
    FILE *f = fopen(argv[1], \"rb\");
    long n, k; double (*xs)[2]; stl_f_monitor *m = malloc(sizeof *m); stl_f_verdict v;
    unsigned long long sat = 0; double acc = 0; struct timespec a, b;
    (void)argc;
    fseek(f, 0, SEEK_END); n = ftell(f) / 16; rewind(f);
    xs = malloc(16 * n);
    if (fread(xs, 16, n, f) != (size_t)n) return 1;
    stl_f_init(m);
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (k = 0; k < n; k++) if (stl_f_push(m, xs[k], &v)) {{ sat += v.satisfied; acc += fmax(-1e9, fmin(1e9, v.robustness)); }}
    clock_gettime(CLOCK_MONOTONIC, &b);
    printf(\"%f %llu %g\\n\", n / ((b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec)), sat, acc);
    return 0;
}}\n"
        ),
    )
    .unwrap();
    let cexe = dir.join(format!("cexe{tag}"));
    assert!(Command::new("cc").args(["-std=c99", "-O2"]).arg(&main_c).arg(base.with_extension("c")).arg("-lm").arg("-o").arg(&cexe).status().unwrap().success());
    (rexe, cexe)
}

/// One build's figures on one trace: samples/s of the CLI (report, signal), the
/// generated Rust and C monitors, and the CLI's peak memory.
struct Figures {
    report: f64,
    signal: f64,
    rust: f64,
    c: f64,
    peak_mb: u64,
}

fn measure(stlc: &Path, stl: &Path, (rexe, cexe): &(PathBuf, PathBuf), csv: &Path, bin: &Path, n: usize, runs: usize) -> Figures {
    let (s1, m1) = timed(stlc, &["monitor", stl.to_str().unwrap(), csv.to_str().unwrap()], runs);
    let (s2, m2) = timed(stlc, &["monitor", stl.to_str().unwrap(), csv.to_str().unwrap(), "--signal", "--format", "csv"], runs);
    Figures { report: n as f64 / s1, signal: n as f64 / s2, rust: pushed(rexe, bin, runs), c: pushed(cexe, bin, runs), peak_mb: m1.max(m2) / 1024 }
}

fn main() {
    let max: usize = std::env::var("STLC_BENCH_MAX").ok().and_then(|s| s.parse().ok()).unwrap_or(10_000_000);
    let floor: f64 = std::env::var("STLC_BENCH_FLOOR").ok().and_then(|s| s.parse().ok()).unwrap_or(0.67);
    let baseline = std::env::var_os("STLC_BENCH_BASELINE").map(PathBuf::from);
    // Best of more runs when the figures are compared: a ratio of two noisy
    // minima is noisier than either.
    let runs = if baseline.is_some() { 5 } else { 3 };
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join("stlc-bench-monitor");
    std::fs::create_dir_all(&dir).unwrap();
    assert!(Command::new("cargo").args(["build", "--release", "--quiet"]).current_dir(&root).status().unwrap().success());
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
    let stlc = target.join("release/stlc");
    let rate = |r: f64| format!("{:.1}", r / 1e6);
    print!("| formula | trace | samples | CLI report (M/s) | CLI --signal csv (M/s) | generated Rust (M/s) | generated C (M/s) | CLI peak (MB) |");
    println!("{}", if baseline.is_some() { " ratios to the baseline: report, signal, Rust, C |" } else { "" });
    println!("|---|---|---:|---:|---:|---:|---:|---:|{}", if baseline.is_some() { "---|" } else { "" });
    let mut worst = f64::INFINITY;
    for (i, (label, spec)) in specs().into_iter().enumerate() {
        let stl = dir.join(format!("f{i}.stl"));
        std::fs::write(&stl, format!("{HEADER}{spec}\n")).unwrap();
        let ours = harnesses(&stlc, &stl, &dir, &format!("{i}"));
        let theirs = baseline.as_ref().map(|b| (b, harnesses(b, &stl, &dir, &format!("{i}_base"))));
        // Every family at 10^6 for every formula; 10^7 on the case-study mission.
        let sizes: Vec<usize> = [1_000_000usize, 10_000_000].into_iter().filter(|n| *n <= max && (*n <= 1_000_000 || label == "case-study mission ×1")).collect();
        for n in sizes {
            for name in FAMILIES {
                let (csv, bin) = write_trace(&dir, name, n);
                let f = measure(&stlc, &stl, &ours, &csv, &bin, n, runs);
                print!("| {label} | {name} | {n} | {} | {} | {} | {} | {} |", rate(f.report), rate(f.signal), rate(f.rust), rate(f.c), f.peak_mb);
                if let Some((b, h)) = &theirs {
                    let g = measure(b, &stl, h, &csv, &bin, n, runs);
                    let ratios = [f.report / g.report, f.signal / g.signal, f.rust / g.rust, f.c / g.c];
                    worst = ratios.iter().copied().fold(worst, f64::min);
                    print!(" {} |", ratios.map(|r| format!("{r:.2}")).join(", "));
                }
                println!();
            }
        }
    }
    if baseline.is_some() {
        println!("\nworst ratio to the baseline: {worst:.2} (floor {floor})");
        if worst < floor {
            std::process::exit(1);
        }
    }
}
