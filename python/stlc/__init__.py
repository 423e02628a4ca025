"""stlc from Python: check, split, monitor and synthesise Signal Temporal Logic
specifications written in stlc's `.stl` language.

    import stlc
    program = stlc.load("specs/robot_monitoring.stl")
    spec = program.spec()                       # the only spec, or spec("name")
    spec.check()["conjuncts"]                   # classes, complete intervals, L
    result = spec.monitor({"x": xs, "y": ys})   # numpy, pandas, Polars, pyarrow
    result.robustness                           # one value per step, NaN if undecided
    run = spec.synthesize(mode="modular")       # states and inputs as numpy arrays

Every problem stlc reports is raised as `StlError`, with the code, message,
file, line and column of the first error and the text the command line prints.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import StlError, __version__, has_highs

__all__ = [
    "StlError",
    "Program",
    "Model",
    "Spec",
    "MonitorResult",
    "OnlineMonitor",
    "Step",
    "Steps",
    "Synthesis",
    "load",
    "parse",
    "from_stlpy",
    "monitor_fleet",
    "inspect",
    "has_highs",
    "error_codes",
    "__version__",
]

Kappa = Union[None, str, Sequence[float]]


def parse(text: Union[str, bytes], name: str = "<string>") -> "Program":
    """Parse and check `.stl` source text; `name` is the file name errors show.

    Raises `StlError` with every error of the file."""
    if not isinstance(text, (str, bytes)):
        raise TypeError(f"text: expected str or bytes, got {type(text).__name__}")
    if not isinstance(name, str):
        raise TypeError(f"name: expected str, got {type(name).__name__}")
    return Program(_native.Program.parse(text, name))


def load(path: Union[str, "os.PathLike[str]"]) -> "Program":
    """Read, parse and check a `.stl` file.

    A file that cannot be read is an `StlError` with code E0602, like the
    command line's."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path: expected a path, got {type(path).__name__}")
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            # One byte past stlc's source limit, so that an oversized file is its error.
            text = f.read(64 * 1024 * 1024 + 1)
    except OSError as e:
        raise _io_error(f"cannot read `{path}`: {e.strerror or e}") from None
    return Program(_native.Program.parse(text, path))


def inspect(path: Union[str, "os.PathLike[str]"], msg_path: Sequence[str] = (), ros_distro: Optional[str] = None) -> Dict[str, Any]:
    """What the log at `path` holds, as `stlc inspect --format json` says it:
    a bag's topics (message type, count, rate, every numeric field path ready
    for `map`), or a log's rows and columns. `msg_path`: directories of `.msg`
    files for a bag without definitions; `ros_distro`: the distribution that
    recorded it."""
    return json.loads(_native.inspect(os.fspath(path), [os.fspath(p) for p in msg_path], ros_distro))


def error_codes() -> List[Tuple[str, str, str]]:
    """Every diagnostic code stlc reports: (code, rule, what it means)."""
    return _native.error_codes()


def _io_error(message: str) -> StlError:
    return _native.make_error("E0602", message)


@dataclass(frozen=True)
class Model:
    """A model of the file: its states, inputs (name, lo, hi) and step in seconds."""

    name: str
    states: Tuple[str, ...]
    inputs: Tuple[Tuple[str, float, float], ...]
    step: Optional[float]


class Program:
    """A `.stl` file, parsed and checked without errors."""

    def __init__(self, native: "_native.Program"):
        self._native = native

    @property
    def name(self) -> str:
        """The file name diagnostics show."""
        return self._native.name

    @property
    def source(self) -> str:
        """The source text."""
        return self._native.source

    @property
    def specs(self) -> List["Spec"]:
        """Every spec, in file order."""
        return [Spec(self, n) for n in self._native.specs()]

    @property
    def models(self) -> List[str]:
        """Every model's name, in file order."""
        return list(self._native.models())

    def spec(self, name: Optional[str] = None) -> "Spec":
        """The spec called `name`, or the only one (E0403 when there are several
        and no name is given; the error lists them)."""
        if name is not None and not isinstance(name, str):
            raise TypeError(f"name: expected str, got {type(name).__name__}")
        self._native.model_of(name)  # raises StlError for an unknown spec
        if name is None:
            name = self._native.specs()[0]
        return Spec(self, name)

    def __repr__(self) -> str:
        return f"<stlc.Program {self.name!r}: specs {', '.join(self._native.specs())}>"


