//! The fast monitor against the reference semantics, on generated formulas (every
//! operator, nested, small and large windows) and traces; and trace parsing.

use proptest::prelude::*;

use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::logs::text::csv;
use stlc::monitor::{monitor, Tail};
use stlc::semantics::{robustness, satisfies};

use super::gen::{formula_text, trace};

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn monitor_equals_reference_semantics(text in formula_text(), x in trace()) {
        let a = analyse(format!("model m {{ state x, y; }}\nspec s = {text};").as_bytes(), &Limits::default(), false);
        let f = &a.program().unwrap().specs[0].formula;
        let sig = monitor(f, &x);
        for k in 0..x.len() {
            prop_assert_eq!(sig.robustness[k], robustness(f, &x, k), "{} at k={}", text, k);
            prop_assert_eq!(sig.verdict[k], satisfies(f, &x, k), "{} at k={}", text, k);
            prop_assert_eq!(sig.at(k, Tail::Undecided).is_some(), k + (f.length() as usize) < x.len());
        }
    }
}

#[test]
fn long_windows_cost_no_more() {
    // A window of 10 000 over 50 000 samples: quadratic work would take minutes.
    let a = analyse(b"model m { state x; }\nspec s = G[0,10000] F[0,10000] x >= 0 & (x >= -1 U[0,10000] x >= 0.9);", &Limits::default(), false);
    let f = &a.program().unwrap().specs[0].formula;
    let x: Vec<Vec<f64>> = (0..50_000).map(|k| vec![((k * 7919) % 1000) as f64 / 1000.0]).collect();
    let start = std::time::Instant::now();
    let sig = monitor(f, &x);
    assert!(start.elapsed().as_secs() < 20);
    assert_eq!(sig.decided, 50_000 - 20_000);
    for k in [0, 1234, 29_999] {
        assert_eq!(sig.robustness[k], robustness(f, &x, k));
    }
    // The streaming monitor too, until included.
    let start = std::time::Instant::now();
    let mut s = stlc::monitor::stream::Stream::new(f);
    let mut steps = Vec::new();
    for v in &x {
        s.push(v, &mut |st| steps.push(st));
    }
    s.flush(&mut |st| steps.push(st));
    assert!(start.elapsed().as_secs() < 20);
    assert_eq!(steps.len(), 30_000);
    for k in [0, 1234, 29_999] {
        assert_eq!(steps[k].robustness, sig.robustness[k]);
    }
}

#[test]
fn csv_traces() {
    let states = vec!["x".to_string(), "y".to_string()];
    let t = csv::parse("k,y,x,extra\n0,1,2,a\n1,3,4,b\n", &states).unwrap();
    assert_eq!(t.samples, vec![vec![2.0, 1.0], vec![4.0, 3.0]]);
    let t = csv::parse("t, x , y\r\n0.0, 1, 2\r\n0.5, 3, 4\r\n\r\n", &states).unwrap();
    assert_eq!(t.samples.len(), 2);
    let cases = [
        ("x\n1\n", "no column `y`"),
        ("x,y\n1,2\n3\n", "this row has 1 fields; the header has 2"),
        ("x,y\n1,NaN\n", "not a finite number"),
        ("x,y\n1,abc\n", "`abc` in column `y` is not a number"),
        ("k,x,y\n0,1,2\n2,1,2\n", "expected 1, found 2"),
        ("t,x,y\n1,1,2\n1,1,2\n", "must increase"),
        ("", "empty"),
        ("x,y\n", "no samples"),
    ];
    for (text, needle) in cases {
        let e = csv::parse(text, &states).unwrap_err();
        assert_eq!(e.code.0, "E0501");
        assert!(e.message.contains(needle), "{text:?}: {}", e.message);
    }
    let e = csv::parse("x,y\n1,2\n3,zz\n", &states).unwrap_err();
    assert_eq!(stlc::diagnostics::line_col("x,y\n1,2\n3,zz\n", e.span().unwrap().start), (3, 3));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// The streaming monitor emits every decided step in order, equal to the
    /// reference, whichever samples it runs its network on together (`flush_after`);
    /// `finish` gives the rest with windows cut at the end (and, without the
    /// last flush, the steps a flush would have decided, with the same values).
    #[test]
    fn streaming_monitor_equals_reference_semantics(text in formula_text(), x in trace(), flush_after in prop::collection::vec(any::<bool>(), 40)) {
        let a = analyse(format!("model m {{ state x, y; }}\nspec s = {text};").as_bytes(), &Limits::default(), false);
        let f = &a.program().unwrap().specs[0].formula;
        let mut s = stlc::monitor::stream::Stream::new(f);
        let mut steps: Vec<stlc::monitor::stream::Step> = Vec::new();
        for (sample, flush) in x.iter().zip(&flush_after) {
            s.push(sample, &mut |st| steps.push(st));
            if *flush {
                s.flush(&mut |st| steps.push(st));
            }
        }
        if flush_after[39] {
            s.flush(&mut |st| steps.push(st));
            prop_assert_eq!(steps.len(), x.len().saturating_sub(f.length() as usize));
        }
        steps.extend(s.finish());
        prop_assert_eq!(steps.len(), x.len());
        for (k, st) in steps.iter().enumerate() {
            prop_assert_eq!(st.step, k);
            prop_assert_eq!(st.robustness, robustness(f, &x, k), "{} at k={}", text, k);
            prop_assert_eq!(st.satisfied, satisfies(f, &x, k), "{} at k={}", text, k);
        }
    }

    /// The CSV reader's decimal fast path gives the double `str::parse` gives,
    /// or its error: for plain decimals of every length around the fast path's
    /// limits (19 digits, 2⁵³, 22 after the point), signs, and stray characters.
    #[test]
    fn csv_decimals_read_as_parse_reads_them(sign in prop::sample::select(vec!["", "-", "+", "--"]), int in "[0-9]{0,20}", point in any::<bool>(), frac in "[0-9]{0,24}", tail in prop::sample::select(vec!["", "e3", "x", ".", " "])) {
        let text = format!("{sign}{int}{}{frac}{tail}", if point { "." } else { "" });
        match (csv::decimal(&text), text.parse::<f64>()) {
            (Ok(a), Ok(b)) => prop_assert_eq!(a.to_bits(), b.to_bits(), "{}", text),
            (a, b) => prop_assert_eq!(a.is_ok(), b.is_ok(), "{}", text),
        }
    }
}

