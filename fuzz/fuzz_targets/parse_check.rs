//! Any bytes through the front end (decode, lex, parse, check, lint): a result or
//! diagnostics, never a panic; and a file that checks prints back to text that
//! checks to the same programme.
#![no_main]

use libfuzzer_sys::fuzz_target;
use stlc::check::Limits;

fuzz_target!(|data: &[u8]| {
    let limits = Limits { max_horizon: 2_000, max_nodes: 20_000, ..Limits::default() };
    let a = stlc::driver::analyse(data, &limits, true);
    for d in &a.diagnostics {
        assert!(d.span().is_none_or(|s| s.start <= s.end && s.end <= a.source.len()), "span outside the source: {d:?}");
    }
    if let (Some(file), false) = (&a.file, a.has_errors()) {
        let printed = stlc::syntax::printer::file(file);
        let b = stlc::driver::analyse(printed.as_bytes(), &limits, false);
        assert!(!b.has_errors(), "printed text does not check:\n{printed}\n{:?}", b.diagnostics);
        let (p, q) = (a.program().unwrap(), b.program().unwrap());
        assert_eq!(p.specs.len(), q.specs.len());
        for (s, t) in p.specs.iter().zip(&q.specs) {
            assert_eq!(stlc::ir::print::body(&s.formula, &p.model_of(s).states), stlc::ir::print::body(&t.formula, &q.model_of(t).states));
        }
    }
});