class Spec:
    """One spec of a program, and everything stlc does with it."""

    def __init__(self, program: Program, name: str):
        self.program = program
        self.name = name

    @property
    def _n(self) -> "_native.Program":
        return self.program._native

    @property
    def model(self) -> Model:
        """The spec's model."""
        name, states, inputs, step = self._n.model_of(self.name)
        return Model(name, tuple(states), tuple(tuple(i) for i in inputs), step)

    def __repr__(self) -> str:
        return f"<stlc.Spec {self.name!r} for model {self.model.name!r}>"

    # ------------------------------------------------------------ front end

    def check(self) -> Dict[str, Any]:
        """`stlc check`'s summary: the conjuncts with their class (safety,
        progress, target, general), interval, window and complete interval, the
        horizon L (`length`), whether the spec is in the fragment, its declared
        split, the model's states and inputs."""
        return json.loads(self._n.summary(self.name))

    def split(self, kappa: Kappa = None, tau: Optional[Sequence[float]] = None, form: str = "complete", emit: str = "json") -> Any:
        """The split of the spec: over `kappa` (split points, `"auto"` to choose
        them, None for the file's `split` declaration) and `tau`. `form` is
        "complete" (non-overlapping complete intervals, what synthesis solves) or
        "syntactic"; `emit` "json" (a dict), "yaml", "text" (`.stl` text) or
        "svg" (the timeline)."""
        _check_choice("form", form, _CHOICES["form"])
        _check_choice("emit", emit, ("json", "yaml", "text", "svg"))
        text = self._n.split(self.name, _kappa(kappa), _numbers("tau", tau), form, emit)
        return json.loads(text) if emit == "json" else text

    def milp(self, format: str = "lp", segment: Optional[int] = None, start: Optional[Sequence[float]] = None, objective: str = "effort", weight: float = 1.0, kappa: Kappa = None, tau: Optional[Sequence[float]] = None) -> str:
        """The MILP stlc solves, as CPLEX LP (`format="lp"`) or free MPS ("mps"),
        for any other solver: the monolithic one, or that of `segment` (1-based)
        of the complete split from `start` (default: the model's `init`)."""
        _check_choice("format", format, ("lp", "mps"))
        if segment is not None and (not isinstance(segment, int) or isinstance(segment, bool)):
            raise TypeError(f"segment: expected int, got {type(segment).__name__}")
        return self._n.milp(self.name, format, segment, _numbers("start", start), objective, float(weight), _kappa(kappa), _numbers("tau", tau))

    def compile(self, out_dir: Union[str, "os.PathLike[str]"], objective: str = "effort", weight: float = 1.0, kappa: Kappa = None, tau: Optional[Sequence[float]] = None) -> List[str]:
        """Write every artifact `stlc compile` builds for this spec (the split,
        the MILP as LP and MPS, monitors in Rust and C, the summary, a manifest
        with hashes) into `out_dir`; returns the paths written. Files whose
        content is unchanged are left alone."""
        artifacts, _warnings = self._n.artifacts(self.name, objective, float(weight), _kappa(kappa), _numbers("tau", tau))
        root = os.fspath(out_dir)
        changed = []
        written = []
        for rel, _kind, text in artifacts:
            path = os.path.join(root, rel)
            written.append(path)
            try:
                with open(path, encoding="utf-8", newline="") as f:
                    if f.read() == text:
                        continue
            except OSError:
                pass
            changed.append((path, text))
        _write_all(changed)
        return written

    # ------------------------------------------------------------ monitoring

    def monitor(
        self,
        data: Any,
        time: Optional[str] = None,
        dt: Optional[float] = None,
        map: Union[None, str, Mapping[str, str]] = None,
        resample: str = "hold",
        max_gap: float = 10.0,
        tail: str = "undecided",
        kappa: Kappa = None,
        tau: Optional[Sequence[float]] = None,
        log: str = "<data>",
        time_source: str = "log",
        msg_path: Sequence[str] = (),
        ros_distro: Optional[str] = None,
    ) -> "MonitorResult":
        """Monitor a recorded trace, as `stlc monitor` does.

        `data`: the path of a log file, read by the readers `stlc monitor`
        uses (CSV, JSON Lines, Parquet, Arrow IPC, a ROS 2 bag: `.mcap`, `.db3`
        or a rosbag2 directory, its states mapped to message paths such as
        `/odom.pose.pose.position.x`, on the grid of step `dt` without `time`),
        or a dict of 1-D arrays (or lists), a pandas or Polars DataFrame, a
        pyarrow Table, RecordBatch or RecordBatchReader, or anything with the
        Arrow PyCapsule interface (`__arrow_c_stream__`); float64 columns are
        read without a copy. Each state is read from the column `map` names
        (`{"x": "pose.x"}` or `"x=pose.x,y=pose.y"`: dotted paths go into struct
        columns), else from the column of its own name. With `time` (the time
        column: seconds, or timestamps) the samples are put on the grid of step
        `dt` (default: the model's `step`), held (`resample="hold"`) or
        interpolated ("linear"); a gap longer than `max_gap` steps ends the
        monitored part. Without `time`, row k is step k. A null, NaN or
        non-numeric value is an `StlError` E0501 naming row and column.

        `tail`: steps whose windows reach past the end stay "undecided" (NaN) or
        are decided on cut windows ("truncate"). `kappa`/`tau` monitor the
        complete split as well (per-segment verdicts). `log` names the trace in
        `MonitorResult.fleet_row` (a file: its path). For a bag, `time_source`
        "log" (the recorder's time) or "header" (each message's
        `header.stamp`); `msg_path` directories of `.msg` files and
        `ros_distro` the distribution, for a bag without definitions."""
        _check_choice("resample", resample, _CHOICES["resample"])
        _check_choice("tail", tail, _CHOICES["tail"])
        if time is not None and not isinstance(time, str):
            raise TypeError(f"time: expected a column name, got {type(time).__name__}")
        dt = _number("dt", dt)
        max_gap = _number("max_gap", max_gap)
        states = self.model.states
        fields = _fields(states, map)
        if not isinstance(log, str):
            raise TypeError(f"log: expected str, got {type(log).__name__}")
        args = dict(spec=self.name, dt=dt, resample=resample, max_gap=max_gap, tail=tail, kappa=_kappa(kappa), tau=_numbers("tau", tau), log=log)
        if isinstance(data, (str, os.PathLike)):
            del args["log"]
            mapping = ",".join(f"{s}={f}" for s, f in zip(states, fields))
            _check_choice("time_source", time_source, _CHOICES["time_source"])
            out = self._n.monitor_file(os.fspath(data), map=mapping, time=time, time_source=time_source,
                                       msg_path=[os.fspath(p) for p in msg_path], ros_distro=ros_distro, **args)
        elif isinstance(data, Mapping):
            columns = [_column(data, f, f"data[{f!r}]") for f in fields]
            clock = "seconds"
            times = None
            if time is not None:
                times, clock = _time_column(data, time)
            out = self._n.monitor_columns(columns, list(fields), time=times, clock=clock, time_name=time, **args)
        elif hasattr(data, "__arrow_c_stream__") or hasattr(data, "__arrow_c_array__"):
            out = self._n.monitor_arrow(data, list(fields), time=time, **args)
        elif _is_pandas(data):
            # pandas without the Arrow PyCapsule interface (before 2.2).
            names = set(fields) | ({time} if time else set())
            return self.monitor({c: data[c] for c in data.columns if c in names}, time, dt, map, resample, max_gap, tail, kappa, tau, log)
        else:
            raise TypeError(
                "data: expected a dict of arrays, a pandas or Polars DataFrame, or a pyarrow "
                f"Table, RecordBatch or RecordBatchReader; got {type(data).__name__}"
            )
        report, rob, verdicts, row = out
        return MonitorResult(json.loads(report), rob, verdicts, json.loads(row))

    def online(self, kappa: Kappa = None, tau: Optional[Sequence[float]] = None) -> "OnlineMonitor":
        """The streaming monitor: `update(x=…, y=…)` one sample per step; each
        call returns the steps it decided."""
        return OnlineMonitor(self._n.online(self.name, _kappa(kappa), _numbers("tau", tau)))

    # ------------------------------------------------------------ synthesis

    def synthesize(
        self,
        mode: str = "modular",
        solver: Optional[str] = None,
        objective: str = "effort",
        weight: float = 1.0,
        time_limit: float = 60.0,
        kappa: Kappa = None,
        tau: Optional[Sequence[float]] = None,
        warm_start: bool = False,
    ) -> "Synthesis":
        """Synthesise a trajectory of the model that satisfies the spec, as
        `stlc synth` does: `mode` "modular" (segment by segment over the
        complete split, with backtracking), "algorithm1" (the paper's, greedy)
        or "monolithic" (one MILP); `solver` "highs" (when built with it) or
        "microlp"; `objective` "effort" (Σ|u| − weight·ρ), "robustness" or
        "feasibility"; `time_limit` seconds per MILP. Without `kappa` (and no
        `split` in the file) the split is chosen automatically and made coarser
        where it fails. A spec outside the fragment whose top-level
        disjunctions make specs in it is solved through those alternatives, in
        order, each over an automatic split (without `kappa` and `tau`).

        The GIL is released while solving; Ctrl-C raises KeyboardInterrupt at
        once and no further MILP starts (a MILP already in the solver ends, or
        reaches `time_limit`, on its own thread, its result dropped: neither
        solver takes an interrupt mid-solve). Every trajectory is checked against the original formula before it
        is reported satisfying."""
        _check_choice("mode", mode, _CHOICES["mode"])
        _check_choice("objective", objective, _CHOICES["objective"])
        if solver is not None:
            _check_choice("solver", solver, _CHOICES["solver"])
        time_limit = _number("time_limit", time_limit)
        outcome, message, rho, value, states, inputs, stats = self._n.synthesize(
            self.name, mode, solver, objective, float(weight), time_limit, _kappa(kappa), _numbers("tau", tau), bool(warm_start)
        )
        return Synthesis(outcome, message, rho, value, states, inputs, json.loads(stats), self.model)


