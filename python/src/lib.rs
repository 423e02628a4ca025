//! `stlc._native`: stlc's library behind the Python package `stlc`.
//!
//! The Python side (`python/stlc/`) gives the API its shape (classes, keyword
//! arguments, pandas/Polars/pyarrow inputs); this module is the thin layer
//! under it: a checked [`Program`], the operations on its specs, the streaming
//! monitor, and the columns of a log handed over without a copy. Every stlc
//! diagnostic becomes a `StlError`; a panic in stlc becomes one too (E0604),
//! never a `PanicException`.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use arrow_array::{Array, ArrayRef, RecordBatch, StructArray};
use arrow_schema::{DataType, TimeUnit};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;
use pyo3_arrow::input::AnyRecordBatch;

use stlc::check::{Limits, Spec};
use stlc::diagnostics::{self, codes, Diagnostic, Source};
use stlc::logs::{unlocated, Clock, Fields, Read, Sample, Sink, Stream, TraceError};
use stlc::monitor::align::Method;
use stlc::monitor::job::{Job, Names, Options};
use stlc::monitor::log::Monitored;
use stlc::monitor::report::Session;
use stlc::monitor::stream::Step;
use stlc::monitor::Tail;
use stlc::synth::autosplit::{self, Missing, Points};
use stlc::synth::{self, Mode, Objective};

create_exception!(_native, StlError, PyException, "An stlc diagnostic (or several): `code`, `message`, `file`, `line`, `column`, `help`, `rendered` (the text the CLI prints) and `diagnostics` (every one, as dicts).");

/// A failure on its way to Python: stlc's diagnostics (and what their spans
/// point into), or a Python exception already made.
enum Failure {
    Stl(Vec<Diagnostic>, Option<(String, String)>),
    Py(PyErr),
}

impl From<PyErr> for Failure {
    fn from(e: PyErr) -> Self {
        Failure::Py(e)
    }
}

impl From<Diagnostic> for Failure {
    fn from(d: Diagnostic) -> Self {
        Failure::Stl(vec![d], None)
    }
}

impl From<TraceError> for Failure {
    fn from(e: TraceError) -> Self {
        use stlc::logs::bag::{GIVE_DEFINITIONS, NAME_DISTRIBUTION};
        let source = e.excerpt.as_ref().map(|(_, _, text)| ("<data>".to_string(), text.clone()));
        // A bag's error asking for definitions, with how Python gives them.
        let d = match (e.diagnostic.message.contains(GIVE_DEFINITIONS), e.diagnostic.message.contains(NAME_DISTRIBUTION)) {
            (true, true) => e.diagnostic.help("ros_distro=NAME names the distribution; msg_path=[DIR] reads .msg files"),
            (true, false) => e.diagnostic.help("msg_path=[DIR] reads the .msg files under DIR"),
            _ => e.diagnostic,
        };
        Failure::Stl(vec![d], source)
    }
}

type Result<T> = std::result::Result<T, Failure>;

/// The `StlError` for `diags` (the first error names the exception's fields).
fn stl_error(py: Python<'_>, diags: &[Diagnostic], source: Option<&(String, String)>) -> PyErr {
    let diags: Vec<Diagnostic> = diags.iter().cloned().map(|d| d.naming(keyword)).collect();
    let diags = diags.as_slice();
    let source = source.map(|(name, text)| Source::file(name, text));
    let rendered = diagnostics::render(diags, source.as_ref(), false);
    let lines = diagnostics::json_lines(diags, source.as_ref());
    let err = StlError::new_err(rendered.trim_end().to_string());
    let fill = || -> PyResult<()> {
        let json = py.import("json")?;
        let list = PyList::empty(py);
        for line in lines.lines() {
            list.append(json.call_method1("loads", (line,))?)?;
        }
        let value = err.value(py);
        let first = diags.iter().position(Diagnostic::is_error).unwrap_or(0);
        let entry = list.get_item(first)?;
        for key in ["code", "message", "file", "line", "column", "help"] {
            value.setattr(key, entry.get_item(key)?)?;
        }
        value.setattr("rendered", rendered.clone())?;
        value.setattr("diagnostics", list)?;
        Ok(())
    };
    if diags.is_empty() {
        return err;
    }
    // A failure to fill in the fields (json missing) is the error to show.
    fill().map_or_else(|e| e, |()| err)
}

/// Run `f`, turning stlc's diagnostics into `StlError` and a panic into E0604.
fn guarded<T>(py: Python<'_>, f: impl FnOnce() -> Result<T>) -> PyResult<T> {
    guarded_detached(f).map_err(|failure| failure_to_py(py, failure))
}

fn value_error(message: impl Into<String>) -> Failure {
    Failure::Py(PyValueError::new_err(message.into()))
}

/// A `.stl` file parsed and checked without errors.
#[pyclass(module = "stlc._native", frozen)]
struct Program {
    name: String,
    bytes: Vec<u8>,
    source: String,
    file: stlc::syntax::ast::File,
    program: stlc::check::Program,
}

impl Program {
    fn fail(&self, diags: Vec<Diagnostic>) -> Failure {
        Failure::Stl(diags, Some((self.name.clone(), self.source.clone())))
    }

    fn spec(&self, name: Option<&str>) -> Result<&Spec> {
        self.program.select_spec(name).map_err(Failure::from)
    }

