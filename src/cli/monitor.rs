//! `stlc monitor FILE TRACE [--spec NAME] [--signal] [--tail undecided|truncate] [--format text|csv|json]`

use std::fmt::Write as _;


use stlc::monitor::report::{Session, Verdict};
use stlc::monitor::stream::Step;
use stlc::monitor::{csv, Tail};

use super::split::plan_for;
use super::{io, Context, EXIT_ERROR, EXIT_FINDINGS, EXIT_OK};

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum TailArg {
    Undecided,
    Truncate,
}

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum MonitorFormat {
    Text,
    Csv,
    Json,
}

#[derive(clap::Args)]
pub struct MonitorArgs {
    pub file: String,
    /// CSV trace (`-` reads standard input).
    pub trace: String,
    #[arg(long)]
    pub spec: Option<String>,
    /// Print the robustness and verdict at every step.
    #[arg(long)]
    pub signal: bool,
    /// Steps whose windows reach past the trace end: undecided, or cut windows.
    #[arg(long, value_enum, default_value_t = TailArg::Undecided)]
    pub tail: TailArg,
    #[arg(long, value_enum, default_value_t = MonitorFormat::Text)]
    pub format: MonitorFormat,
    /// Split points κ for modular monitoring (override the file's `split`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub kappa: Option<Vec<f64>>,
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub tau: Option<Vec<f64>>,
}

fn num(v: Option<f64>) -> String {
    match v {
        None => "undecided".into(),
        Some(r) if r >= f64::MAX => "+inf".into(),
        Some(r) if r <= f64::MIN => "-inf".into(),
        Some(r) => format!("{r}"),
    }
}

fn word(v: Verdict) -> &'static str {
    match v {
        Verdict::Satisfied => "satisfied",
        Verdict::Violated => "violated",
        Verdict::Undecided => "undecided",
    }
}