@dataclass(frozen=True)
class Step:
    """A decided step of the streaming monitor."""

    step: int
    robustness: float
    satisfied: bool


@dataclass(frozen=True)
class Steps:
    """The steps a chunk of samples decided (`OnlineMonitor.update` with
    arrays): one entry per step, oldest first."""

    #: The step numbers.
    step: np.ndarray
    #: Robustness at each.
    robustness: np.ndarray
    #: The verdict at each.
    satisfied: np.ndarray

    def __len__(self) -> int:
        return len(self.step)

    def __iter__(self) -> Iterable[Step]:
        return (Step(int(k), float(r), bool(s)) for k, r, s in zip(self.step, self.robustness, self.satisfied))


class OnlineMonitor:
    """The streaming monitor of one spec (`Spec.online()`)."""

    def __init__(self, native: "_native.Online"):
        self._native = native
        self.states: Tuple[str, ...] = tuple(native.states)

    def update(self, **values: Any) -> Union[List[Step], "Steps"]:
        """Push the next sample, one keyword per state (`update(x=1.0, y=2.0)`);
        returns the steps it decided, oldest first. Given arrays (or lists,
        pandas or Polars columns) of equal length, one per state, it pushes
        them all as consecutive samples, without the GIL, and returns the
        decided steps as `Steps` (arrays; iterating gives `Step`s): the same
        values as pushing the samples one by one, or as one `Spec.monitor`
        call on the whole trace."""
        missing = [s for s in self.states if s not in values]
        unknown = [k for k in values if k not in self.states]
        if unknown:
            raise TypeError(f"update() got values for {', '.join(unknown)}, which are not states (the states are {', '.join(self.states)})")
        if missing:
            raise TypeError(f"update() is missing a value for {', '.join(missing)}")
        if any(np.ndim(values[s]) > 0 for s in self.states):
            columns = [_column(values, s, s) for s in self.states]
            step, robustness, satisfied = self._native.push_columns(columns)
            return Steps(step, robustness, satisfied)
        return self.push([values[s] for s in self.states])

    def push(self, values: Sequence[float]) -> List[Step]:
        """Push the next sample as a sequence in the model's state order."""
        try:
            row = [float(v) for v in values]
        except (TypeError, ValueError):
            raise TypeError("values: a sequence of numbers, one per state") from None
        return [Step(k, r, s) for k, r, s in self._native.push(row)]

    def finish(self) -> Dict[str, Any]:
        """End the stream; the report (as `MonitorResult.report`)."""
        return json.loads(self._native.finish())