    fn fragment<'s>(&self, spec: &'s Spec, operation: &str) -> Result<stlc::check::FragmentSpec<'s>> {
        spec.fragment(operation).map_err(|d| self.fail(vec![d]))
    }

    /// The split of `spec` from `kappa` (`None`, `"auto"` or points) and `tau`.
    fn plan(&self, spec: &Spec, kappa: &Kappa, tau: Option<&[f64]>, missing: Missing, operation: &str) -> Result<autosplit::Planned> {
        let fragment = self.fragment(spec, operation)?;
        let points = match kappa {
            Kappa::Declared => Points::Declared,
            Kappa::Auto => Points::Auto,
            Kappa::Given(k) => Points::Given(k),
        };
        autosplit::plan(&fragment, self.program.model_of(spec), points, tau, missing, Objective::Effort { weight: 1.0 }, &Limits::default()).map_err(|e| self.fail(e.diagnostics))
    }

    /// The spec a monitor call names, checked against the limits, and the
    /// complete split it is monitored with.
    fn monitor_plan(&self, spec: Option<&str>, kappa: &Kappa, tau: Option<&[f64]>) -> Result<(&Spec, Option<stlc::lower::CompleteSplit>)> {
        let spec = self.spec(spec)?;
        let states = self.program.model_of(spec).states.len();
        stlc::monitor::check_limits(spec, states, &Limits::default()).map_err(|d| self.fail(vec![d]))?;
        Ok((spec, self.monitor_split(spec, kappa, tau)?))
    }

    /// The library's monitor job for these options; `bags` when the log may
    /// be a bag (its messages carry their times).
    fn monitor_job<'a>(&'a self, spec: &'a Spec, split: Option<&'a stlc::lower::CompleteSplit>, options: &Options, bags: bool) -> Result<Job<'a>> {
        Job::new(&self.program, spec, split, options, Names::KEYWORDS, bags).map_err(|d| value_error(d.message))
    }

    /// The complete split `spec` is monitored with, when it has one or one is asked for.
    fn monitor_split(&self, spec: &Spec, kappa: &Kappa, tau: Option<&[f64]>) -> Result<Option<stlc::lower::CompleteSplit>> {
        if spec.split.is_none() && matches!(kappa, Kappa::Declared) && tau.is_none() {
            return Ok(None);
        }
        let fragment = self.fragment(spec, "modular monitoring (kappa=)")?;
        let planned = self.plan(spec, kappa, tau, Missing::Refuse, "modular monitoring (kappa=)")?;
        Ok(Some(stlc::lower::complete(&fragment, &planned.plan)))
    }
}

/// An artifact of `stlc compile`: (path in the build directory, kind, text).
type Artifact = (String, String, String);

/// Split points as Python gives them.
enum Kappa {
    Declared,
    Auto,
    Given(Vec<f64>),
}

impl<'a, 'py> FromPyObject<'a, 'py> for Kappa {
    type Error = PyErr;

    fn extract(ob: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if ob.is_none() {
            return Ok(Kappa::Declared);
        }
        if let Ok(s) = ob.extract::<String>() {
            return match s.trim() {
                "auto" => Ok(Kappa::Auto),
                other => Err(PyValueError::new_err(format!("kappa={other:?}: give a list of split points or \"auto\""))),
            };
        }
        ob.extract::<Vec<f64>>().map(Kappa::Given).map_err(|_| PyTypeError::new_err("kappa: a list of numbers, \"auto\" or None"))
    }
}

