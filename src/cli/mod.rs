//! Command-line parsing and the subcommands. Each subcommand parses its flags,
//! calls the library, prints, and maps the outcome to an exit code; every error
//! goes through [`Context::report`] as a [`Diagnostic`].

mod args;
mod check;
mod compile;
mod context;
mod fmt;
mod inspect;
mod io;
mod lint;
mod lsp;
mod monitor;
mod split;
mod synth;

use clap::{Parser, Subcommand, ValueEnum};
use stlc::check::Limits;
use stlc::diagnostics::{codes, Diagnostic};

use context::{Context, EXIT_OK};

#[derive(Parser)]
#[command(name = "stlc", version, about = "Compiler and toolchain for Signal Temporal Logic specifications")]
pub struct Cli {
    /// When to colour diagnostics.
    #[arg(long, value_enum, default_value_t = Color::Auto, global = true)]
    pub color: Color,
    /// How diagnostics are written to standard error: rendered for people, or one
    /// JSON object per line.
    #[arg(long, value_enum, default_value_t = MessageFormat::Human, global = true)]
    pub message_format: MessageFormat,
    /// Largest time bound and formula length accepted, in steps.
    #[arg(long, default_value_t = Limits::DEFAULT_HORIZON, global = true, value_name = "STEPS")]
    pub max_horizon: u32,
    /// Largest MILP synthesis may build, in constraint entries.
    #[arg(long, default_value_t = Limits::DEFAULT_MILP_ENTRIES, global = true, value_name = "N")]
    pub max_milp_entries: u64,
    /// Largest memory a monitor may hold, in buffered values.
    #[arg(long, default_value_t = Limits::DEFAULT_MONITOR_VALUES, global = true, value_name = "N")]
    pub max_monitor_values: u64,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum Color {
    Auto,
    Always,
    Never,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum MessageFormat {
    Human,
    Json,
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
        #[arg(long, value_enum, default_value_t = lint::LintFormat::Human)]
        format: lint::LintFormat,
        /// `--deny warnings`: warnings count as findings (exit 1).
        #[arg(long, value_name = "warnings")]
        deny: Option<Deny>,
    },
    /// Rewrite `.stl` files in the canonical layout, comments kept (`--check`: diff, exit 1).
    Fmt(fmt::FmtArgs),
    /// A language server over standard input and output, for editors.
    Lsp,
    /// Split a spec in time: syntactic separation or the complete split.
    Split(split::SplitArgs),
    /// Synthesise a trajectory: modular (default), the literal Algorithm 1, or monolithic.
    Synth(synth::SynthArgs),
    /// Monitor a recorded trace: robustness and verdict, per conjunct and per segment.
    Monitor(monitor::MonitorArgs),
    /// List what a ROS 2 bag (MCAP) holds: topics, types, counts, rates, time
    /// spans and every numeric field path, for `monitor --map`.
    Inspect(inspect::InspectArgs),
    /// Build every artifact of every spec (split, MILPs, monitors, manifest) into
    /// build/<file stem>/, or one artifact with --emit.
    Compile(compile::CompileArgs),
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum Deny {
    Warnings,
}

/// `--message-format json` as written on the command line, for errors that
/// happen before the flags are parsed.
fn json_requested(args: &[String]) -> bool {
    args.windows(2).any(|w| w[0] == "--message-format" && w[1] == "json") || args.iter().any(|a| a == "--message-format=json")
}

pub fn run() -> u8 {
    let args: Vec<String> = std::env::args_os().map(|a| a.to_string_lossy().into_owned()).collect();
    let cli = match Cli::try_parse_from(&args) {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return EXIT_OK;
        }
        Err(e) => {
            let ctx = Context { limits: Limits::default(), color: false, json: json_requested(&args) };
            return ctx.fail(&[usage_error(&e)], None);
        }
    };
    let limits = Limits { max_horizon: cli.max_horizon, max_milp_entries: cli.max_milp_entries, max_monitor_values: cli.max_monitor_values, ..Default::default() };
    let color = match cli.color {
        Color::Always => true,
        Color::Never => false,
        Color::Auto => std::io::IsTerminal::is_terminal(&std::io::stderr()) && std::env::var_os("NO_COLOR").is_none(),
    };
    let ctx = Context { limits, color, json: cli.message_format == MessageFormat::Json };
    match cli.command {
        Command::Check { files } => check::run(&ctx, &files),
        Command::Lint { files, format, deny } => lint::run(&ctx, &files, format, deny.is_some()),
        Command::Fmt(args) => context::exit(fmt::run(&ctx, &args)),
        Command::Lsp => context::exit(lsp::run(&ctx)),
        Command::Split(args) => context::exit(split::run(&ctx, &args)),
        Command::Synth(args) => context::exit(synth::run(&ctx, &args)),
        Command::Compile(args) => context::exit(compile::run(&ctx, &args)),
        Command::Monitor(args) => context::exit(monitor::run(&ctx, &args)),
        Command::Inspect(args) => context::exit(inspect::run(&ctx, &args)),
    }
}

/// Report an internal error (E0604) where no context is left: after a panic, or
/// when the worker thread cannot start. The exit code is 2.
pub fn internal_error(message: &str) -> u8 {
    let args: Vec<String> = std::env::args().collect();
    let ctx = Context { limits: Limits::default(), color: false, json: json_requested(&args) };
    ctx.fail(&[Diagnostic::unlocated(codes::INTERNAL, message)], None)
}

/// A clap error as a diagnostic: its first line as the message, the rest
/// (usage line, tips) as the help.
fn usage_error(e: &clap::Error) -> Diagnostic {
    let text = e.render().to_string();
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let message = lines.next().unwrap_or("invalid command line").trim_start_matches("error: ").to_string();
    let rest: Vec<&str> = lines.map(str::trim).filter(|l| !l.starts_with("For more information")).collect();
    let d = Diagnostic::unlocated(codes::USAGE, message);
    if rest.is_empty() {
        d.help("run `stlc --help`")
    } else {
        d.help(format!("{}; run `stlc --help` for more", rest.join("; ")))
    }
}