class MonitorResult:
    """What `Spec.monitor` found: the report `stlc monitor --format json` prints
    (`report`), and the signal step by step."""

    def __init__(self, report: Dict[str, Any], robustness: np.ndarray, verdicts: np.ndarray, fleet_row: Dict[str, Any]):
        self.report = report
        #: This trace's row of a fleet report (`stlc monitor --fleet --format json`'s `logs`).
        self.fleet_row = fleet_row
        #: Robustness at every step (NaN where undecided).
        self.robustness: np.ndarray = robustness
        #: Verdict at every step: 1 satisfied, 0 violated, -1 undecided.
        self.verdicts: np.ndarray = verdicts

    @property
    def verdict(self) -> str:
        """"satisfied", "violated" or "undecided" (at step 0)."""
        return self.report["verdict"]

    @property
    def satisfied(self) -> Optional[bool]:
        """The verdict at step 0 as a bool; None when undecided."""
        return {"satisfied": True, "violated": False}.get(self.verdict)

    @property
    def conjuncts(self) -> List[Dict[str, Any]]:
        """Per conjunct: class, formula, robustness, verdict, first violation."""
        return self.report["conjuncts"]

    @property
    def segments(self) -> List[Dict[str, Any]]:
        """Per segment of the split (with kappa= or a declared split)."""
        return self.report["segments"]

    @property
    def first_violation(self) -> Optional[Dict[str, Any]]:
        """The violated conjunct to look at first, with the step (and log time)
        where it fails when it is a G: `{"conjunct", "formula", "step", "time"}`."""
        failing = [(i, c) for i, c in enumerate(self.conjuncts) if c["verdict"] == "violated"]
        if not failing:
            return None
        stepped = [(c["first_violation"], i) for i, c in failing if c["first_violation"] is not None]
        i = min(stepped)[1] if stepped else failing[0][0]
        c = self.conjuncts[i]
        k = c["first_violation"]
        return {"conjunct": i, "formula": c["formula"], "step": k, "time": None if k is None else self.time_of(k)}

    @property
    def times(self) -> Optional[np.ndarray]:
        """The log time of every step, for a trace with a time column."""
        t = self.report.get("time")
        if t is None:
            return None
        return t["t0"] + np.arange(len(self.robustness)) * t["dt"]

    def time_of(self, step: int) -> Optional[float]:
        """The log time of `step`, for a trace with a time column."""
        t = self.report.get("time")
        return None if t is None else t["t0"] + step * t["dt"]

    def __repr__(self) -> str:
        return f"<stlc.MonitorResult {self.verdict}, robustness {self.report['robustness']}, {len(self.robustness)} steps>"