/// The signal's number writer (zmij's digits, positional notation) writes every
/// finite f64 exactly as `{}` does: special values, powers of ten at both ends
/// of the range, subnormals, random bit patterns, and full-precision values at
/// every binary exponent below 2^27.
#[test]
fn signal_numbers_are_written_as_display_writes_them() {
    use stlc::emit::report::NumberText;
    let mut text = NumberText::default();
    let mut check = |v: f64| {
        if v.is_finite() {
            assert_eq!(std::str::from_utf8(text.shortest(v)).unwrap(), format!("{v}"), "{v:e}");
        }
    };
    for v in [0.0, -0.0, 1.0, -1.0, 0.1, 0.3, 123.0, 123.456, 1e15, 1e16, 1e17, 1e21, 1e22, 1e-5, 1e-6, 1e-7, 1.5e300, f64::MAX, f64::MIN, f64::MIN_POSITIVE, 5e-324, -5e-324, 2.0f64.powi(53), 9007199254740993.0] {
        check(v);
    }
    for e in -330..310 {
        check(10f64.powi(e));
        check(-1.2345678901234567 * 10f64.powi(e));
    }
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    for _ in 0..200_000 {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        check(f64::from_bits(s));
        // Short decimals, the usual values of a log.
        check((s % 2_000_001) as f64 / 10_000.0 - 100.0);
        // Full-precision values (17 digits) around a log's magnitudes, which
        // the writer takes from zmij without `{}`'s help below 1e8.
        check(4.0 + (s >> 11) as f64 / (1u64 << 53) as f64 * 3.5 - 2.0);
        check(-((s >> 11) as f64) / (1u64 << 53) as f64 * 1e-3);
    }
    // Random mantissas at every binary exponent up to 2^27 (subnormals included).
    for e in 0..1050u64 {
        for _ in 0..200 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            check(f64::from_bits((e << 52) | (s >> 12)));
        }
    }
}

/// The decimal fast path at its edges: m = 2⁵³ and 2⁵³ + 1, 19 and 20 digits,
/// 22 and 23 digits after the point, signed zeros, lone signs and points.
#[test]
fn csv_decimals_at_the_fast_paths_edges() {
    for text in [
        "9007199254740992", "9007199254740993", "-9007199254740993.0", "0.9007199254740993", "1234567890123456789", "12345678901234567890", "0.0000000000000000000001", "0.00000000000000000000001",
        "1.0000000000000000000001", "-0", "-0.0", "+0", "0", ".5", "5.", "-.5", ".", "-", "+", "", "1.2.3", "4.1749", "-0.47079999999999966", "00000000000000000000001.5",
    ] {
        match (csv::decimal(text), text.parse::<f64>()) {
            (Ok(a), Ok(b)) => assert_eq!(a.to_bits(), b.to_bits(), "{text}"),
            (a, b) => assert_eq!(a.is_ok(), b.is_ok(), "{text}"),
        }
    }
}