#[pymethods]
impl Program {
    /// Parse and check `text`; `name` is the file name diagnostics show.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn parse(py: Python<'_>, text: &Bound<'_, PyAny>, name: &str) -> PyResult<Program> {
        let bytes: Vec<u8> = match text.extract::<String>() {
            Ok(s) => s.into_bytes(),
            Err(_) => text.extract::<Vec<u8>>().map_err(|_| PyTypeError::new_err("text: a str or bytes"))?,
        };
        let name = name.to_string();
        guarded(py, move || {
            let analysis = stlc::driver::analyse(&bytes, &Limits::default(), false);
            if analysis.program().is_none() {
                let d = if analysis.diagnostics.is_empty() { vec![Diagnostic::unlocated(codes::INTERNAL, "a file with errors and no diagnostic")] } else { analysis.diagnostics };
                return Err(Failure::Stl(d, Some((name, analysis.source))));
            }
            let stlc::driver::Analysis { source, checked, file, .. } = analysis;
            match (checked, file) {
                (Some(checked), Some(file)) => Ok(Program { name, bytes, source, file, program: checked.program }),
                _ => Err(Diagnostic::unlocated(codes::INTERNAL, "a file without errors has no checked program").into()),
            }
        })
    }

    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    /// Model names, in file order.
    fn models(&self) -> Vec<String> {
        self.program.models.iter().map(|m| m.name.clone()).collect()
    }

    /// Spec names, in file order.
    fn specs(&self) -> Vec<String> {
        self.program.specs.iter().map(|s| s.name.clone()).collect()
    }

    /// `(model, states, inputs as (name, lo, hi), step)` of a spec's model.
    #[pyo3(signature = (spec = None))]
    #[allow(clippy::type_complexity)]
    fn model_of(&self, py: Python<'_>, spec: Option<&str>) -> PyResult<(String, Vec<String>, Vec<(String, f64, f64)>, Option<f64>)> {
        guarded(py, || {
            let m = self.program.model_of(self.spec(spec)?);
            Ok((m.name.clone(), m.states.clone(), m.inputs.iter().map(|i| (i.name.clone(), i.lo, i.hi)).collect(), m.step))
        })
    }

    /// `stlc check`'s summary of a spec as JSON (with its split, when it has one).
    #[pyo3(signature = (spec = None))]
    fn summary(&self, py: Python<'_>, spec: Option<&str>) -> PyResult<String> {
        guarded(py, || {
            let spec = self.spec(spec)?;
            let split = spec.split.clone().map(|p| (p, stlc::emit::build::SplitSource::Declared));
            Ok(stlc::emit::build::summary_json(&self.program, spec, split.as_ref()))
        })
    }

    /// The split of a spec as `emit` (`text`, `json`, `yaml`, `svg`) in `form`
    /// (`complete` or `syntactic`).
    #[pyo3(signature = (spec = None, kappa = Kappa::Declared, tau = None, form = "complete", emit = "json"))]
    fn split(&self, py: Python<'_>, spec: Option<&str>, kappa: Kappa, tau: Option<Vec<f64>>, form: &str, emit: &str) -> PyResult<String> {
        guarded(py, || {
            let form: stlc::lower::Form = form.parse().map_err(value_error)?;
            let spec = self.spec(spec)?;
            let fragment = self.fragment(spec, "splitting")?;
            let planned = self.plan(spec, &kappa, tau.as_deref(), Missing::Refuse, "splitting")?;
            let split = stlc::lower::lower(&fragment, &planned.plan, form);
            let program = &self.program;
            Ok(match emit {
                "text" => stlc::emit::split::text(&self.file, program, spec, &split, &self.name),
                "json" => stlc::emit::split::json(&stlc::emit::split::document(program, spec, &split)),
                "yaml" => stlc::emit::split::yaml(&stlc::emit::split::document(program, spec, &split)),
                "svg" => stlc::emit::timeline::svg(program, spec, &split),
                other => return Err(value_error(format!("emit={other:?}: one of \"text\", \"json\", \"yaml\", \"svg\""))),
            })
        })
    }

    /// The MILP of a spec (monolithic, or one segment of its complete split) as
    /// CPLEX LP (`lp`) or free MPS (`mps`).
    #[pyo3(signature = (spec = None, format = "lp", segment = None, start = None, objective = "effort", weight = 1.0, kappa = Kappa::Declared, tau = None))]
    #[allow(clippy::too_many_arguments)]
    fn milp(&self, py: Python<'_>, spec: Option<&str>, format: &str, segment: Option<usize>, start: Option<Vec<f64>>, objective: &str, weight: f64, kappa: Kappa, tau: Option<Vec<f64>>) -> PyResult<String> {
        guarded(py, || {
            if format != "lp" && format != "mps" {
                return Err(value_error(format!("format={format:?}: \"lp\" or \"mps\"")));
            }
            let objective = self::Objective::named(objective, weight).map_err(value_error)?;
            let spec = self.spec(spec)?;
            let plant = self.program.model_of(spec).plant().map_err(|d| self.fail(vec![d]))?;
            let planned;
            let which = match segment {
                None => synth::MilpOf::Monolithic,
                Some(number) => {
                    let fragment = self.fragment(spec, "a segment's MILP")?;
                    let plan = self.plan(spec, &kappa, tau.as_deref(), Missing::Choose, "a segment's MILP")?.plan;
                    planned = stlc::lower::complete(&fragment, &plan);
                    synth::MilpOf::Segment { split: &planned, number }
                }
            };
            let encoding = synth::milp_of(&plant, spec, which, start.as_deref(), objective, &Limits::default()).map_err(|e| match e {
                synth::MilpError::Refused(d) => self.fail(vec![d]),
                e => value_error(e.diagnostic(&plant, "start", "segment =").message),
            })?;
            Ok(if format == "mps" { stlc::milp::write::mps(&encoding.model) } else { stlc::milp::write::lp(&encoding.model) })
        })
    }

    /// Every artifact `stlc compile` builds, as `(path, kind, text)`; the
    /// caller writes them (the manifest last).
    #[pyo3(signature = (spec = None, objective = "effort", weight = 1.0, kappa = Kappa::Declared, tau = None))]
    fn artifacts(&self, py: Python<'_>, spec: Option<&str>, objective: &str, weight: f64, kappa: Kappa, tau: Option<Vec<f64>>) -> PyResult<(Vec<Artifact>, Vec<String>)> {
        use stlc::emit::build::{self, SpecBuild, SplitSource};
        guarded(py, || {
            let objective = self::Objective::named(objective, weight).map_err(value_error)?;
            let specs: Vec<&Spec> = match spec {
                Some(name) => vec![self.spec(Some(name))?],
                None => self.program.specs.iter().collect(),
            };
            let mut builds = Vec::new();
            for spec in specs {
                let split = match spec.fragment("compile") {
                    Err(_) => None,
                    Ok(_) => {
                        let planned = self.plan(spec, &kappa, tau.as_deref(), Missing::Choose, "compile")?;
                        let source = SplitSource::of(&planned, !matches!(kappa, Kappa::Declared) || tau.is_some());
                        Some((planned.plan, source))
                    }
                };
                builds.push(SpecBuild { spec, split });
            }
            let (mut artifacts, skipped) = build::artifacts(&self.file, &self.program, &self.name, &builds, objective, &Limits::default());
            let manifest = build::manifest(&build::Input { path: &self.name, bytes: &self.bytes }, &artifacts);
            artifacts.push(build::Artifact { path: "manifest.json".into(), kind: "manifest", spec: String::new(), text: manifest });
            let source = Source::file(&self.name, &self.source);
            let warnings = skipped.iter().map(|d| diagnostics::render(std::slice::from_ref(d), Some(&source), false)).collect();
            Ok((artifacts.into_iter().map(|a| (a.path, a.kind.to_string(), a.text)).collect(), warnings))
        })
    }

    /// Monitor columns of a log. `columns` holds one float64 array per state
    /// (in the model's order); `time`, when given, the samples' times in
    /// seconds (`clock` "seconds" or "timestamp"), put on the grid of step `dt`.
    /// Returns the report as JSON, the robustness per step (NaN where
    /// undecided) and the verdict per step (1 satisfied, 0 violated, -1 undecided).
    #[pyo3(signature = (columns, names, spec = None, time = None, clock = "seconds", dt = None, resample = "hold", max_gap = 10.0, tail = "undecided", kappa = Kappa::Declared, tau = None, log = "<data>", time_name = None))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn monitor_columns<'py>(
        &self,
        py: Python<'py>,
        columns: Vec<PyReadonlyArray1<'py, f64>>,
        names: Vec<String>,
        spec: Option<&str>,
        time: Option<PyReadonlyArray1<'py, f64>>,
        clock: &str,
        dt: Option<f64>,
        resample: &str,
        max_gap: f64,
        tail: &str,
        kappa: Kappa,
        tau: Option<Vec<f64>>,
        log: &str,
        time_name: Option<String>,
    ) -> PyResult<(String, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i8>>, String)> {
        let slices: Vec<&[f64]> = columns.iter().map(|c| c.as_slice()).collect::<std::result::Result<_, _>>().map_err(|_| PyValueError::new_err("columns must be contiguous"))?;
        let time_slice = match &time {
            Some(t) => Some(t.as_slice().map_err(|_| PyValueError::new_err("time must be contiguous"))?),
            None => None,
        };
        let clock = if clock == "timestamp" { Clock::Timestamp } else { Clock::Seconds };
        // The time column's name is only for messages: its values are `time`.
        let time_name = time_slice.map(|_| time_name.unwrap_or_else(|| "time".to_string()));
        let options = monitor_options(None, time_name, dt, resample, max_gap, tail);
        let plan = self.monitor_plan(spec, &kappa, tau.as_deref());
        let out = py.detach(|| {
            guarded_detached(|| {
                let (spec, split) = plan?;
                let job = self.monitor_job(spec, split.as_ref(), &options?, false)?;
                let states = job.fields().states.len();
                if slices.len() != states {
                    return Err(value_error(format!("{} columns for {} states", slices.len(), states)));
                }
                signal(log, |record| job.monitor(&Stream::rows(states), false, |sink| columns_rows(&slices, &names, time_slice, clock, sink), record))
            })
        });
        let (report, robustness, verdicts, row) = out.map_err(|f| failure_to_py(py, f))?;
        Ok((report, PyArray1::from_vec(py, robustness), PyArray1::from_vec(py, verdicts), row))
    }

    /// [`Program::monitor_columns`] for Arrow data: anything with
    /// `__arrow_c_stream__` or `__arrow_c_array__` (a pyarrow Table, RecordBatch
    /// or RecordBatchReader, a Polars or pandas DataFrame). `fields[i]` is the
    /// column (or dotted path into struct columns) of state i; `time` the time column.
    #[pyo3(signature = (data, fields, spec = None, time = None, dt = None, resample = "hold", max_gap = 10.0, tail = "undecided", kappa = Kappa::Declared, tau = None, log = "<data>"))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn monitor_arrow<'py>(
        &self,
        py: Python<'py>,
        data: AnyRecordBatch,
        fields: Vec<String>,
        spec: Option<&str>,
        time: Option<String>,
        dt: Option<f64>,
        resample: &str,
        max_gap: f64,
        tail: &str,
        kappa: Kappa,
        tau: Option<Vec<f64>>,
        log: &str,
    ) -> PyResult<(String, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i8>>, String)> {
        let reader = data.into_reader()?;
        let options = monitor_options(None, time.clone(), dt, resample, max_gap, tail);
        let plan = self.monitor_plan(spec, &kappa, tau.as_deref());
        let out = py.detach(|| {
            guarded_detached(|| {
                let (spec, split) = plan?;
                let job = self.monitor_job(spec, split.as_ref(), &options?, false)?;
                let states = job.fields().states.len();
                if fields.len() != states {
                    return Err(value_error(format!("{} fields for {} states", fields.len(), states)));
                }
                let fields = Fields { states: fields.clone(), time: time.clone() };
                signal(log, |record| job.monitor(&Stream::rows(states), false, |sink| arrow_rows(reader, &fields, sink), record))
            })
        });
        let (report, robustness, verdicts, row) = out.map_err(|f| failure_to_py(py, f))?;
        Ok((report, PyArray1::from_vec(py, robustness), PyArray1::from_vec(py, verdicts), row))
    }

    /// Monitor the log file at `path` (CSV, JSON Lines, Parquet, Arrow IPC, a
    /// bag) through the readers `stlc monitor` uses. `map` is
    /// `STATE=FIELD,…`; for a bag, `time_source` "log" or "header",
    /// `msg_path` directories of `.msg` files and `ros_distro` the
    /// distribution of a bag without definitions.
    #[pyo3(signature = (path, spec = None, map = None, time = None, dt = None, resample = "hold", max_gap = 10.0, tail = "undecided", kappa = Kappa::Declared, tau = None, format = None, time_source = "log", msg_path = Vec::new(), ros_distro = None))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn monitor_file<'py>(
        &self,
        py: Python<'py>,
        path: String,
        spec: Option<&str>,
        map: Option<String>,
        time: Option<String>,
        dt: Option<f64>,
        resample: &str,
        max_gap: f64,
        tail: &str,
        kappa: Kappa,
        tau: Option<Vec<f64>>,
        format: Option<&str>,
        time_source: &str,
        msg_path: Vec<String>,
        ros_distro: Option<String>,
    ) -> PyResult<(String, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i8>>, String)> {
        let options = monitor_options(map, time, dt, resample, max_gap, tail).and_then(|mut o| {
            o.format = format.map(|f| f.parse().map_err(value_error)).transpose()?;
            o.read = read_options(time_source, &msg_path, ros_distro)?;
            Ok(o)
        });
        let plan = self.monitor_plan(spec, &kappa, tau.as_deref());
        let out = py.detach(|| {
            guarded_detached(|| {
                let (spec, split) = plan?;
                let options = options?;
                let bags = stlc::logs::Format::detect(options.format, &path, &Disk) == stlc::logs::Format::Bag;
                let job = self.monitor_job(spec, split.as_ref(), &options, bags)?;
                signal(&path, |record| job.run(&path, &Disk, record))
            })
        });
        let (report, robustness, verdicts, row) = out.map_err(|f| failure_to_py(py, f))?;
        Ok((report, PyArray1::from_vec(py, robustness), PyArray1::from_vec(py, verdicts), row))
    }

    /// The streaming monitor of a spec: push one sample per step.
    #[pyo3(signature = (spec = None, kappa = Kappa::Declared, tau = None))]
    fn online(&self, py: Python<'_>, spec: Option<&str>, kappa: Kappa, tau: Option<Vec<f64>>) -> PyResult<Online> {
        guarded(py, || {
            let spec = self.spec(spec)?;
            let states = self.program.model_of(spec).states.clone();
            stlc::monitor::check_limits(spec, states.len(), &Limits::default()).map_err(|d| self.fail(vec![d]))?;
            let split = self.monitor_split(spec, &kappa, tau.as_deref())?;
            let session = Session::new(&self.program, spec, Tail::Undecided, split.as_ref());
            Ok(Online { inner: std::sync::Mutex::new(Some(session)), states, pushed: std::sync::atomic::AtomicUsize::new(0) })
        })
    }

    /// Synthesise a trajectory. Returns `(outcome, message, robustness,
    /// objective, states (L+1 × n), inputs (L × m), statistics as JSON)`;
    /// `states`/`inputs` are None without a trajectory. The GIL is released
    /// while the MILPs are solved; Ctrl-C stops the run before its next MILP
    /// and raises KeyboardInterrupt.
    #[pyo3(signature = (spec = None, mode = "modular", solver = None, objective = "effort", weight = 1.0, time_limit = 60.0, kappa = Kappa::Declared, tau = None, warm_start = false))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn synthesize<'py>(
        slf: Bound<'py, Self>,
        py: Python<'py>,
        spec: Option<String>,
        mode: &str,
        solver: Option<&str>,
        objective: &str,
        weight: f64,
        time_limit: f64,
        kappa: Kappa,
        tau: Option<Vec<f64>>,
        warm_start: bool,
    ) -> PyResult<(String, String, Option<f64>, Option<f64>, Option<Bound<'py, PyArray2<f64>>>, Option<Bound<'py, PyArray2<f64>>>, String)> {
        let prepared = guarded(py, || {
            let mode: Mode = mode.parse().map_err(|_| value_error(format!("mode={mode:?}: one of {}", Mode::ALL.map(|m| format!("{:?}", m.name())).join(", "))))?;
            if warm_start && mode != Mode::Monolithic {
                return Err(value_error("warm_start starts the monolithic MILP: use it with mode=\"monolithic\""));
            }
            let wanted = solver.map(str::parse::<stlc::milp::solve::Backend>).transpose().map_err(value_error)?;
            let backend = stlc::milp::solve::Backend::choose(wanted).map_err(|d| d.help("build the package with the `highs` feature, or use solver=\"microlp\""))?;
            if !(time_limit > 0.0 && time_limit.is_finite()) {
                return Err(value_error(format!("time_limit={time_limit}: a positive number of seconds")));
            }
            Ok((mode, backend, self::Objective::named(objective, weight).map_err(value_error)?))
        })?;
        let (mode, backend, objective) = prepared;
        let interrupt = Arc::new(AtomicBool::new(false));
        let options = synth::Options { objective, time_limit, backend, reuse_repeats: true, interrupt: Some(interrupt.clone()) };
        let program: Py<Program> = slf.clone().unbind();
        let (tx, rx) = std::sync::mpsc::channel();
        // The run on a thread of its own, so that this one can watch for Ctrl-C.
        std::thread::spawn(move || {
            let result = guarded_detached(|| {
                let this = program.get();
                let spec = this.spec(spec.as_deref())?;
                let plant = this.program.model_of(spec).plant().map_err(|d| this.fail(vec![d]))?;
                // Outside the fragment, a spec whose disjunctions make specs in it is
                // solved through those alternatives (as `stlc synth` does).
                let alternatives = match (&kappa, &tau, warm_start) {
                    (Kappa::Declared, None, false) if !spec.in_fragment() => synth::synthesise_alternatives(&plant, spec, mode, &options, &Limits::default(), &mut |_| {}, &mut |_| {}, &mut |_, _| {}),
                    _ => None,
                };
                let solved = match alternatives {
                    Some(run) => run.map(|(_, _, planned)| planned).map_err(|d| this.fail(vec![d]))?,
                    None => {
                        let (fragment, planned) = if mode == Mode::Monolithic && !warm_start {
                            (None, None)
                        } else {
                            let what = if warm_start { "a warm start from modular synthesis" } else { "modular synthesis" };
                            (Some(this.fragment(spec, what)?), Some(this.plan(spec, &kappa, tau.as_deref(), Missing::Choose, what)?))
                        };
                        synth::synthesise_mode(&plant, spec, fragment.as_ref(), mode, planned, &options, &Limits::default(), &mut |_| {}, &mut |_| {}).map_err(|d| this.fail(vec![d]))?
                    }
                };
                let r = &solved.synthesis;
                let stats = stlc::emit::report::synth_stats(&spec.name, options.objective, solved.plan.as_ref(), &solved.coarsenings, r, r.solve_seconds);
                let outcome = serde_json::to_value(r.outcome).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
                let trajectory = r.trajectory.as_ref().map(|t| (t.states.clone(), t.inputs.clone()));
                Ok((outcome, r.message.clone(), r.robustness, r.objective, trajectory, stats, plant.model.inputs.len()))
            });
            let _ = tx.send(result);
        });
        let mut rx = rx;
        let result = loop {
            let waiting = &mut rx;
            match py.detach(move || waiting.recv_timeout(std::time::Duration::from_millis(50))) {
                Ok(r) => break r,
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        interrupt.store(true, Ordering::Relaxed);
                        return Err(e);
                    }
                }
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(stl_error(py, &[Diagnostic::unlocated(codes::INTERNAL, "the synthesis thread ended without a result")], None));
                }
            }
        };
        let (outcome, message, robustness, objective, trajectory, stats, inputs) = result.map_err(|f| failure_to_py(py, f))?;
        let (states, inputs) = match trajectory {
            Some((xs, us)) => {
                let xs = PyArray2::from_vec2(py, &xs).map_err(|e| PyValueError::new_err(e.to_string()))?;
                let us = if us.is_empty() { PyArray2::zeros(py, [0, inputs], false) } else { PyArray2::from_vec2(py, &us).map_err(|e| PyValueError::new_err(e.to_string()))? };
                (Some(xs), Some(us))
            }
            None => (None, None),
        };
        Ok((outcome, message, robustness, objective, states, inputs, stats))
    }
}