class Synthesis:
    """What `Spec.synthesize` produced."""

    def __init__(self, outcome: str, message: str, robustness: Optional[float], objective: Optional[float], states: Optional[np.ndarray], inputs: Optional[np.ndarray], stats: Dict[str, Any], model: Model):
        #: "satisfied", "infeasible", "timeout", "target_not_met", "round_off", "check_failed" or "error".
        self.outcome = outcome
        self.message = message
        #: ρ of the spec on the trajectory.
        self.robustness = robustness
        self.objective = objective
        #: x_0 … x_L, one row per step (None without a trajectory).
        self.states: Optional[np.ndarray] = states
        #: u_0 … u_{L−1}.
        self.inputs: Optional[np.ndarray] = inputs
        #: `stlc synth --stats`: the split, every MILP solved (binaries, rows, seconds, status), coarsenings.
        self.stats = stats
        self.model = model

    @property
    def satisfied(self) -> bool:
        """The run found a trajectory that satisfies the spec exactly."""
        return self.outcome == "satisfied"

    @property
    def problems(self) -> List[Dict[str, Any]]:
        """Every MILP solved, in order, with its size, time and status."""
        return self.stats.get("problems", [])

    def trajectory(self) -> Dict[str, np.ndarray]:
        """The trajectory as columns by state and input name (inputs padded with
        NaN at the last step), ready for `Spec.monitor` or a DataFrame."""
        if self.states is None or self.inputs is None:
            raise ValueError(f"no trajectory: the run ended {self.outcome}: {self.message}")
        out = {s: self.states[:, i] for i, s in enumerate(self.model.states)}
        for j, (name, _, _) in enumerate(self.model.inputs):
            u = np.full(len(self.states), np.nan)
            u[: len(self.inputs)] = self.inputs[:, j]
            out[name] = u
        return out

    def __repr__(self) -> str:
        return f"<stlc.Synthesis {self.outcome}, robustness {self.robustness}, {len(self.problems)} MILP(s)>"


