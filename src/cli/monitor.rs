//! `stlc monitor FILE LOG… [--spec NAME] [--time COL --dt S] [--signal] [--format text|csv|json]`:
//! one log gives the full report; many logs (or a directory, a glob) give the
//! fleet report, monitored in parallel.

use std::io::Write;

use stlc::diagnostics::{codes, Diagnostic};
use stlc::emit::fleet as fleet_report;
use stlc::emit::report::{self, SignalLayout};
use stlc::logs::{FileAccess, Format, ReadOptions};
use stlc::monitor::align::Method;
use stlc::monitor::fleet::{self, FleetReport, LogResult};
use stlc::monitor::job::{Job, Names, Options};
use stlc::monitor::log::{Monitored, Steps};
use stlc::monitor::report::Verdict;
use stlc::monitor::stream::Step;
use stlc::monitor::Tail;

use super::args;
use super::context::{Context, Exit, EXIT_FINDINGS, EXIT_OK};
use super::io::{self, Disk};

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
    /// A header row naming the columns, then one row per sample.
    Csv,
    /// One JSON object per line.
    Jsonl,
    /// Apache Parquet.
    Parquet,
    /// Arrow IPC, file or stream format.
    Arrow,
    /// MCAP (ROS 2 bags, Foxglove recordings).
    Mcap,
    /// rosbag2's SQLite storage.
    Db3,
}