/// How the Python API takes a setting a help asks for.
fn keyword(setting: diagnostics::Setting) -> String {
    use diagnostics::Setting;
    match setting {
        Setting::Spec => " by name: program.spec(NAME)".to_string(),
        Setting::SplitPoints => " (kappa=[...])".to_string(),
        Setting::MaxHorizon | Setting::MaxMonitorValues | Setting::MaxMilpEntries => " (the command line's; the Python package keeps the default limits)".to_string(),
    }
}

/// [`guarded`] without the GIL: the failure is turned into a Python error after.
fn guarded_detached<T>(f: impl FnOnce() -> Result<T>) -> std::result::Result<T, Failure> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|panic| {
        let what = panic.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| panic.downcast_ref::<String>().cloned()).unwrap_or_default();
        Err(Diagnostic::unlocated(codes::INTERNAL, format!("internal error in stlc: {what}")).help("please report it with the input").into())
    })
}

fn failure_to_py(py: Python<'_>, f: Failure) -> PyErr {
    match f {
        Failure::Py(e) => e,
        Failure::Stl(diags, source) => stl_error(py, &diags, source.as_ref()),
    }
}

/// The options of a monitor call, checked as the CLI checks its flags.
fn monitor_options(map: Option<String>, time: Option<String>, dt: Option<f64>, resample: &str, max_gap: f64, tail: &str) -> Result<Options> {
    let method: Method = resample.parse().map_err(value_error)?;
    let tail: Tail = tail.parse().map_err(value_error)?;
    Ok(Options { map, time, dt, method, max_gap, tail, ..Options::default() })
}