def from_stlpy(
    formula: Any,
    system: Any,
    x0: Sequence[float],
    u_bounds: Tuple[Any, Any],
    state_bounds: Optional[Tuple[Sequence[float], Sequence[float]]] = None,
    states: Optional[Sequence[str]] = None,
    inputs: Optional[Sequence[str]] = None,
    name: str = "stlpy",
) -> Spec:
    """An stlpy formula (`LinearPredicate`s under `&`, `|`, `always`,
    `eventually`, `until`) over an stlpy `LinearSystem`, as an stlc spec.

    `x0` is the initial state; `u_bounds` the inputs' (lo, hi), numbers or one
    per input (stlpy's `AddControlBounds`); `state_bounds` optional (lo, hi)
    per state (`AddStateBounds`). States are named `states` (default x0, x1,
    …), inputs `inputs` (u0, …). `Spec.program.source` is the `.stl` text.
    stlpy's until excludes the switching step, stlc's includes it: the
    translation writes `(a | b) U[0,T] b`, equal in the boolean semantics."""
    from .stlpy import stl_text

    text = stl_text(formula, system, x0, u_bounds, state_bounds, states, inputs, name=name)
    return parse(text, name=f"<stlpy {name}>").spec(name)


#: The fleet table's columns, as the command line's CSV report has them.
_FLEET_COLUMNS = tuple(_native.fleet_columns())


def _fleet_rows(results: Iterable[Tuple[str, Union["MonitorResult", StlError]]]) -> Dict[str, list]:
    """Fleet-report columns (those of `stlc monitor --format csv` on a fleet)
    from (log, result or error) pairs."""
    cols: Dict[str, list] = {c: [] for c in _FLEET_COLUMNS}
    for log, r in results:
        if isinstance(r, MonitorResult):
            row = dict(r.fleet_row)
        else:
            row = {"log": log, "status": "unreadable", "robustness": None, "conjunct": None, "first_violation": None,
                   "first_violation_time": None, "samples": 0, "rows": 0, "gap": None, "error": f"{r.code}: {r.message}"}
        gap = row.get("gap") or {}
        values = dict(row, verdict=row["status"], gap_from=gap.get("from"), gap_to=gap.get("to"))
        for c in _FLEET_COLUMNS:
            cols[c].append(values.get(c))
    return cols


