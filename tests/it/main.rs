//! The integration tests: one crate (one link) for every layer.
//!
//! - `golden`: every `.stl` under `tests/data/ok` checks clean and matches its
//!   `.out`; every one under `tests/data/err` gives the diagnostic its name starts
//!   with and matches its `.err`. Add a case by dropping a file in; run with
//!   `UPDATE_GOLDEN=1` to write the expected output, then read it before committing.
//! - `cli`: the binary's formats and exit codes.
//! - `props`: property tests on generated formulas.

mod autosplit;
mod bags;
mod cli;
mod codegen;
mod common;
mod compile;
mod gen;
mod fleet;
mod fmt;
mod golden;
mod hardening;
mod lp_files;
mod logs;
mod lsp;
mod monitor;
mod pictures;
mod presolve;
mod props;
mod rtamt;
mod semantics;
mod split;
mod synth;
mod traces;
mod warm_start;