/// A bag's read options from keyword arguments.
fn read_options(time_source: &str, msg_path: &[String], ros_distro: Option<String>) -> Result<stlc::logs::ReadOptions> {
    let time_source: stlc::logs::bag::TimeSource = time_source.parse().map_err(value_error)?;
    let files = stlc::logs::bag::msg_definitions(msg_path, &Disk)?;
    let definitions = stlc::logs::bag::Definitions::new(files, ros_distro).map_err(|e| value_error(format!("ros_distro: {e}")))?;
    Ok(stlc::logs::ReadOptions { time_source, definitions })
}

/// The file system the readers open log files through.
struct Disk;

impl stlc::logs::FileAccess for Disk {
    fn open(&self, path: &str) -> std::io::Result<Box<dyn stlc::logs::Input>> {
        Ok(Box::new(std::fs::File::open(path)?))
    }
    fn read_to_string(&self, path: &str) -> std::io::Result<String> {
        std::fs::read_to_string(path)
    }
    fn is_dir(&self, path: &str) -> bool {
        std::path::Path::new(path).is_dir()
    }
    fn file_len(&self, path: &str) -> Option<u64> {
        std::fs::metadata(path).ok().filter(std::fs::Metadata::is_file).map(|m| m.len())
    }
    fn read_dir(&self, path: &str) -> std::io::Result<Vec<String>> {
        std::fs::read_dir(path)?.map(|e| e.map(|e| e.path().to_string_lossy().into_owned())).collect()
    }
    fn is_link(&self, path: &str) -> bool {
        std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink())
    }
}

