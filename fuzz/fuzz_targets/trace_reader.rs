//! Any bytes as a CSV and as a JSON Lines log of a two-state model, read the
//! way `stlc monitor` reads them (in chunks, not necessarily UTF-8): rows, or
//! an E0501 whose diagnostic renders (text and JSON, with the excerpt the CLI
//! shows), never a panic.
#![no_main]

use std::ops::ControlFlow;

use libfuzzer_sys::fuzz_target;
use stlc::diagnostics::{codes, json_lines, render};
use stlc::logs::text::read_text;
use stlc::logs::Fields;

fuzz_target!(|data: &[u8]| {
    for (jsonl, time) in [(false, None), (false, Some("t")), (true, Some("t"))] {
        let fields = Fields { states: vec!["x".into(), "y".into()], time: time.map(String::from) };
        let mut sink = |row: stlc::logs::Sample<'_>| {
            assert!(row.values.len() == 2 && row.values.iter().all(|v| v.is_finite()));
            ControlFlow::Continue(())
        };
        if let Err(e) = read_text(data, jsonl, &fields, &mut sink) {
            assert!([codes::BAD_TRACE, codes::BAD_TIME, codes::IO].contains(&e.diagnostic.code), "{:?}", e.diagnostic);
            let source = e.source("log.csv");
            if let (Some(s), Some(span)) = (&source, e.diagnostic.span()) {
                assert!(span.start >= s.offset && span.end <= s.offset + s.text.len() + 1, "{:?} outside the excerpt {s:?}", e.diagnostic);
            }
            let diags = std::slice::from_ref(&e.diagnostic);
            assert!(render(diags, source.as_ref(), false).contains("E05"));
            assert!(render(diags, source.as_ref(), true).contains("E05"));
            assert!(json_lines(diags, source.as_ref()).starts_with('{'));
        }
    }
});
