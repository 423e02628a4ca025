//! Compiler throughput, as a table (not a timed test):
//!
//!     cargo bench --bench compiler
//!
//! A generated spec of about N lines (a model, N/2 box regions, one spec with
//! N/2 progress conjuncts over them, a split every 50 steps): the time of the
//! front end (parse, check) and of the complete split, median of 5 runs each, and
//! the time per line, which stays flat when the cost is linear in size.

use std::time::Instant;

use stlc::check::Limits;
use stlc::driver::analyse;

fn spec(lines: usize) -> String {
    let n = lines / 2;
    let mut s = String::from("model m {\n    state x, y;\n    input u in [-1, 1];\n    x' = x + u;\n    y' = y;\n    init x = 0, y = 0;\n}\n");
    for i in 0..n {
        s.push_str(&format!("region R{i} = box {{ x in [{}, {}], y in [-1, 1] }};\n", i % 7, i % 7 + 2));
    }
    s.push_str("spec s for m =\n      G[0,10] F[0,5] R0\n");
    for i in 1..n {
        s.push_str(&format!("    & G[{i},{}] F[0,5] R{i}\n", i + 10));
    }
    s.push_str(";\n");
    let l = n - 1 + 15;
    let points: Vec<String> = (0..l).step_by(50).chain(std::iter::once(l)).map(|k| k.to_string()).collect();
    s.push_str(&format!("split s at {};\n", points.join(", ")));
    s
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let limits = Limits::default();
    println!("| lines | bytes | parse + check (ms) | complete split (ms) | total per line (µs) |");
    println!("|---:|---:|---:|---:|---:|");
    for lines in [1_000usize, 10_000, 100_000] {
        let text = spec(lines);
        let (mut front, mut split) = (Vec::new(), Vec::new());
        for _ in 0..5 {
            let t = Instant::now();
            let a = analyse(text.as_bytes(), &limits, false);
            front.push(t.elapsed().as_secs_f64() * 1e3);
            let p = a.program().expect("the generated spec checks");
            let spec = &p.specs[0];
            let t = Instant::now();
            let fragment = spec.fragment("bench").unwrap();
            let complete = stlc::lower::complete(&fragment, spec.split.as_ref().unwrap());
            split.push(t.elapsed().as_secs_f64() * 1e3);
            assert!(complete.segments.len() > 1);
        }
        let (f, s) = (median(front), median(split));
        println!("| {} | {} | {f:.1} | {s:.1} | {:.2} |", text.lines().count(), text.len(), (f + s) * 1e3 / text.lines().count() as f64);
    }
}