pub fn run(ctx: &Context, args: &MonitorArgs) -> u8 {
    let loaded = match io::load(ctx, &args.file) {
        Ok(l) => l,
        Err(c) => return c,
    };
    let (program, file) = (loaded.program(), loaded.file());
    let spec = match loaded.spec(args.spec.as_deref()) {
        Ok(s) => s,
        Err(c) => return c,
    };
    // Modular monitoring when the spec has a split (declared or from flags).
    let split = if spec.in_fragment() && (spec.split.is_some() || args.kappa.is_some()) {
        match plan_for(ctx, file, spec, &args.kappa, &args.tau) {
            Ok(plan) => stlc::lower::lower(spec, &plan, stlc::lower::Form::Complete).ok(),
            Err((diags, code)) => {
                loaded.report(&diags, ctx.color);
                return code;
            }
        }
    } else {
        None
    };
    let tail = match args.tail {
        TailArg::Undecided => Tail::Undecided,
        TailArg::Truncate => Tail::Truncate,
    };
    let trace_name = io::report_path(&args.trace);
    let mut session = Session::new(program, spec, tail, split.as_ref());
    let mut signal: Vec<Step> = Vec::new();
    let streamed = args.signal && args.format != MonitorFormat::Json;
    let mut printer = SignalPrinter::new(args.format, streamed);
    let read = stream_trace(&args.trace, &program.model_of(spec).states, |x| {
        if let Some(step) = session.push(x) {
            if streamed {
                printer.step(&step, true);
            } else if args.signal {
                signal.push(step);
            }
        }
    });
    if let Err(e) = read {
        printer.flush();
        eprint!("{}", e.render(&trace_name));
        return EXIT_ERROR;
    }
    let decided = session.tail_steps();
    let r = session.finish();
    if args.signal {
        // Steps the trace end left open: cut windows, or undecided.
        let first_open = r.samples.saturating_sub(r.length as usize);
        let open: Vec<Option<Step>> = (first_open..r.samples).map(|k| decided.iter().find(|s| s.step == k).copied()).collect();
        if streamed {
            for (k, s) in (first_open..).zip(&open) {
                match s {
                    Some(s) => printer.step(s, true),
                    None => printer.undecided(k),
                }
            }
        } else {
            signal.extend(open.into_iter().flatten());
        }
    }
    printer.flush();
    let steps = 0..r.samples;
    let mut out = String::new();
    match args.format {
        MonitorFormat::Json => {
            let mut v = serde_json::to_value(&r).unwrap_or_default();
            if args.signal {
                let values: Vec<serde_json::Value> = steps
                    .map(|k| match signal.get(k) {
                        Some(s) => serde_json::json!({"k": k, "robustness": s.robustness.clamp(f64::MIN, f64::MAX), "verdict": if s.satisfied { "satisfied" } else { "violated" }}),
                        None => serde_json::json!({"k": k, "robustness": null, "verdict": "undecided"}),
                    })
                    .collect();
                v["signal"] = serde_json::Value::Array(values);
            }
            out = serde_json::to_string_pretty(&v).unwrap_or_default() + "\n";
        }
        MonitorFormat::Csv => {
            if !args.signal {
                let _ = writeln!(out, "k,robustness,verdict\n0,{},{}", r.robustness.map_or(String::new(), |x| num(Some(x))), word(r.verdict));
            }
        }
        MonitorFormat::Text => {
            let _ = writeln!(out, "spec {} on {trace_name}: {} samples, L = {}", r.spec, r.samples, r.length);
            let _ = writeln!(out, "  at step 0: {} (robustness {})", word(r.verdict), num(r.robustness));
            if r.verdict == Verdict::Undecided {
                let _ = writeln!(out, "  the trace needs {} samples to decide step 0 (--tail truncate cuts the windows instead)", r.length + 1);
            }
            let width = r.conjuncts.iter().map(|c| c.formula.chars().count()).max().unwrap_or(0);
            for c in &r.conjuncts {
                let _ = write!(out, "    {:<9} {:<width$}  {:<9} robustness {}", c.class, c.formula, word(c.verdict), num(c.robustness));
                if let Some(t) = c.first_violation {
                    let _ = write!(out, "; first fails at step {t}");
                }
                out.push('\n');
            }
            if !r.segments.is_empty() {
                let _ = writeln!(out, "  complete split (Theorem 2: every segment and one target piece ⇒ the spec):");
                for s in &r.segments {
                    let t: Vec<&str> = s.targets.iter().map(|v| word(*v)).collect();
                    let _ = writeln!(out, "    segment {} [{}, {}]: {}{}", s.index, s.start, s.end, word(s.verdict), if t.is_empty() { String::new() } else { format!("; target piece {}", t.join(", ")) });
                }
                let _ = writeln!(
                    out,
                    "  split: {}",
                    match r.split_verdict {
                        Some(Verdict::Satisfied) => "holds, so the spec holds",
                        Some(Verdict::Violated) => "fails (the split is conservative: the spec itself may still hold)",
                        _ => "undecided",
                    }
                );
            }
            let _ = steps;
        }
    }
    let code = io::write_output(None, &out);
    code.max(match r.verdict {
        Verdict::Satisfied => EXIT_OK,
        _ => EXIT_FINDINGS,
    })
}

/// Prints the signal as it streams (text and CSV), buffered.
struct SignalPrinter {
    out: std::io::BufWriter<std::io::Stdout>,
    format: MonitorFormat,
}

impl SignalPrinter {
    fn new(format: MonitorFormat, active: bool) -> Self {
        let mut p = SignalPrinter { out: std::io::BufWriter::new(std::io::stdout()), format };
        if active {
            p.line(match format {
                MonitorFormat::Csv => "k,robustness,verdict".to_string(),
                _ => "k robustness verdict".to_string(),
            });
        }
        p
    }

    fn line(&mut self, text: String) {
        use std::io::Write;
        // A reader that stops early (`| head`) ends the output, not the run.
        let _ = writeln!(self.out, "{text}");
    }