/// Run a monitor whose steps go to `record`: the report as JSON, the signal,
/// and the log's row of a fleet report (named `log`) as JSON.
fn signal(log: &str, monitor: impl FnOnce(&mut dyn stlc::monitor::log::Steps) -> std::result::Result<Monitored, TraceError>) -> Result<(String, Vec<f64>, Vec<i8>, String)> {
    let mut robustness: Vec<f64> = Vec::new();
    let mut verdicts: Vec<i8> = Vec::new();
    let mut record = |s: Step, _: Option<f64>| {
        if s.step >= robustness.len() {
            robustness.resize(s.step + 1, f64::NAN);
            verdicts.resize(s.step + 1, -1);
        }
        robustness[s.step] = s.robustness;
        verdicts[s.step] = i8::from(s.satisfied);
    };
    let Monitored { report, tail } = monitor(&mut record)?;
    for s in tail {
        record(s, None);
    }
    // One entry per step of the grid (or row), undecided ones included.
    robustness.resize(report.samples.max(robustness.len()), f64::NAN);
    verdicts.resize(report.samples.max(verdicts.len()), -1);
    let row = serde_json::to_string(&stlc::monitor::fleet::LogResult::monitored(log.to_string(), &report)).unwrap_or_default();
    Ok((stlc::emit::report::monitor_json(&report), robustness, verdicts, row))
}

/// Rows from one slice per state: `names` name them in errors.
fn columns_rows(columns: &[&[f64]], names: &[String], time: Option<&[f64]>, clock: Clock, sink: &mut Sink<'_>) -> std::result::Result<Read, TraceError> {
    let rows = columns.first().map_or(time.map_or(0, <[f64]>::len), |c| c.len());
    for (c, name) in columns.iter().zip(names) {
        if c.len() != rows {
            return Err(unlocated(format!("column `{name}` has {} values, column `{}` {rows}", c.len(), names[0])));
        }
    }
    if let Some(t) = time {
        if t.len() != rows {
            return Err(unlocated(format!("the time column has {} values, the states {rows}", t.len())));
        }
    }
    let mut values = vec![0.0; columns.len()];
    for k in 0..rows {
        for (i, c) in columns.iter().enumerate() {
            let v = c[k];
            if !v.is_finite() {
                return Err(not_a_sample(&names[i], k, v));
            }
            values[i] = v;
        }
        let time = time.map(|t| t[k]);
        if let Some(t) = time.filter(|t| !t.is_finite()) {
            return Err(Diagnostic::unlocated(codes::BAD_TIME, format!("row {}: time {t} is not a finite number", k + 1)).into());
        }
        if sink(Sample { stream: 0, index: k, time, values: &values, more: k + 1 < rows }).is_break() {
            return Ok(Read { samples: k + 1, clock, cut: None });
        }
    }
    Ok(Read { samples: rows, clock, cut: None })
}

/// NaN (a missing value in numpy and pandas) or an infinity in a state.
fn not_a_sample(column: &str, row: usize, v: f64) -> TraceError {
    let what = if v.is_nan() { "NaN or null (a missing value is not a sample)".to_string() } else { format!("{v} is not a finite number") };
    unlocated(format!("row {}, column `{column}`: {what}", row + 1))
}

