//! The automatic split search, as a table (not a timed test):
//!
//!     cargo bench --bench autosplit
//!
//! Missions: the case study, and the case study tiled in time — k copies of its
//! two progress and one target conjuncts shifted by 45 steps each, one safety
//! conjunct over the whole horizon (L = 45 k; k = 16 gives L = 720 and 49
//! conjuncts). Each row: the median wall time of `choose` over several runs, the
//! segments priced, and the largest segment of the split chosen next to the
//! paper's split (every 15 steps, τ 3).

mod missions;

use std::time::Instant;

use missions::HEADER;

use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::synth::autosplit::{choose, Pricer, PricingModel};
use stlc::synth::Objective;


fn tiled(copies: u32) -> String {
    let mut conjuncts = Vec::new();
    for i in 0..copies {
        let o = 45 * i;
        conjuncts.push(format!("G[{o},{}] F[0,5] TARGET", o + 35));
        conjuncts.push(format!("G[{},{}] F[0,5] HOME", o + 15, o + 40));
        conjuncts.push(format!("F[{},{}] G[0,3] CHARGER", o + 20, o + 42));
    }
    conjuncts.push(format!("G[0,{}] SAFE", 45 * copies));
    format!("{HEADER}spec m for robot = {};\n", conjuncts.join("\n    & "))
}

fn main() {
    let limits = Limits::default();
    let objective = Objective::Effort { weight: 1.0 };
    let runs: usize = std::env::var("STLC_BENCH_RUNS").ok().and_then(|v| v.parse().ok()).unwrap_or(7);
    println!("| mission | L | conjuncts | median (ms) | segments priced | chosen: segments, largest binaries | paper's split: largest binaries |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for copies in [1u32, 2, 4, 8, 16] {
        let src = tiled(copies);
        let a = analyse(src.as_bytes(), &limits, false);
        let p = a.program().expect("the tiled mission checks").clone();
        let spec = &p.specs[0];
        let model = p.model_of(spec);
        let fragment = spec.fragment("bench").unwrap();
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..runs {
            let t = Instant::now();
            let auto = choose(&fragment, model, None, objective, &limits).expect("a split");
            times.push(t.elapsed().as_secs_f64() * 1e3);
            last = Some(auto);
        }
        times.sort_by(f64::total_cmp);
        let auto = last.unwrap();
        let pricing = PricingModel::new(model);
        let mut pricer = Pricer::new(&fragment, model, &pricing, Some(&[3.0]), objective, &limits).unwrap();
        let paper: Vec<u32> = (0..=spec.length).step_by(15).collect();
        let paper_largest = pricer.price_split(&paper).map(|s| s.iter().map(|c| c.cost.binaries).max().unwrap_or(0));
        println!(
            "| case study ×{copies} | {} | {} | {:.1} | {} | {}, {} | {} |",
            spec.length,
            spec.conjuncts.len(),
            times[times.len() / 2],
            auto.segments_priced,
            auto.segments.len(),
            auto.largest().binaries,
            paper_largest.map_or_else(|e| e, |b| b.to_string())
        );
    }
}
