//! `stlc monitor FILE TRACE [--spec NAME] [--signal] [--tail undecided|truncate] [--format text|csv|json]`

use std::io::Write;

use stlc::diagnostics::{codes, Diagnostic, Source};
use stlc::emit::report;
use stlc::monitor::report::{Session, Verdict};
use stlc::monitor::stream::Step;
use stlc::monitor::{csv, Tail};

use super::args;
use super::context::{Exit, Context, EXIT_FINDINGS, EXIT_OK};
use super::io;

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

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum TraceFormat {
    /// A header row naming the columns, then one row per step.
    Csv,
    /// One JSON object per line, one line per step.
    Jsonl,
}

/// The field each state is read from: `--map` entries, else its own name.
fn fields(states: &[String], map: Option<&str>) -> Result<Vec<String>, Diagnostic> {
    let mut fields = states.to_vec();
    for entry in map.into_iter().flat_map(|m| m.split(',')).map(str::trim).filter(|e| !e.is_empty()) {
        let Some((state, field)) = entry.split_once('=') else {
            return Err(Diagnostic::unlocated(codes::USAGE, format!("--map {entry}: expected STATE=FIELD")).help("e.g. --map x=pose.x,y=pose.y"));
        };
        let (state, field) = (state.trim(), field.trim());
        match states.iter().position(|s| s == state) {
            Some(i) if !field.is_empty() => fields[i] = field.to_string(),
            Some(_) => return Err(Diagnostic::unlocated(codes::USAGE, format!("--map {entry}: the field is empty"))),
            None => return Err(Diagnostic::unlocated(codes::USAGE, format!("--map {entry}: `{state}` is not a state of the model")).help(format!("the states are: {}", states.join(", ")))),
        }
    }
    Ok(fields)
}

#[derive(clap::Args)]
pub struct MonitorArgs {
    pub file: String,
    /// The trace: CSV, or JSON Lines (`.jsonl`, `.ndjson`); `-` reads standard input.
    pub trace: String,
    /// The trace's format (default: from its extension, else CSV).
    #[arg(long, value_enum)]
    pub trace_format: Option<TraceFormat>,
    /// Where each state is in the trace: `--map x=pose_x,y=pose.y` (CSV column
    /// names; dotted paths into JSON Lines objects). Unmapped states are read
    /// from a column or field of their own name.
    #[arg(long, value_name = "STATE=FIELD,…")]
    pub map: Option<String>,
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
    /// Split points κ for modular monitoring, comma-separated, or `auto` (override the file's `split`).
    #[arg(long, allow_hyphen_values = true, value_name = "K0,K1,…")]
    pub kappa: Option<String>,
    /// τ values for modular monitoring (override the file's `split`).
    #[arg(long, allow_hyphen_values = true, value_name = "T,…")]
    pub tau: Option<String>,
}

pub fn run(ctx: &Context, a: &MonitorArgs) -> Exit {
    let loaded = io::load(ctx, &a.file)?;
    let program = &loaded.program;
    let spec = loaded.spec(ctx, a.spec.as_deref())?;
    let states = &program.model_of(spec).states;
    if let Err(d) = stlc::monitor::check_limits(spec, states.len(), &ctx.limits) {
        return Err(loaded.fail(ctx, &[d]));
    }
    // Modular monitoring when the spec has a split (declared or from flags).
    let split = match spec.split.is_some() || a.kappa.is_some() || a.tau.is_some() {
        true => {
            let fragment = args::fragment(ctx, &loaded, spec, "modular monitoring (--kappa)")?;
            let planned = args::split_plan(ctx, &loaded, &fragment, &a.kappa, &a.tau, args::Missing::Refuse)?;
            Some(stlc::lower::complete(&fragment, &planned.plan))
        }
        false => None,
    };
    let tail = match a.tail {
        TailArg::Undecided => Tail::Undecided,
        TailArg::Truncate => Tail::Truncate,
    };
    let trace_name = io::report_path(&a.trace);
    let mut session = Session::new(program, spec, tail, split.as_ref());
    let mut signal: Vec<Option<Step>> = Vec::new();
    let streamed = a.signal && a.format != MonitorFormat::Json;
    let csv_out = a.format == MonitorFormat::Csv;
    let mut out = std::io::BufWriter::new(std::io::stdout());
    // A reader that stops early (`| head`) ends the output, not the run.
    if streamed {
        let _ = writeln!(out, "{}", if csv_out { "k,robustness,verdict" } else { "k robustness verdict" });
    }
    let fields = fields(states, a.map.as_deref()).map_err(|d| ctx.fail(&[d], None))?;
    let jsonl = a.trace_format.map_or_else(|| a.trace.ends_with(".jsonl") || a.trace.ends_with(".ndjson"), |f| f == TraceFormat::Jsonl);
    let read = stream_trace(&a.trace, &fields, jsonl, |x| {
        if let Some(step) = session.push(x) {
            if streamed {
                let _ = report::write_signal_line(&mut out, step.step, Some(&step), csv_out);
            } else if a.signal {
                signal.push(Some(step));
            }
        }
    });
    if let Err(e) = read {
        let _ = out.flush();
        let source = e.excerpt.as_ref().map(|(line, offset, text)| Source { name: &trace_name, text, first_line: line - 1, offset: *offset });
        return Err(ctx.fail(&[e.diagnostic], source.as_ref()));
    }
    let decided = session.tail_steps();
    let r = session.finish();
    if a.signal {
        // Steps the trace end left open: cut windows, or undecided.
        for k in r.samples.saturating_sub(r.length as usize)..r.samples {
            let s = decided.iter().find(|s| s.step == k).copied();
            if streamed {
                let _ = report::write_signal_line(&mut out, k, s.as_ref(), csv_out);
            } else {
                signal.push(s);
            }
        }
    }
    let _ = out.flush();
    let text = match a.format {
        MonitorFormat::Json => report::monitor_json(&r, a.signal.then_some(&signal[..])),
        MonitorFormat::Csv if a.signal => String::new(),
        MonitorFormat::Csv => report::monitor_csv(&r),
        MonitorFormat::Text => report::monitor_text(&r, &trace_name),
    };
    if let Err(d) = io::print(&text) {
        return Err(ctx.fail(&[d], None));
    }
    Ok(match r.verdict {
        Verdict::Satisfied => EXIT_OK,
        _ => EXIT_FINDINGS,
    })
}

