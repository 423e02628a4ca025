//! The SVG pictures against golden files (rendered with `rsvg-convert` and looked
//! at when they were written; `UPDATE_GOLDEN=1` rewrites them), and the layout
//! rules they must keep: numeric ticks on every axis, a legend of segments, and
//! region labels outside the data.

use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::synth::Trajectory;

fn golden(name: &str, actual: &str) {
    let path = format!("{}/tests/data/svg/{name}", env!("CARGO_MANIFEST_DIR"));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(std::path::Path::new(&path).parent().unwrap()).unwrap();
        std::fs::write(&path, actual).unwrap();
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|_| panic!("{path} missing: run with UPDATE_GOLDEN=1"));
    assert!(expected == actual, "{name} differs from {path} (UPDATE_GOLDEN=1 rewrites it; look at it with rsvg-convert first)");
}

fn case_study() -> (stlc::check::Program, stlc::syntax::ast::File) {
    let src = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/specs/robot_monitoring.stl")).unwrap();
    let a = analyse(&src, &Limits::default(), false);
    (a.program().unwrap().clone(), a.file.unwrap())
}

/// A fixed trajectory through the case study's regions: TARGET, HOME, CHARGER.
fn trajectory() -> Trajectory {
    let waypoints: [(f64, f64); 8] = [(0.0, 5.0), (2.0, 5.0), (2.0, 5.0), (6.0, 5.0), (6.0, 5.0), (2.0, 5.0), (6.0, 5.0), (6.0, 2.0)];
    let mut states = vec![vec![0.0, 5.0]];
    for w in waypoints.windows(2) {
        let (from, to) = (w[0], w[1]);
        let steps = (to.0 - from.0).abs().max((to.1 - from.1).abs()).max(1.0) as usize;
        for s in 1..=steps {
            let f = s as f64 / steps as f64;
            states.push(vec![from.0 + f * (to.0 - from.0), from.1 + f * (to.1 - from.1)]);
        }
    }
    states.truncate(46);
    while states.len() < 46 {
        states.push(states[states.len() - 1].clone());
    }
    let segment = (0..46).map(|k| if k <= 15 { 0 } else if k <= 30 { 1 } else { 2 }).collect();
    Trajectory { inputs: states.windows(2).map(|w| vec![w[1][0] - w[0][0], w[1][1] - w[0][1]]).collect(), states, segment }
}

/// The numbers drawn as tick labels (text elements whose content is a number).
fn tick_labels(svg: &str) -> Vec<f64> {
    svg.lines().filter_map(|l| l.strip_suffix("</text>")).filter_map(|l| l.rsplit('>').next()).filter_map(|t| t.parse().ok()).collect()
}

#[test]
fn trajectory_plot_has_axes_legend_and_labels_off_the_data() {
    let (p, _) = case_study();
    let svg = stlc::emit::plot::svg(&p, &p.specs[0], &trajectory());
    golden("plot_case_study.svg", &svg);
    let ticks = tick_labels(&svg);
    // x and y ticks of the plane (0..8, 0..6) and the time axes (0..40).
    for v in [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 20.0, 30.0, 40.0] {
        assert!(ticks.contains(&v), "no tick {v}");
    }
    for label in ["time step k", "segment 1: 0–15", "segment 2: 15–30", "segment 3: 30–45", "x over time", "y over time"] {
        assert!(svg.contains(label), "no {label:?}");
    }
    // Region names are written only in the legend and beside the time panels,
    // never inside the plane panel (x 80..440), where the trajectory is.
    for name in ["SAFE", "TARGET", "HOME", "CHARGER"] {
        for line in svg.lines().filter(|l| l.starts_with("<text") && l.contains(&format!(">{name}</text>"))) {
            let x: f64 = line.split("x=\"").nth(1).unwrap().split('"').next().unwrap().parse().unwrap();
            assert!(x > 440.0, "{name} label at x = {x} is inside the plane panel");
        }
    }
}

#[test]
fn split_timeline_has_a_time_axis_and_a_segment_legend() {
    let (p, file) = case_study();
    let spec = &p.specs[0];
    let fragment = spec.fragment("test").unwrap();
    let split = stlc::lower::complete(&fragment, spec.split.as_ref().unwrap());
    let svg = stlc::emit::timeline::svg(&p, spec, &split);
    golden("timeline_case_study.svg", &svg);
    let _ = file;
    let ticks = tick_labels(&svg);
    for v in [0.0, 5.0, 15.0, 30.0, 45.0] {
        assert!(ticks.contains(&v), "no tick {v}");
    }
    for label in ["time step k", "segment 1 [0, 15]", "segment 2 [15, 30]", "segment 3 [30, 45]", "κ=45"] {
        assert!(svg.contains(label), "no {label:?}");
    }
}