def monitor_fleet(
    data: Any,
    spec: Union[Spec, str, "os.PathLike[str]"],
    by: str = "log",
    time: Optional[str] = None,
    dt: Optional[float] = None,
    map: Union[None, str, Mapping[str, str]] = None,
    resample: str = "hold",
    max_gap: float = 10.0,
    tail: str = "undecided",
) -> Any:
    """Monitor every log of a fleet held in one table: the rows of each value
    of column `by`, in their order, are one log. Returns one row per log, the
    columns of `stlc monitor`'s fleet report (log, verdict, robustness,
    first_violation, first_violation_time, conjunct, samples, rows, gap_from,
    gap_to, error), as a pyarrow Table (a Polars DataFrame for Polars input),
    logs sorted by name. A log that cannot be read is a row with its error,
    not an exception. `spec` is a `Spec` or the path of a `.stl` file with one
    spec."""
    import pyarrow as pa
    import pyarrow.compute as pc

    if not isinstance(spec, Spec):
        spec = load(spec).spec()
    is_polars = type(data).__module__.startswith("polars")
    table = data.to_arrow() if is_polars else (data if isinstance(data, pa.Table) else pa.table(data))
    if by not in table.column_names:
        raise _missing_column(by, {c: None for c in table.column_names})
    keys = table.column(by)
    if keys.null_count:
        raise _trace_error(f"column `{by}`: null (every row needs its log)")
    names = np.asarray(pc.cast(keys, pa.string()).to_numpy(zero_copy_only=False), dtype=object)
    logs, inverse = np.unique(names, return_inverse=True)
    order = np.argsort(inverse, kind="stable")
    bounds = np.concatenate([[0], np.cumsum(np.bincount(inverse, minlength=len(logs)))])
    rest = table.drop_columns([by])
    results = []
    for i, log in enumerate(logs):
        part = rest.take(pa.array(order[bounds[i]:bounds[i + 1]]))
        try:
            results.append((str(log), spec.monitor(part, time=time, dt=dt, map=map, resample=resample, max_gap=max_gap, tail=tail, log=str(log))))
        except StlError as e:
            results.append((str(log), e))
    cols = _fleet_rows(results)
    types = {"log": pa.string(), "verdict": pa.string(), "robustness": pa.float64(), "first_violation": pa.int64(), "first_violation_time": pa.float64(),
             "conjunct": pa.string(), "samples": pa.int64(), "rows": pa.int64(), "gap_from": pa.float64(), "gap_to": pa.float64(), "error": pa.string()}
    out = pa.table({c: pa.array(cols[c], type=types[c]) for c in _FLEET_COLUMNS})
    if is_polars:
        import polars as pl

        return pl.from_arrow(out)
    return out


def _write_all(files: Sequence[Tuple[str, str]]) -> None:
    """Write every `(path, text)` or none, as `stlc compile` does: each is
    staged in a temporary file beside its target, then all are renamed into
    place; if one fails, the files already replaced get their old content back
    and no temporary file is left."""
    staged = []
    try:
        for path, text in files:
            os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
            tmp = os.path.join(os.path.dirname(path) or ".", f".{os.path.basename(path)}.stlc-{os.getpid()}.tmp")
            with open(tmp, "w", encoding="utf-8", newline="") as f:
                f.write(text)
            staged.append((tmp, path))
    except OSError:
        for tmp, _ in staged:
            os.remove(tmp)
        raise
    replaced = []
    for i, (tmp, path) in enumerate(staged):
        try:
            old = None
            if os.path.isfile(path):
                with open(path, "rb") as f:
                    old = f.read()
            os.replace(tmp, path)
            replaced.append((path, old))
        except OSError:
            for t, _ in staged[i:]:
                if os.path.exists(t):
                    os.remove(t)
            for p, old in replaced:
                if old is None:
                    os.remove(p)
                else:
                    with open(p, "wb") as f:
                        f.write(old)
            raise


# ---------------------------------------------------------------- argument checks


#: The names each closed option takes, from stlc's own enums.
_CHOICES: Dict[str, Tuple[str, ...]] = {k: tuple(v) for k, v in _native.choices().items()}


def _check_choice(name: str, value: Any, choices: Tuple[str, ...]) -> None:
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected one of {', '.join(map(repr, choices))}, got {type(value).__name__}")
    if value not in choices:
        raise ValueError(f"{name}={value!r}: expected one of {', '.join(map(repr, choices))}")


def _number(name: str, value: Any) -> Optional[float]:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__}")
    return float(value)


def _numbers(name: str, values: Optional[Iterable[Any]]) -> Optional[List[float]]:
    if values is None:
        return None
    if isinstance(values, (str, bytes)):
        raise TypeError(f"{name}: expected a sequence of numbers, got {type(values).__name__}")
    try:
        return [_number(name, v) for v in values]  # type: ignore[misc]
    except TypeError:
        raise TypeError(f"{name}: expected a sequence of numbers") from None


