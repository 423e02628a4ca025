//! stlc: a compiler and toolchain for Signal Temporal Logic specifications.
//!
//! The modules read as the pipeline: [`syntax`] (text → AST) → [`check`] (names,
//! models, intervals, fragment) → [`ir`] (the formula IR every later stage shares).
//! The library does no I/O; the `stlc` binary is a thin shell over it.
#![warn(missing_docs)]

pub mod span;
pub mod diagnostics;
pub mod driver;
pub mod emit;
pub mod ide;
pub mod syntax;
pub mod check;
pub mod ir;
pub mod lint;
pub mod lower;
pub mod milp;
pub mod logs;
pub mod monitor;
pub mod semantics;
pub mod synth;