impl TraceFormat {
    fn format(self) -> Format {
        match self {
            TraceFormat::Csv => Format::Csv,
            TraceFormat::Jsonl => Format::Jsonl,
            TraceFormat::Parquet => Format::Parquet,
            TraceFormat::Arrow => Format::Arrow,
            TraceFormat::Mcap | TraceFormat::Db3 => Format::Bag,
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum ResampleArg {
    /// The last sample at or before each step (zero-order hold).
    Hold,
    /// Linear interpolation between the samples around each step.
    Linear,
}

#[derive(clap::Args)]
pub struct MonitorArgs {
    pub file: String,
    /// The logs: CSV, JSON Lines (`.jsonl`, `.ndjson`), Parquet (`.parquet`) or
    /// Arrow IPC (`.arrow`, `.arrows`, `.ipc`) files, directories (searched
    /// recursively for those extensions) and globs; `-` reads CSV or JSON Lines
    /// from standard input. More than one log gives the fleet report.
    #[arg(required = true, value_name = "LOG")]
    pub logs: Vec<String>,
    /// The logs' format (default: from each file's extension, else CSV).
    #[arg(long, value_enum)]
    pub trace_format: Option<TraceFormat>,
    /// Where each state is in the log: `--map x=pose_x,y=pose.y` (column names;
    /// dotted paths into JSON objects and Parquet/Arrow structs). Unmapped
    /// states are read from a column or field of their own name.
    #[arg(long, value_name = "STATE=FIELD,…")]
    pub map: Option<String>,
    /// The time column (seconds, or a Parquet/Arrow timestamp): its samples are
    /// put on the grid t_k = t_0 + k·dt. Without it, row k is step k.
    #[arg(long, value_name = "COLUMN")]
    pub time: Option<String>,
    /// A bag's message times: the recorder's log time, or each message's
    /// `header.stamp`.
    #[arg(long, value_enum, default_value_t = super::args::TimeSourceArg::Log)]
    pub time_source: super::args::TimeSourceArg,
    #[command(flatten)]
    pub definitions: super::args::DefinitionArgs,
    /// The spec's step in seconds, for --time (default: the model's `step`).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// How samples between grid points give a step's value.
    #[arg(long, value_enum, default_value_t = ResampleArg::Hold)]
    pub resample: ResampleArg,
    /// The longest interval between two samples bridged, in steps; a longer gap
    /// ends the monitored part of the log and is reported.
    #[arg(long, default_value_t = 10.0, value_name = "STEPS", allow_hyphen_values = true)]
    pub max_gap: f64,
    /// Logs monitored at once (default: the number of cores).
    #[arg(long, short = 'j', value_name = "N")]
    pub jobs: Option<usize>,
    /// The fleet report even for a single log.
    #[arg(long)]
    pub fleet: bool,
    #[arg(long)]
    pub spec: Option<String>,
    /// Print the robustness and verdict at every step (one log only).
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
    let usage = |d: Diagnostic| ctx.fail(&[d], None);
    let options = Options {
        map: a.map.clone(),
        time: a.time.clone(),
        dt: a.dt,
        method: if a.resample == ResampleArg::Linear { Method::Linear } else { Method::Hold },
        max_gap: a.max_gap,
        tail: match a.tail {
            TailArg::Undecided => Tail::Undecided,
            TailArg::Truncate => Tail::Truncate,
        },
        format: a.trace_format.map(TraceFormat::format),
        read: ReadOptions { time_source: a.time_source.into(), definitions: a.definitions.definitions().map_err(usage)? },
    };
    // A bag's messages carry their times: a bag is on the grid without --time.
    // (A directory or glob may hold bags: its logs say for themselves.)
    let bags = options.format == Some(Format::Bag) || a.logs.iter().any(|l| Format::detect(None, l, &Disk) == Format::Bag || Disk.is_dir(l) || is_glob(l));
    let mut job = Job::new(program, spec, split.as_ref(), &options, Names::FLAGS, bags).map_err(usage)?;
    // One file (even a missing one: its error is the report) gets the full
    // report; a directory or a glob is a fleet even when it holds one log.
    let single = a.logs.len() == 1 && !a.fleet && stlc::logs::open::is_one_log(&a.logs[0], &Disk) && !is_glob(&a.logs[0]);
    job.read_ahead = single && std::thread::available_parallelism().is_ok_and(|n| n.get() > 1);
    if single {
        return one_log(ctx, a, &job, &a.logs[0]);
    }
    if a.signal {
        return Err(usage(Diagnostic::unlocated(codes::USAGE, "--signal prints one log's signal: give one log, not a fleet")));
    }
    let logs = expand(&a.logs).map_err(usage)?;
    let jobs = a.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err(usage(Diagnostic::unlocated(codes::USAGE, "--jobs 0: at least one job runs")));
    }
    let bar = indicatif::ProgressBar::with_draw_target(Some(logs.len() as u64), indicatif::ProgressDrawTarget::stderr());
    bar.set_style(indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} logs, {elapsed} (eta {eta})").unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()));
    let results = fleet::parallel_map(
        jobs,
        logs.len(),
        |i| {
            let name = io::report_path(&logs[i]);
            match job.run(&logs[i], &Disk, &mut |_, _| {}) {
                Ok(m) => LogResult::monitored(name, &m.report),
                Err(e) => LogResult::unreadable(name, &e.diagnostic),
            }
        },
        || bar.inc(1),
    );
    bar.finish_and_clear();
    let f = FleetReport::new(&spec.name, results);
    let text = match a.format {
        MonitorFormat::Text => fleet_report::fleet_text(&f),
        MonitorFormat::Csv => fleet_report::fleet_csv(&f),
        MonitorFormat::Json => fleet_report::fleet_json(&f),
    };
    io::print(&text).map_err(usage)?;
    Ok(match f.summary {
        s if s.unreadable > 0 => super::context::EXIT_ERROR,
        s if s.satisfied == s.logs => EXIT_OK,
        _ => EXIT_FINDINGS,
    })
}

/// A log argument that is a pattern for stlc to expand: one with glob
/// characters that names no file (a shell that found no match passes it on).
fn is_glob(arg: &str) -> bool {
    arg.contains(['*', '?', '[']) && !std::path::Path::new(arg).exists()
}

/// The logs the arguments name: files as given, directories searched
/// recursively for log extensions, globs expanded; sorted within each argument.
fn expand(args: &[String]) -> Result<Vec<String>, Diagnostic> {
    let mut logs = Vec::new();
    for arg in args {
        let path = std::path::Path::new(arg);
        if path.is_dir() {
            let found = stlc::logs::open::logs_under(arg, &Disk);
            if found.is_empty() {
                // An empty fleet would otherwise pass as satisfied.
                let extensions: Vec<String> = stlc::logs::open::EXTENSIONS.iter().map(|(e, _)| format!(".{e}")).collect();
                return Err(Diagnostic::unlocated(codes::IO, format!("`{arg}` holds no logs")).help(format!("logs are found by extension: {}, and rosbag2 directories (with a metadata.yaml)", extensions.join(", "))));
            }
            logs.extend(found);
        } else if is_glob(arg) {
            let pattern = glob::glob(arg).map_err(|e| Diagnostic::unlocated(codes::USAGE, format!("`{arg}` is not a glob: {e}")))?;
            let mut found: Vec<String> = pattern.flatten().filter(|p| p.is_file() || p.join("metadata.yaml").is_file()).map(|p| p.to_string_lossy().into_owned()).collect();
            if found.is_empty() {
                return Err(Diagnostic::unlocated(codes::IO, format!("`{arg}` matches no file")));
            }
            found.sort();
            logs.extend(found);
        } else {
            // A missing file is the log's row in the report, not the end of the run.
            logs.push(arg.clone());
        }
    }
    Ok(logs)
}

/// A signal line to write: step, log time, and the step (`None`: undecided).
type Line = (usize, Option<f64>, Option<Step>);

/// Lines per hand-over to the writer thread, at most.
const LINES: usize = 2048;

/// Run `monitor` with its decided steps written as signal lines on a thread of
/// their own (one log has its parser on a second one already): formatting
/// numbers beside the network instead of after it takes a quarter off the run
/// on two cores (10⁶ samples). Lines go over in batches, and the output is
/// flushed whenever the monitor has caught up with its reader, so a live log's
/// lines are not held back. Gives back the writer and output for the trailer.
fn write_behind<W: Write + Send, T>(mut lines: report::SignalWriter, mut out: W, monitor: impl FnOnce(&mut dyn Steps) -> T) -> (T, (report::SignalWriter, W)) {
    struct Batches {
        batch: Vec<Line>,
        full: std::sync::mpsc::SyncSender<(Vec<Line>, bool)>,
        empty: std::sync::mpsc::Receiver<Vec<Line>>,
    }
    impl Batches {
        fn send(&mut self, flush: bool) {
            let next = self.empty.try_recv().unwrap_or_else(|_| Vec::with_capacity(LINES));
            // A writer gone (its output closed) leaves the run going.
            let _ = self.full.send((std::mem::replace(&mut self.batch, next), flush));
        }
    }
    impl Steps for Batches {
        fn step(&mut self, step: Step, time: Option<f64>) {
            self.batch.push((step.step, time, Some(step)));
            if self.batch.len() == LINES {
                self.send(false);
            }
        }
        fn caught_up(&mut self) {
            self.send(true);
        }
    }
    let (full, batches) = std::sync::mpsc::sync_channel::<(Vec<Line>, bool)>(4);
    let (recycle, empty) = std::sync::mpsc::channel::<Vec<Line>>();
    std::thread::scope(|scope| {
        let writer = scope.spawn(move || {
            for (mut batch, flush) in batches {
                for (k, time, step) in &batch {
                    let _ = lines.line(&mut out, *k, *time, step.as_ref());
                }
                if flush {
                    let _ = lines.flush(&mut out);
                }
                batch.clear();
                let _ = recycle.send(batch);
            }
            (lines, out)
        });
        let mut sink = Batches { batch: Vec::with_capacity(LINES), full, empty };
        let result = monitor(&mut sink);
        sink.send(false);
        drop(sink);
        (result, writer.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
    })
}

/// One log's full report, and its signal with `--signal`.
fn one_log(ctx: &Context, a: &MonitorArgs, job: &Job, path: &str) -> Exit {
    let trace_name = io::report_path(path);
    let layout = match a.format {
        MonitorFormat::Text => SignalLayout::Text,
        MonitorFormat::Csv => SignalLayout::Csv,
        MonitorFormat::Json => SignalLayout::Json,
    };
    // The signal writer buffers; the report text goes out in one piece.
    let mut out = std::io::stdout();
    let mut lines = report::SignalWriter::new(layout);
    // A reader that stops early (`| head`) ends the output, not the run.
    let result = if a.signal {
        lines.begin(job.timed(path, &Disk));
        let (result, back) = write_behind(lines, out, |steps| job.run(path, &Disk, steps));
        (lines, out) = back;
        result
    } else {
        job.run(path, &Disk, &mut |_, _| {})
    };
    let Monitored { report: r, tail: decided } = match result {
        Ok(m) => m,
        Err(e) => {
            if a.signal {
                let _ = lines.end(&mut out, None);
            }
            let d = super::args::with_definitions_help(e.diagnostic.clone());
            return Err(ctx.fail(&[d], e.source(&trace_name).as_ref()));
        }
    };
    if a.signal {
        // Steps the trace end left open: cut windows, or undecided.
        for k in r.samples.saturating_sub(r.length as usize)..r.samples {
            let s = decided.iter().find(|s| s.step == k).copied();
            let _ = lines.line(&mut out, k, r.time_of(k), s.as_ref());
        }
        let _ = lines.end(&mut out, Some(&r));
    }
    let text = match a.format {
        // The CSV and JSON signals are the whole output; text adds its report.
        _ if a.signal && a.format != MonitorFormat::Text => String::new(),
        MonitorFormat::Json => report::monitor_json(&r),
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