/// Formulas over predicates with fractional coefficients on both states, whose
/// sums round: `0.3*x - 0.7*y >= 0.1`, and terms that round too:
/// `0.3*x*y - abs(0.7*y - x) >= 0.1`.
fn fractional_formula() -> impl Strategy<Value = String> {
    let affine = (1u32..10, 1u32..10, 0u32..10, any::<bool>()).prop_map(|(a, b, c, minus)| format!("0.{a}*x {} 0.{b}*y >= 0.{c}", if minus { "-" } else { "+" }));
    let term = (1u32..10, 1u32..10, 0u32..10).prop_map(|(a, b, c)| format!("0.{a}*x*y - abs(0.{b}*y - x) >= 0.{c}"));
    super::gen::formula_over(prop_oneof![affine, term].boxed())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// On full-precision samples, where a predicate's sum rounds, the streaming
    /// and the offline monitor give the reference's robustness to the bit: each
    /// adds a predicate's terms in [`stlc::ir::Affine::eval`]'s order.
    #[test]
    fn monitors_round_as_the_reference_does(text in fractional_formula(), x in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 2), 1..64)) {
        let a = analyse(format!("model m {{ state x, y; }}\nspec s = {text};").as_bytes(), &Limits::default(), false);
        let f = &a.program().unwrap().specs[0].formula;
        let mut s = stlc::monitor::stream::Stream::new(f);
        let mut steps = Vec::new();
        for sample in &x {
            s.push(sample, &mut |st| steps.push(st));
        }
        s.flush(&mut |st| steps.push(st));
        let offline = monitor(f, &x);
        for st in &steps {
            prop_assert_eq!(st.robustness.to_bits(), robustness(f, &x, st.step).to_bits(), "{} at k={}", text, st.step);
            prop_assert_eq!(offline.robustness[st.step].to_bits(), robustness(f, &x, st.step).to_bits(), "{} at k={} (offline)", text, st.step);
        }
    }
}

/// `stlc monitor --signal` on a spec of past operators, its values worked out
/// by hand for x = 1, 3, −1, 0, 2, 4: `H[0,2] x >= 0` is the least x of the last
/// three steps that exist, 1, 1, −1, −1, −1, 0; `x <= 5 S[0,3] x >= 2` is the
/// best witness k' of the last four steps, min(x(k') − 2, least 5 − x on
/// [k', k]): −1 at step 0 (x = 1), then 1: step 1's witness (x = 3, and 5 − x
/// ≥ 2 until step 4) while it is in the window, at step 5 step 5's own (x = 4:
/// min(2, 1)). The spec is their minimum.
/// (robustness, verdict) per row of `monitor --signal --format csv`.
fn signal_rows(csv: &str) -> Vec<(f64, String)> {
    csv.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[1].parse().unwrap(), f[2].to_string())
        })
        .collect()
}

/// `rows` are `expected`, step by step.
fn assert_rows(rows: &[(f64, String)], expected: &[(f64, &str)]) {
    assert_eq!(rows.len(), expected.len());
    for (k, ((r, v), (er, ev))) in rows.iter().zip(expected).enumerate() {
        assert_eq!((*r, v.as_str()), (*er, *ev), "step {k}");
    }
}

#[test]
fn past_operators_on_the_command_line() {
    use super::common::{code, scratch, stlc, text};
    let dir = scratch("past");
    std::fs::write(dir.join("p.stl"), "model m { state x; }\nspec s = H[0,2] x >= 0 & (x <= 5 S[0,3] x >= 2);\n").unwrap();
    std::fs::write(dir.join("p.csv"), "x\n1\n3\n-1\n0\n2\n4\n").unwrap();
    let (spec, log) = (dir.join("p.stl"), dir.join("p.csv"));
    let o = stlc(&["monitor", spec.to_str().unwrap(), log.to_str().unwrap(), "--signal", "--format", "csv"]);
    assert_eq!(code(&o), 1, "violated at step 0: {}", text(&o.stderr));
    let rows = signal_rows(&text(&o.stdout));
    let expected = [(-1.0, "violated"), (1.0, "satisfied"), (-1.0, "violated"), (-1.0, "violated"), (-1.0, "violated"), (0.0, "satisfied")];
    assert_rows(&rows, &expected);
}

/// Products, `abs` and a term as a formula, monitored from the command line:
/// robustness max(x·y − 1, 0.5 − |x − 2|) per step, computed by hand.
#[test]
fn terms_on_the_command_line() {
    use super::common::{code, scratch, stlc, text};
    let dir = scratch("terms");
    std::fs::write(dir.join("t.stl"), "model m { state x, y; }\nspec s = x * y - 1 | abs(x - 2) <= 0.5;\n").unwrap();
    std::fs::write(dir.join("t.csv"), "x,y\n1,3\n2,0\n0,0\n-2,-1\n3,0.25\n").unwrap();
    let (spec, log) = (dir.join("t.stl"), dir.join("t.csv"));
    let o = stlc(&["monitor", spec.to_str().unwrap(), log.to_str().unwrap(), "--signal", "--format", "csv"]);
    assert_eq!(code(&o), 0, "satisfied at step 0: {}", text(&o.stderr));
    let rows = signal_rows(&text(&o.stdout));
    let expected = [(2.0, "satisfied"), (0.5, "satisfied"), (-1.0, "violated"), (1.0, "satisfied"), (-0.25, "violated")];
    assert_rows(&rows, &expected);
}
