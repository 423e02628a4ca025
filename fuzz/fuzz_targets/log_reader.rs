//! Any bytes as a Parquet log and as an Arrow IPC log of a two-state model with a
//! time column, through the zero-order hold: rows or an E0501/E0502, never a panic.
#![no_main]

use std::ops::ControlFlow;

use libfuzzer_sys::fuzz_target;
use stlc::diagnostics::codes;
use stlc::logs::columnar::{read_arrow, read_parquet};
use stlc::logs::{Fields, Stream, TraceError};
use stlc::monitor::align::{Aligner, Grid, Method};

fn check(result: Result<stlc::logs::Read, TraceError>) {
    if let Err(e) = result {
        assert!([codes::BAD_TRACE, codes::BAD_TIME].contains(&e.diagnostic.code), "{:?}", e.diagnostic);
    }
}

/// The parquet crate's panics on malformed files are caught and become the
/// file's E0501 (`columnar::guarded`); any other panic is a crash, as
/// libFuzzer's own hook makes it.
fn quiet_for_guarded_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let crash = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !stlc::logs::columnar::inside_guarded_call() {
                crash(info);
            }
        }));
    });
}

fuzz_target!(|data: &[u8]| {
    quiet_for_guarded_panics();
    // The example fleet's layout (its logs seed the corpus).
    let fields = Fields { states: vec!["pose.x".into(), "pose.y".into()], time: Some("time".into()) };
    let grid = Grid::new(0.1, Method::Hold, 10.0).unwrap();
    for parquet in [true, false] {
        let mut aligner = Aligner::new(grid, 2, &Stream::rows(2));
        let mut failed = None;
        let mut sink = |row: stlc::logs::Sample<'_>| {
            assert!(row.values.len() == 2 && row.values.iter().all(|v| v.is_finite()));
            match aligner.push(row, &mut |_, _, x| assert!(x.iter().all(|v| v.is_finite()))) {
                Ok(flow) => flow,
                Err(e) => {
                    failed = Some(e);
                    ControlFlow::Break(())
                }
            }
        };
        let result = if parquet { read_parquet(bytes::Bytes::copy_from_slice(data), &fields, &mut sink) } else { read_arrow(std::io::Cursor::new(data), &fields, &mut sink) };
        check(result);
        if let Some(e) = failed {
            check(Err(e));
        }
    }
});
