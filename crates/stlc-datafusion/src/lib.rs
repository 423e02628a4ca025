//! stlc's monitor as Apache DataFusion window functions, so that a partitioned
//! dataset of logs is checked in SQL, on one machine or (with Ballista) many:
//!
//! ```sql
//! SELECT log, t, stl_robustness('mission.stl', 'mission', x, y)
//!     OVER (PARTITION BY log ORDER BY t) AS rho
//! FROM 'logs/*.parquet'
//! ```
//!
//! Each partition, in the `ORDER BY` order, is one trace whose row k is step k
//! (resample irregular logs first, e.g. with `stlc monitor --time`, or in SQL
//! with `date_bin`). `stl_robustness` gives the robustness of the spec at every
//! row, `stl_satisfied` its verdict; both are NULL where the spec's windows
//! reach past the partition's last row (undecided, as `stlc monitor` reports
//! them). The first two arguments are literals: the `.stl` file and the spec;
//! then one numeric column per state of the spec's model, in declaration order.

use std::collections::HashMap;
use std::sync::{Arc, LazyLock, Mutex};

use datafusion::arrow::array::{Array, ArrayRef, BooleanArray, Float64Array};
use datafusion::arrow::datatypes::{DataType, Field, FieldRef};
use datafusion::common::{exec_err, plan_err, Result, ScalarValue};
use datafusion::execution::context::SessionContext;
use datafusion::logical_expr::function::{PartitionEvaluatorArgs, WindowUDFFieldArgs};
use datafusion::logical_expr::{PartitionEvaluator, Signature, Volatility, WindowUDF, WindowUDFImpl};
use datafusion::physical_expr::expressions::Literal;
use stlc::check::Limits;
use stlc::ir::Formula;

/// What a function gives at each row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Output {
    Robustness,
    Satisfied,
}

/// `stl_robustness` or `stl_satisfied`.
#[derive(Debug, PartialEq, Eq, Hash)]
pub struct StlWindow {
    output: Output,
    signature: Signature,
}

impl StlWindow {
    fn new(output: Output) -> Self {
        StlWindow { output, signature: Signature::user_defined(Volatility::Immutable) }
    }
}

/// `stl_robustness(file, spec, state…)`: the spec's robustness at every row.
pub fn stl_robustness() -> WindowUDF {
    WindowUDF::from(StlWindow::new(Output::Robustness))
}

/// `stl_satisfied(file, spec, state…)`: whether the spec holds at every row.
pub fn stl_satisfied() -> WindowUDF {
    WindowUDF::from(StlWindow::new(Output::Satisfied))
}

/// Register both functions with `ctx`.
pub fn register(ctx: &SessionContext) {
    ctx.register_udwf(stl_robustness());
    ctx.register_udwf(stl_satisfied());
}

/// A checked spec: its formula and its model's states.
struct Monitor {
    formula: Formula,
    states: Vec<String>,
}

/// Specs already checked, by (file, spec): a dataset has many partitions, the
/// spec is checked once.
static SPECS: LazyLock<Mutex<HashMap<SpecKey, Arc<Monitor>>>> = LazyLock::new(Default::default);

/// A spec by its file and name.
type SpecKey = (String, String);

/// Check `file` and take its spec `name`, with stlc's own diagnostics as the error.
fn load(file: &str, name: &str) -> Result<Arc<Monitor>> {
    let key = (file.to_string(), name.to_string());
    if let Some(m) = SPECS.lock().unwrap_or_else(|p| p.into_inner()).get(&key) {
        return Ok(m.clone());
    }
    let bytes = match std::fs::read(file) {
        Ok(b) => b,
        Err(e) => return plan_err!("stl: cannot read `{file}`: {e}"),
    };
    let analysis = stlc::driver::analyse(&bytes, &Limits::default(), false);
    let Some(program) = analysis.program() else {
        let first = analysis.diagnostics.first().map(|d| format!("[{}] {}", d.code.0, d.message)).unwrap_or_default();
        return plan_err!("stl: `{file}` has errors: {first} (run `stlc check {file}`)");
    };
    let Some(spec) = program.spec(name) else {
        let names: Vec<&str> = program.specs.iter().map(|s| s.name.as_str()).collect();
        return plan_err!("stl: `{file}` has no spec `{name}` (specs: {})", names.join(", "));
    };
    let m = Arc::new(Monitor { formula: spec.formula.clone(), states: program.model_of(spec).states.clone() });
    SPECS.lock().unwrap_or_else(|p| p.into_inner()).insert(key, m.clone());
    Ok(m)
}