/// A trace error, with the line it is on (1-based number, byte offset, text)
/// when there is one: the trace is streamed, not kept, so the report shows that
/// line only.
struct TraceError {
    diagnostic: Diagnostic,
    excerpt: Option<(usize, usize, String)>,
}

/// Read the trace line by line, handing each sample to `sink`: CSV whose header
/// names the `fields`, or (`jsonl`) JSON objects with them.
fn stream_trace(path: &str, fields: &[String], jsonl: bool, mut sink: impl FnMut(&[f64])) -> Result<(), TraceError> {
    use std::io::BufRead;
    let unreadable = |e: std::io::Error| TraceError { diagnostic: Diagnostic::unlocated(codes::IO, format!("cannot read `{path}`: {e}")), excerpt: None };
    let input: Box<dyn BufRead> = if path == "-" {
        Box::new(std::io::BufReader::new(std::io::stdin()))
    } else {
        Box::new(std::io::BufReader::with_capacity(1 << 16, std::fs::File::open(path).map_err(unreadable)?))
    };
    let mut input = input;
    let mut reader: Option<csv::Reader> = None;
    let mut objects = jsonl.then(|| stlc::monitor::jsonl::Reader::new(fields));
    let (mut line_no, mut offset) = (0, 0);
    // One line buffer and one sample buffer for the whole trace.
    let mut line: Vec<u8> = Vec::new();
    let mut sample: Vec<f64> = Vec::new();
    loop {
        line.clear();
        if input.read_until(b'\n', &mut line).map_err(unreadable)? == 0 {
            break;
        }
        if line.last() == Some(&b'\n') {
            line.pop();
        }
        line_no += 1;
        let start = offset;
        offset += line.len() + 1;
        let Ok(text) = std::str::from_utf8(&line) else {
            let d = Diagnostic::new(codes::BAD_TRACE, stlc::span::Span::new(start, start + line.len()), "this line is not UTF-8 text");
            return Err(TraceError { diagnostic: d, excerpt: Some((line_no, start, String::from_utf8_lossy(&line).into_owned())) });
        };
        let text = text.trim_end_matches('\r');
        let at = |d: Diagnostic| TraceError { diagnostic: d, excerpt: Some((line_no, start, text.to_string())) };
        if let Some(r) = &mut objects {
            if r.row_into(text, start, &mut sample).map_err(at)? {
                sink(&sample);
            }
            continue;
        }
        match &mut reader {
            None if text.trim().is_empty() => {}
            None => reader = Some(csv::Reader::new(text, start, fields).map_err(at)?),
            Some(r) => {
                if r.row_into(text, start, &mut sample).map_err(at)? {
                    sink(&sample);
                }
            }
        }
    }
    if let Some(r) = objects {
        return if r.rows() == 0 { Err(TraceError { diagnostic: stlc::monitor::jsonl::no_samples(offset.saturating_sub(1)), excerpt: None }) } else { Ok(()) };
    }
    match reader {
        None => Err(TraceError { diagnostic: csv::empty(), excerpt: None }),
        Some(r) if r.rows() == 0 => Err(TraceError { diagnostic: csv::no_samples(offset.saturating_sub(1)), excerpt: None }),
        Some(_) => Ok(()),
    }
}