    fn step(&mut self, s: &Step, _decided: bool) {
        let verdict = if s.satisfied { "satisfied" } else { "violated" };
        let sep = if self.format == MonitorFormat::Csv { "," } else { " " };
        self.line(format!("{}{sep}{}{sep}{verdict}", s.step, num(Some(s.robustness))));
    }

    fn undecided(&mut self, k: usize) {
        let sep = if self.format == MonitorFormat::Csv { "," } else { " " };
        self.line(format!("{k}{sep}{}{sep}undecided", if self.format == MonitorFormat::Csv { "" } else { "undecided" }));
    }

    fn flush(&mut self) {
        use std::io::Write;
        let _ = self.out.flush();
    }
}

/// A trace error at a line and column (the trace is not kept, so the report shows
/// the offending line only).
struct TraceError {
    diagnostic: stlc::diagnostics::Diagnostic,
    line: usize,
    column: usize,
    text: String,
}

impl TraceError {
    fn render(&self, name: &str) -> String {
        let d = &self.diagnostic;
        let width = d.primary.span.end.saturating_sub(d.primary.span.start).max(1);
        let mut s = format!("[{}] Error: {}\n  --> {name}:{}:{}\n", d.code.0, d.message, self.line, self.column);
        if !self.text.is_empty() {
            s.push_str(&format!("   |\n{:>3}| {}\n   | {}{} {}\n", self.line, self.text, " ".repeat(self.column - 1), "^".repeat(width.min(self.text.len().max(1))), d.primary.message));
        }
        if let Some(h) = &d.help {
            s.push_str(&format!("   = help: {h}\n"));
        }
        s
    }
}

/// Read the trace line by line, handing each sample to `sink`.
fn stream_trace(path: &str, states: &[String], mut sink: impl FnMut(&[f64])) -> Result<(), TraceError> {
    use std::io::BufRead;
    let input: Box<dyn BufRead> = if path == "-" {
        Box::new(std::io::BufReader::new(std::io::stdin()))
    } else {
        match std::fs::File::open(path) {
            Ok(f) => Box::new(std::io::BufReader::with_capacity(1 << 16, f)),
            Err(e) => {
                return Err(TraceError {
                    diagnostic: stlc::diagnostics::Diagnostic::new(stlc::diagnostics::codes::BAD_TRACE, Default::default(), format!("cannot read `{path}`: {e}")),
                    line: 1,
                    column: 1,
                    text: String::new(),
                })
            }
        }
    };
    let at = |d: stlc::diagnostics::Diagnostic, line_no: usize, text: &str| {
        let start = d.primary.span.start.min(text.len());
        let column = text.get(..start).map_or(1, |p| p.chars().count() + 1);
        TraceError { diagnostic: d, line: line_no, column, text: text.to_string() }
    };
    let mut reader: Option<csv::Reader> = None;
    let mut line_no = 0;
    for line in input.split(b'\n') {
        line_no += 1;
        let line = line.map_err(|e| at(stlc::diagnostics::Diagnostic::new(stlc::diagnostics::codes::BAD_TRACE, Default::default(), format!("cannot read `{path}`: {e}")), line_no, ""))?;
        let Ok(text) = std::str::from_utf8(&line) else {
            return Err(at(stlc::diagnostics::Diagnostic::new(stlc::diagnostics::codes::BAD_TRACE, Default::default(), "this line is not UTF-8 text"), line_no, ""));
        };
        let text = text.trim_end_matches('\r');
        match &mut reader {
            None if text.trim().is_empty() => {}
            None => reader = Some(csv::Reader::new(text, 0, states).map_err(|d| at(d, line_no, text))?),
            Some(r) => {
                if let Some(x) = r.row(text, 0).map_err(|d| at(d, line_no, text))? {
                    sink(&x);
                }
            }
        }
    }
    match reader {
        None => Err(at(csv::empty(), 1, "")),
        Some(r) if r.rows() == 0 => Err(at(csv::no_samples(0), line_no, "")),
        Some(_) => Ok(()),
    }
}