/// The f64 values of one column of a batch, with the seconds per unit of a
/// timestamp column.
fn column_values(batch: &RecordBatch, path: &str, first_row: usize, is_time: bool) -> std::result::Result<(Vec<f64>, Option<Clock>), TraceError> {
    let column = find_column(batch, path).ok_or_else(|| {
        let names: Vec<&str> = batch.schema_ref().fields().iter().map(|f| f.name().as_str()).collect();
        TraceError::from(Diagnostic::unlocated(codes::BAD_TRACE, format!("no column `{path}` in the data")).help(format!("its columns are: {}", names.join(", "))))
    })?;
    if let Some(i) = (0..column.len()).find(|i| column.is_null(*i)) {
        return Err(unlocated(format!("row {}, column `{path}`: null (a missing value is not a sample)", first_row + i + 1)));
    }
    let seconds = |unit: &TimeUnit| match unit {
        TimeUnit::Second => 1.0,
        TimeUnit::Millisecond => 1e-3,
        TimeUnit::Microsecond => 1e-6,
        TimeUnit::Nanosecond => 1e-9,
    };
    let (as_f64, scale, clock) = match column.data_type() {
        DataType::Timestamp(unit, _) if is_time => (arrow_cast::cast(&column, &DataType::Int64), seconds(unit), Some(Clock::Timestamp)),
        DataType::Duration(unit) if is_time => (arrow_cast::cast(&column, &DataType::Int64), seconds(unit), Some(Clock::Seconds)),
        t if t.is_numeric() || *t == DataType::Boolean => (arrow_cast::cast(&column, &DataType::Float64), 1.0, Some(Clock::Seconds)),
        t => {
            let wanted = if is_time { "a number of seconds or a timestamp" } else { "a number" };
            return Err(unlocated(format!("column `{path}` has type {t}, not {wanted}")));
        }
    };
    let cast = as_f64.map_err(|e| unlocated(format!("column `{path}`: {e}")))?;
    let values: Vec<f64> = if let Some(f) = cast.as_any().downcast_ref::<arrow_array::Float64Array>() {
        f.values().to_vec()
    } else if let Some(i) = cast.as_any().downcast_ref::<arrow_array::Int64Array>() {
        i.values().iter().map(|v| *v as f64 * scale).collect()
    } else {
        return Err(unlocated(format!("column `{path}`: not convertible to numbers")));
    };
    Ok((values, clock))
}

/// A column by path (see `stlc::logs::path`): a struct path first, then a
/// flattened column's name, as the file readers look them up.
fn find_column(batch: &RecordBatch, path: &str) -> Option<ArrayRef> {
    stlc::logs::path::readings(path).ok()?.into_iter().find_map(|names| {
        let mut current = batch.column_by_name(&names[0])?.clone();
        for name in &names[1..] {
            current = current.as_any().downcast_ref::<StructArray>()?.column_by_name(name)?.clone();
        }
        Some(current)
    })
}

/// Rows from a stream of record batches, one batch at a time.
fn arrow_rows(reader: Box<dyn arrow_array::RecordBatchReader + Send>, fields: &Fields, sink: &mut Sink<'_>) -> std::result::Result<Read, TraceError> {
    let mut rows = 0;
    let mut clock = Clock::Seconds;
    let mut values = vec![0.0; fields.states.len()];
    for batch in reader {
        let batch = batch.map_err(|e| unlocated(format!("cannot read the data: {e}")))?;
        let columns: Vec<Vec<f64>> = fields.states.iter().map(|p| column_values(&batch, p, rows, false).map(|c| c.0)).collect::<std::result::Result<_, _>>()?;
        let time = match &fields.time {
            Some(t) => {
                let (v, c) = column_values(&batch, t, rows, true)?;
                clock = c.unwrap_or(Clock::Seconds);
                Some(v)
            }
            None => None,
        };
        let n = batch.num_rows();
        for k in 0..n {
            for (i, c) in columns.iter().enumerate() {
                if !c[k].is_finite() {
                    return Err(not_a_sample(&fields.states[i], rows + k, c[k]));
                }
                values[i] = c[k];
            }
            let t = time.as_ref().map(|t| t[k]);
            if sink(Sample { stream: 0, index: rows + k, time: t, values: &values, more: k + 1 < n }).is_break() {
                return Ok(Read { samples: rows + k + 1, clock, cut: None });
            }
        }
        rows += n;
    }
    Ok(Read { samples: rows, clock, cut: None })
}

/// The streaming monitor (`Spec.online()`): one sample per step.
#[pyclass(module = "stlc._native", frozen)]
struct Online {
    inner: std::sync::Mutex<Option<Session>>,
    states: Vec<String>,
    pushed: std::sync::atomic::AtomicUsize,
}

#[pymethods]
impl Online {
    /// The model's states, in the order `push` takes them.
    #[getter]
    fn states(&self) -> Vec<String> {
        self.states.clone()
    }

