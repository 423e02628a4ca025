//! Monitoring a log file as both front ends do: the options (`--map`,
//! `--time`, `--dt`, … on the command line; keyword arguments in Python)
//! checked once into a [`Job`], which opens each log through the caller's
//! file system, reads it into samples and monitors them. Messages name an
//! option as the front end spells it ([`Names`]): the library knows no flag.

use super::align::{Grid, GridError, Method};
use super::log::{monitor_log, Monitored, Steps};
use super::report::Session;
use super::Tail;
use crate::check::{Program, Spec};
use crate::diagnostics::{codes, Diagnostic};
use crate::logs::{ahead, FileAccess, Fields, Format, Log, Read, ReadOptions, Sink, Stream, TraceError};
use crate::lower::CompleteSplit;

/// How a front end spells the options, for its messages: `--dt` or `dt =`.
#[derive(Debug, Clone, Copy)]
pub struct Names {
    /// The spec's step in seconds.
    pub dt: &'static str,
    /// The time column.
    pub time: &'static str,
    /// The longest gap bridged.
    pub max_gap: &'static str,
    /// The state-to-field mapping.
    pub map: &'static str,
}

impl Names {
    /// The command line's flags.
    pub const FLAGS: Names = Names { dt: "--dt", time: "--time", max_gap: "--max-gap", map: "--map" };
    /// Python's keyword arguments.
    pub const KEYWORDS: Names = Names { dt: "dt =", time: "time =", max_gap: "max_gap =", map: "map =" };
}

/// What a log is monitored with, as the user gives it.
#[derive(Debug, Clone)]
pub struct Options {
    /// `STATE=FIELD,…`: where each state is (unmapped ones: a field of its name).
    pub map: Option<String>,
    /// The time column.
    pub time: Option<String>,
    /// The spec's step in seconds (default: the model's `step`).
    pub dt: Option<f64>,
    /// Hold or linear.
    pub method: Method,
    /// The longest interval between two samples bridged, in steps.
    pub max_gap: f64,
    /// Steps whose windows reach past the end: undecided, or cut windows.
    pub tail: Tail,
    /// The logs' format (default: each file's own).
    pub format: Option<Format>,
    /// What bags need (time source, definitions).
    pub read: ReadOptions,
}

impl Default for Options {
    fn default() -> Options {
        Options { map: None, time: None, dt: None, method: Method::Hold, max_gap: 10.0, tail: Tail::Undecided, format: None, read: ReadOptions::default() }
    }
}

/// Everything a log is monitored with, checked; shared by every log of a fleet.
pub struct Job<'a> {
    names: Names,
    program: &'a Program,
    spec: &'a Spec,
    split: Option<&'a CompleteSplit>,
    tail: Tail,
    fields: Fields,
    /// The grid of timestamped rows (with a time column).
    grid: Option<Grid>,
    /// The grid a bag is put on (its messages have times of their own).
    bag_grid: Option<Grid>,
    format: Option<Format>,
    read: ReadOptions,
    /// Parse on a thread of its own (one log: the cores are not taken by other logs).
    pub read_ahead: bool,
}

impl<'a> Job<'a> {
    /// The job `options` describe for `spec` (modular with `split`). A step
    /// without a time column is refused unless `bags` (the logs may be bags,
    /// whose messages carry their times).
    pub fn new(program: &'a Program, spec: &'a Spec, split: Option<&'a CompleteSplit>, options: &Options, names: Names, bags: bool) -> Result<Job<'a>, Diagnostic> {
        let model = program.model_of(spec);
        let grid_error = |e: GridError| e.diagnostic(names.dt, names.max_gap);
        // The option wins over the model's `step`.
        let dt = options.dt.or(model.step);
        let bag_grid = dt.map(|dt| Grid::new(dt, options.method, options.max_gap)).transpose().map_err(grid_error)?;
        let grid = match (&options.time, dt) {
            (Some(_), Some(_)) => bag_grid,
            (Some(t), None) => {
                let help = format!("e.g. {} {t} {} 0.1, or declare it in model `{}`: `step 0.1;`", names.time, names.dt, model.name);
                return Err(Diagnostic::unlocated(codes::USAGE, format!("{} {t} needs the spec's step in seconds: {}", names.time, names.dt)).help(help));
            }
            (None, _) if options.dt.is_some() && !bags => {
                return Err(Diagnostic::unlocated(codes::USAGE, format!("{} needs {}: without a time column, row k is step k", names.dt, names.time)).help(format!("name the log's time column with {} COLUMN", names.time)));
            }
            (None, _) => None,
        };
        let states = &model.states;
        let fields = Fields::mapped(states, options.map.as_deref(), options.time.clone()).map_err(|e| e.diagnostic(names.map, states))?;
        Ok(Job { names, program, spec, split, tail: options.tail, fields, grid, bag_grid, format: options.format, read: options.read.clone(), read_ahead: false })
    }

    /// The state-to-field mapping every log is read with.
    pub fn fields(&self) -> &Fields {
        &self.fields
    }

    /// Whether the log at `path` is a bag (its signal has times without a time column).
    pub fn timed(&self, path: &str, fs: &dyn FileAccess) -> bool {
        self.grid.is_some() || Format::detect(self.format, path, fs) == Format::Bag
    }

    /// Monitor the log at `path`, read through `fs`; `on_step` sees every decided step.
    pub fn run(&self, path: &str, fs: &dyn FileAccess, on_step: &mut dyn Steps) -> Result<Monitored, TraceError> {
        let log = Log::open(path, self.format, fs)?;
        let streams = log.streams(&self.fields)?;
        let (fields, read) = (&self.fields, &self.read);
        let read_log = |sink: &mut Sink<'_>| log.read(fields, read, fs, sink);
        match self.read_ahead {
            true => self.monitor(&streams, log.timed(), |sink| ahead::read_ahead(read_log, sink), on_step),
            false => self.monitor(&streams, log.timed(), read_log, on_step),
        }
    }

    /// Monitor the samples `read` hands over (data already in memory, or a
    /// log [`Job::run`] opened), which come in `streams`; `timed` when they
    /// carry times without a time column (a bag's messages).
    pub fn monitor(&self, streams: &[Stream], timed: bool, read: impl FnOnce(&mut Sink<'_>) -> Result<Read, TraceError>, on_step: &mut dyn Steps) -> Result<Monitored, TraceError> {
        let grid = if timed { self.bag_grid } else { self.grid };
        if timed && grid.is_none() {
            let help = format!("give {} 0.1, or declare the model's `step 0.1;`", self.names.dt);
            return Err(Diagnostic::unlocated(codes::USAGE, "a bag's messages are put on the spec's time grid: it needs the step in seconds").help(help).into());
        }
        let session = Session::new(self.program, self.spec, self.tail, self.split);
        monitor_log(session, grid, streams, read, on_step)
    }
}