def _kappa(kappa: Kappa) -> Union[None, str, List[float]]:
    if kappa is None:
        return None
    if isinstance(kappa, str):
        if kappa != "auto":
            raise ValueError(f"kappa={kappa!r}: a sequence of split points or 'auto'")
        return kappa
    return _numbers("kappa", kappa)


def _fields(states: Sequence[str], mapping: Union[None, str, Mapping[str, str]]) -> List[str]:
    """The column each state is read from."""
    fields = {s: s for s in states}
    if mapping is None:
        return list(fields.values())
    if isinstance(mapping, str):
        pairs = []
        for entry in filter(None, (e.strip() for e in mapping.split(","))):
            if "=" not in entry:
                raise ValueError(f"map: {entry!r}: expected STATE=FIELD, e.g. 'x=pose.x,y=pose.y'")
            state, col = entry.split("=", 1)
            pairs.append((state.strip(), col.strip()))
    elif isinstance(mapping, Mapping):
        pairs = list(mapping.items())
    else:
        raise TypeError(f"map: expected a dict or 'x=col,…', got {type(mapping).__name__}")
    for state, col in pairs:
        if state not in fields:
            raise ValueError(f"map: {state!r} is not a state of the model (the states are {', '.join(states)})")
        if not isinstance(col, str) or not col:
            raise ValueError(f"map: the column for {state!r} must be a non-empty string")
        fields[state] = col
    return list(fields.values())


def _column(data: Mapping[str, Any], name: str, label: str) -> np.ndarray:
    """`data[name]` as a contiguous float64 array (the array itself when it is one)."""
    if name not in data:
        raise _missing_column(name, data)
    raw = data[name]
    if hasattr(raw, "to_numpy") and not isinstance(raw, np.ndarray):
        raw = raw.to_numpy()
    a = np.asarray(raw)
    if a.ndim != 1:
        raise ValueError(f"{label}: expected a 1-D array, got shape {a.shape}")
    if a.dtype == object or not (np.issubdtype(a.dtype, np.number) or a.dtype == np.bool_):
        raise TypeError(f"{label}: expected numbers, got dtype {a.dtype}")
    if np.issubdtype(a.dtype, np.complexfloating):
        raise TypeError(f"{label}: expected real numbers, got dtype {a.dtype}")
    return np.ascontiguousarray(a, dtype=np.float64)


def _time_column(data: Mapping[str, Any], name: str) -> Tuple[np.ndarray, str]:
    if name not in data:
        raise _missing_column(name, data)
    raw = data[name]
    if getattr(getattr(raw, "dt", None), "tz", None) is not None:
        # A time-zone-aware pandas column: its instants, as UTC.
        raw = raw.dt.tz_convert("UTC").dt.tz_localize(None)
    if hasattr(raw, "to_numpy") and not isinstance(raw, np.ndarray):
        raw = raw.to_numpy()
    a = np.asarray(raw)
    if np.issubdtype(a.dtype, np.datetime64):
        if np.isnat(a).any():
            raise _trace_error(f"row {int(np.argmax(np.isnat(a))) + 1}, column `{name}`: null (a missing value is not a sample)")
        return np.ascontiguousarray(a.astype("datetime64[ns]").astype(np.int64) / 1e9), "timestamp"
    if np.issubdtype(a.dtype, np.timedelta64):
        return np.ascontiguousarray(a.astype("timedelta64[ns]").astype(np.int64) / 1e9), "seconds"
    return _column(data, name, f"data[{name!r}]"), "seconds"


def _trace_error(message: str, help: Optional[str] = None) -> StlError:
    return _native.make_error("E0501", message, help)


def _missing_column(name: str, data: Mapping[str, Any]) -> StlError:
    return _trace_error(f"no column `{name}` in the data", f"its columns are: {', '.join(map(str, data.keys()))}")


def _is_pandas(data: Any) -> bool:
    return type(data).__module__.startswith("pandas") and hasattr(data, "columns")
