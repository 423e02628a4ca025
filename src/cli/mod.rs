//! Command-line parsing and the subcommands.

mod check;
mod io;
mod lint;
mod monitor;
mod split;
mod synth;

use clap::{Parser, Subcommand, ValueEnum};

pub const EXIT_OK: u8 = 0;
pub const EXIT_FINDINGS: u8 = 1;
pub const EXIT_ERROR: u8 = 2;

#[derive(Parser)]
#[command(name = "stlc", version, about = "Compiler and toolchain for Signal Temporal Logic specifications")]
pub struct Cli {
    /// When to colour diagnostics.
    #[arg(long, value_enum, default_value_t = Color::Auto, global = true)]
    pub color: Color,
    /// Largest time bound and formula length accepted, in steps.
    #[arg(long, default_value_t = 100_000, global = true, value_name = "STEPS")]
    pub max_horizon: u32,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum Color {
    Auto,
    Always,
    Never,
}

#[derive(Subcommand)]
pub enum Command {
    /// Parse and check specifications; print a summary of each spec.
    Check {
        /// `.stl` files (`-` reads standard input).
        #[arg(required = true)]
        files: Vec<String>,
    },
    /// Check errors plus warnings for CI, in several output formats.
    Lint {
        #[arg(required = true)]
        files: Vec<String>,
        #[arg(long, value_enum, default_value_t = LintFormat::Human)]
        format: LintFormat,
        /// `--deny warnings`: warnings count as findings (exit 1).
        #[arg(long, value_name = "warnings")]
        deny: Option<Deny>,
    },
    /// Split a spec in time: syntactic separation or the complete split.
    Split(split::SplitArgs),
    /// Synthesise a trajectory: modular (default), the literal Algorithm 1, or monolithic.
    Synth(synth::SynthArgs),
    /// Monitor a recorded trace: robustness and verdict, per conjunct and per segment.
    Monitor(monitor::MonitorArgs),
    /// Write the MILP of a spec (or of one segment) as CPLEX LP or MPS.
    Compile(synth::CompileArgs),
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum LintFormat {
    Human,
    Json,
    Github,
    Sarif,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum Deny {
    Warnings,
}

pub fn run() -> u8 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { EXIT_ERROR } else { EXIT_OK };
        }
    };
    let limits = stlc::check::Limits { max_horizon: cli.max_horizon, ..Default::default() };
    let color = match cli.color {
        Color::Always => true,
        Color::Never => false,
        Color::Auto => std::io::IsTerminal::is_terminal(&std::io::stderr()) && std::env::var_os("NO_COLOR").is_none(),
    };
    let ctx = Context { limits, color };
    match cli.command {
        Command::Check { files } => check::run(&ctx, &files),
        Command::Lint { files, format, deny } => lint::run(&ctx, &files, format, deny.is_some()),
        Command::Split(args) => split::run(&ctx, &args),
        Command::Synth(args) => synth::run_synth(&ctx, &args),
        Command::Compile(args) => synth::run_compile(&ctx, &args),
        Command::Monitor(args) => monitor::run(&ctx, &args),
    }
}

pub struct Context {
    pub limits: stlc::check::Limits,
    pub color: bool,
}
