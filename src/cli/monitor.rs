//! `stlc monitor FILE TRACE [--spec NAME] [--signal] [--tail undecided|truncate] [--format text|csv|json]`

use std::fmt::Write as _;

use stlc::diagnostics::render;
use stlc::monitor::report::{report, Verdict};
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
    let trace_bytes = match io::read_data(&args.trace) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_ERROR;
        }
    };
    let trace_name = io::report_path(&args.trace);
    let Ok(trace_text) = std::str::from_utf8(&trace_bytes) else {
        eprintln!("error: [E0501] {trace_name} is not UTF-8 text");
        return EXIT_ERROR;
    };
    let trace = match csv::parse(trace_text, &program.model_of(spec).states) {
        Ok(t) => t,
        Err(d) => {
            eprint!("{}", render(&[d], &trace_name, trace_text, ctx.color));
            return EXIT_ERROR;
        }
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
    let r = report(program, spec, &trace.samples, tail, split.as_ref());
    let steps = 0..r.samples;
    let mut out = String::new();
    match args.format {
        MonitorFormat::Json => {
            let mut v = serde_json::to_value(&r).unwrap_or_default();
            if args.signal {
                let signal: Vec<serde_json::Value> = steps
                    .map(|k| serde_json::json!({"k": k, "robustness": r.signal.at(k, tail).map(|x| x.clamp(f64::MIN, f64::MAX)), "verdict": if r.signal.at(k, tail).is_none() { "undecided" } else if r.signal.verdict[k] { "satisfied" } else { "violated" }}))
                    .collect();
                v["signal"] = serde_json::Value::Array(signal);
            }
            out = serde_json::to_string_pretty(&v).unwrap_or_default() + "\n";
        }
        MonitorFormat::Csv => {
            out.push_str("k,robustness,verdict\n");
            let ks: Vec<usize> = if args.signal { steps.collect() } else { vec![0] };
            for k in ks {
                let v = r.signal.at(k, tail);
                let verdict = if v.is_none() { "undecided" } else if r.signal.verdict[k] { "satisfied" } else { "violated" };
                let _ = writeln!(out, "{k},{},{verdict}", v.map_or(String::new(), |x| num(Some(x))));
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
            if args.signal {
                let _ = writeln!(out, "  k  robustness  verdict");
                for k in steps {
                    let v = r.signal.at(k, tail);
                    let verdict = if v.is_none() { "undecided" } else if r.signal.verdict[k] { "satisfied" } else { "violated" };
                    let _ = writeln!(out, "  {k} {} {verdict}", num(v));
                }
            }
        }
    }
    let code = io::write_output(None, &out);
    code.max(match r.verdict {
        Verdict::Satisfied => EXIT_OK,
        _ => EXIT_FINDINGS,
    })
}