/// The string literal argument `i`.
fn literal(args: &PartitionEvaluatorArgs, i: usize, what: &str) -> Result<String> {
    let expr = args.input_exprs().get(i);
    match expr.and_then(|e| e.downcast_ref::<Literal>()).map(Literal::value) {
        Some(ScalarValue::Utf8(Some(s)) | ScalarValue::LargeUtf8(Some(s)) | ScalarValue::Utf8View(Some(s))) => Ok(s.clone()),
        _ => plan_err!("stl: argument {} must be a string literal: the {what}", i + 1),
    }
}

impl WindowUDFImpl for StlWindow {
    fn name(&self) -> &str {
        match self.output {
            Output::Robustness => "stl_robustness",
            Output::Satisfied => "stl_satisfied",
        }
    }

    fn signature(&self) -> &Signature {
        &self.signature
    }

    /// The file and spec as text, every state as a double.
    fn coerce_types(&self, types: &[DataType]) -> Result<Vec<DataType>> {
        if types.len() < 3 {
            return plan_err!("{}(file, spec, state, …): expected the .stl file, the spec and one column per state", self.name());
        }
        types
            .iter()
            .enumerate()
            .map(|(i, t)| match (i, t) {
                (0 | 1, DataType::Utf8 | DataType::LargeUtf8 | DataType::Utf8View) => Ok(DataType::Utf8),
                (0 | 1, other) => plan_err!("{}: argument {} is {other}, not the text of a file or spec name", self.name(), i + 1),
                (_, t) if t.is_numeric() || t.is_null() => Ok(DataType::Float64),
                (_, other) => plan_err!("{}: argument {} is {other}, not a number", self.name(), i + 1),
            })
            .collect()
    }

    fn partition_evaluator(&self, args: PartitionEvaluatorArgs) -> Result<Box<dyn PartitionEvaluator>> {
        let (file, spec) = (literal(&args, 0, ".stl file")?, literal(&args, 1, "spec's name")?);
        let monitor = load(&file, &spec)?;
        let given = args.input_exprs().len() - 2;
        if given != monitor.states.len() {
            return plan_err!("{}: spec `{spec}` has {} states ({}), given {given} columns", self.name(), monitor.states.len(), monitor.states.join(", "));
        }
        Ok(Box::new(Evaluator { monitor, output: self.output }))
    }

    fn field(&self, args: WindowUDFFieldArgs) -> Result<FieldRef> {
        let t = match self.output {
            Output::Robustness => DataType::Float64,
            Output::Satisfied => DataType::Boolean,
        };
        Ok(Arc::new(Field::new(args.name(), t, true)))
    }
}

/// One partition's monitor.
#[derive(Debug)]
struct Evaluator {
    monitor: Arc<Monitor>,
    output: Output,
}

impl std::fmt::Debug for Monitor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Monitor").field("states", &self.states).finish()
    }
}

impl PartitionEvaluator for Evaluator {
    /// The whole partition, through stlc's streaming monitor: besides the
    /// result column, memory for the spec's windows only (the offline
    /// monitor would hold a signal per formula node and row).
    fn evaluate_all(&mut self, values: &[ArrayRef], num_rows: usize) -> Result<ArrayRef> {
        let columns: Vec<&Float64Array> = match values[2..].iter().map(|v| v.as_any().downcast_ref::<Float64Array>()).collect::<Option<_>>() {
            Some(c) => c,
            None => return exec_err!("stl: the state columns were not coerced to doubles"),
        };
        let mut stream = stlc::monitor::stream::Stream::new(&self.monitor.formula);
        // Steps come decided in order, from 0.
        let (mut robustness, mut verdict) = (Vec::with_capacity(num_rows), Vec::with_capacity(num_rows));
        let mut take = |s: stlc::monitor::stream::Step| {
            robustness.push(s.robustness);
            verdict.push(s.satisfied);
        };
        let mut sample = vec![0.0; columns.len()];
        for k in 0..num_rows {
            for ((c, state), x) in columns.iter().zip(&self.monitor.states).zip(&mut sample) {
                if c.is_null(k) || !c.value(k).is_finite() {
                    return exec_err!("stl: row {} of the partition has no finite value for state `{state}`: a missing value is not a sample", k + 1);
                }
                *x = c.value(k);
            }
            stream.push(&sample, &mut take);
        }
        stream.flush(&mut take);
        // The rest are undecided: NULL.
        let decided = robustness.len();
        Ok(match self.output {
            Output::Robustness => Arc::new((0..num_rows).map(|k| (k < decided).then(|| robustness[k])).collect::<Float64Array>()),
            Output::Satisfied => Arc::new((0..num_rows).map(|k| (k < decided).then(|| verdict[k])).collect::<BooleanArray>()),
        })
    }
}