    /// Push one sample (a value per state, in the model's order); returns the
    /// steps it decided as `(step, robustness, satisfied)`.
    fn push(&self, py: Python<'_>, values: Vec<f64>) -> PyResult<Vec<(usize, f64, bool)>> {
        guarded(py, || {
            if values.len() != self.states.len() {
                return Err(value_error(format!("{} values for {} states ({})", values.len(), self.states.len(), self.states.join(", "))));
            }
            let k = self.pushed.load(Ordering::Relaxed);
            if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Failure::from(not_a_sample(&self.states[i], k, *v)));
            }
            let mut guard = self.inner.lock().map_err(|_| value_error("the monitor was poisoned by an earlier error"))?;
            let session = guard.as_mut().ok_or_else(|| value_error("the monitor is finished"))?;
            let mut decided = Vec::new();
            session.push(&values, &mut |s| decided.push((s.step, s.robustness, s.satisfied)));
            session.flush(&mut |s| decided.push((s.step, s.robustness, s.satisfied)));
            self.pushed.store(k + 1, Ordering::Relaxed);
            Ok(decided)
        })
    }

    /// Push a chunk of samples, one float64 array per state (in the model's
    /// order, all of one length), without the GIL; returns the steps it
    /// decided as three arrays: step, robustness, satisfied.
    #[allow(clippy::type_complexity)]
    fn push_columns<'py>(&self, py: Python<'py>, columns: Vec<PyReadonlyArray1<'py, f64>>) -> PyResult<(Bound<'py, PyArray1<u64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>)> {
        let slices: Vec<&[f64]> = columns.iter().map(|c| c.as_slice()).collect::<std::result::Result<_, _>>().map_err(|_| PyValueError::new_err("columns must be contiguous"))?;
        let out = py.detach(|| {
            guarded_detached(|| {
                if slices.len() != self.states.len() {
                    return Err(value_error(format!("{} columns for {} states ({})", slices.len(), self.states.len(), self.states.join(", "))));
                }
                let n = slices.first().map_or(0, |c| c.len());
                if let Some((i, c)) = slices.iter().enumerate().find(|(_, c)| c.len() != n) {
                    return Err(value_error(format!("`{}` has {} values, `{}` {n}", self.states[i], c.len(), self.states[0])));
                }
                let first = self.pushed.load(Ordering::Relaxed);
                for (i, c) in slices.iter().enumerate() {
                    if let Some((k, v)) = c.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                        return Err(Failure::from(not_a_sample(&self.states[i], first + k, *v)));
                    }
                }
                let mut guard = self.inner.lock().map_err(|_| value_error("the monitor was poisoned by an earlier error"))?;
                let session = guard.as_mut().ok_or_else(|| value_error("the monitor is finished"))?;
                let (mut steps, mut robustness, mut satisfied) = (Vec::new(), Vec::new(), Vec::new());
                let mut take = |s: Step| {
                    steps.push(s.step as u64);
                    robustness.push(s.robustness);
                    satisfied.push(s.satisfied);
                };
                let mut row = vec![0.0; slices.len()];
                for k in 0..n {
                    for (v, c) in row.iter_mut().zip(&slices) {
                        *v = c[k];
                    }
                    session.push(&row, &mut take);
                }
                session.flush(&mut take);
                self.pushed.store(first + n, Ordering::Relaxed);
                Ok((steps, robustness, satisfied))
            })
        });
        let (steps, robustness, satisfied) = out.map_err(|f| failure_to_py(py, f))?;
        Ok((PyArray1::from_vec(py, steps), PyArray1::from_vec(py, robustness), PyArray1::from_vec(py, satisfied)))
    }

    /// End the stream: the report as JSON (steps whose windows reach past the
    /// end stay undecided).
    fn finish(&self, py: Python<'_>) -> PyResult<String> {
        guarded(py, || {
            let mut guard = self.inner.lock().map_err(|_| value_error("the monitor was poisoned by an earlier error"))?;
            let session = guard.take().ok_or_else(|| value_error("the monitor is finished"))?;
            Ok(stlc::emit::report::monitor_json(&session.finish()))
        })
    }
}

/// Every code stlc reports, as `(code, rule, description)`.
#[pyfunction]
fn error_codes() -> Vec<(String, String, String)> {
    codes::ALL.iter().map(|c| (c.code.0.to_string(), c.rule.to_string(), c.summary.to_string())).collect()
}

/// An `StlError` for a problem the Python layer finds in data (`code` one of
/// stlc's, e.g. "E0501"), rendered like every other.
#[pyfunction]
#[pyo3(signature = (code, message, help = None))]
fn make_error(py: Python<'_>, code: &str, message: &str, help: Option<&str>) -> PyResult<Py<PyAny>> {
    let Some(info) = codes::ALL.iter().find(|c| c.code.0 == code) else {
        return Err(PyValueError::new_err(format!("{code:?} is not an stlc code")));
    };
    let mut d = Diagnostic::unlocated(info.code, message);
    if let Some(h) = help {
        d = d.help(h);
    }
    Ok(stl_error(py, &[d], None).into_value(py).into_any())
}

/// The names every option of a closed set takes, from the library's own
/// enums (the Python API checks its arguments against them).
#[pyfunction]
fn choices() -> std::collections::HashMap<&'static str, Vec<&'static str>> {
    use stlc::milp::solve::Backend;
    std::collections::HashMap::from([
        ("mode", Mode::ALL.map(Mode::name).to_vec()),
        ("objective", Objective::NAMES.to_vec()),
        ("solver", Backend::ALL.map(Backend::name).to_vec()),
        ("form", stlc::lower::Form::ALL.map(stlc::lower::Form::name).to_vec()),
        ("resample", Method::ALL.map(Method::name).to_vec()),
        ("tail", Tail::ALL.map(Tail::name).to_vec()),
        ("time_source", stlc::logs::bag::TimeSource::ALL.map(stlc::logs::bag::TimeSource::name).to_vec()),
    ])
}

/// The columns of the fleet table, as `stlc monitor --format csv` writes them.
#[pyfunction]
fn fleet_columns() -> Vec<&'static str> {
    stlc::emit::fleet::COLUMNS.to_vec()
}

/// Whether this build has HiGHS.
#[pyfunction]
fn has_highs() -> bool {
    stlc::milp::solve::Backend::Highs.is_available()
}

/// What the log at `path` holds, as `stlc inspect --format json` prints it:
/// a bag's topics (type, messages, rate, numeric fields), or a log's rows and
/// columns. `msg_path`/`ros_distro` as for `Program.monitor_file`.
#[pyfunction]
#[pyo3(signature = (path, msg_path = Vec::new(), ros_distro = None))]
fn inspect(py: Python<'_>, path: String, msg_path: Vec<String>, ros_distro: Option<String>) -> PyResult<String> {
    let out = py.detach(|| {
        guarded_detached(|| {
            let definitions = read_options("log", &msg_path, ros_distro)?.definitions;
            let log = stlc::logs::Log::open(&path, None, &Disk)?;
            Ok(match log.inspect(&definitions, &Disk)? {
                stlc::logs::open::Contents::Log(info) => stlc::emit::inspect::log_json(&path, &info),
                stlc::logs::open::Contents::Bag { topics, .. } => stlc::emit::inspect::json(&path, &topics),
            })
        })
    });
    out.map_err(|f| failure_to_py(py, f))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("StlError", m.py().get_type::<StlError>())?;
    m.add_class::<Program>()?;
    m.add_class::<Online>()?;
    m.add_function(wrap_pyfunction!(error_codes, m)?)?;
    m.add_function(wrap_pyfunction!(has_highs, m)?)?;
    m.add_function(wrap_pyfunction!(make_error, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(choices, m)?)?;
    m.add_function(wrap_pyfunction!(fleet_columns, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
