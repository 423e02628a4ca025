//! Any bytes as a CSV trace of a two-state model: samples or an E0501 with a span
//! inside the text, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let states = vec!["x".to_string(), "y".to_string()];
    match stlc::monitor::csv::parse(text, &states) {
        Ok(trace) => assert!(trace.samples.iter().all(|s| s.len() == 2 && s.iter().all(|v| v.is_finite()))),
        Err(d) => {
            assert_eq!(d.code, stlc::diagnostics::codes::BAD_TRACE);
            assert!(d.span().is_none_or(|s| s.end <= text.len()), "{d:?}");
        }
    }
});
