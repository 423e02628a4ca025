"""Fleets on Spark: one log per group, monitored by stlc on the executors.

    import stlc.spark
    fn = stlc.spark.monitor("mission.stl", time="t", map="x=pose_x,y=pose_y")
    report = df.groupBy("log").applyInArrow(fn, stlc.spark.SCHEMA)      # Spark >= 4.0
    report = df.groupBy("log").applyInPandas(stlc.spark.monitor_pandas("mission.stl", …), stlc.spark.SCHEMA)

Each group is one log. Spark hands a group's rows over in no particular order:
with `time=` they are sorted by it (and put on the step grid); without, row k
of the group is step k, so use `time=` for anything but a one-partition test. The function carries the spec's source text, not a
compiled object: each executor parses it once per process. Every executor
needs this package installed, in the Python `PYSPARK_PYTHON` names. The rows returned are those of
`stlc.monitor_fleet` (the command line's fleet report), one per log.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Mapping, Optional, Union

__all__ = ["SCHEMA", "monitor", "monitor_pandas"]

#: The fleet report's schema, as Spark DDL.
SCHEMA = (
    "log string, verdict string, robustness double, first_violation bigint, first_violation_time double, "
    "conjunct string, samples bigint, rows bigint, gap_from double, gap_to double, error string"
)


def _source(spec: Any) -> tuple:
    """(text, name, spec name) of a Spec, a path, or `.stl` text."""
    from . import Spec

    if isinstance(spec, Spec):
        return spec.program.source, spec.program.name, spec.name
    if isinstance(spec, (str, os.PathLike)) and os.path.exists(os.fspath(spec)):
        with open(os.fspath(spec), encoding="utf-8") as f:
            return f.read(), os.fspath(spec), None
    if isinstance(spec, str):
        return spec, "<spec>", None
    raise TypeError(f"spec: expected an stlc.Spec, a path or .stl text, got {type(spec).__name__}")


class _Monitor:
    """A picklable function of one group's Arrow table (cloudpickle ships it)."""

    def __init__(self, spec: Any, by: str, options: dict):
        self.text, self.name, self.spec_name = _source(spec)
        self.by = by
        self.options = options
        self._spec = None

    def _compiled(self):
        if self._spec is None:
            from . import parse

            self._spec = parse(self.text, self.name).spec(self.spec_name)
        return self._spec

    def __getstate__(self):
        return {"text": self.text, "name": self.name, "spec_name": self.spec_name, "by": self.by, "options": self.options, "_spec": None}

    def __call__(self, table: Any) -> Any:
        from . import monitor_fleet

        time = self.options.get("time")
        if time is not None:
            # Spark hands a group's rows over in no particular order.
            table = table.sort_by([(time, "ascending")])
        return monitor_fleet(table, self._compiled(), by=self.by, **self.options)


def monitor(
    spec: Any,
    by: str = "log",
    time: Optional[str] = None,
    dt: Optional[float] = None,
    map: Union[None, str, Mapping[str, str]] = None,
    resample: str = "hold",
    max_gap: float = 10.0,
    tail: str = "undecided",
) -> Callable[[Any], Any]:
    """The function for `groupBy(by).applyInArrow(fn, SCHEMA)`: a pyarrow Table
    of one log (the `by` column included) to its fleet-report row."""
    import pyarrow as pa

    inner = _Monitor(spec, by, dict(time=time, dt=dt, map=map, resample=resample, max_gap=max_gap, tail=tail))

    # A function with type hints: Spark 4 reads them to tell the Table API
    # from the batch-iterator one.
    def fn(table: pa.Table) -> pa.Table:
        return inner(table)

    return fn


def monitor_pandas(spec: Any, by: str = "log", **options: Any) -> Callable[[Any], Any]:
    """The same for `groupBy(by).applyInPandas(fn, SCHEMA)` (Spark before 4.0):
    a pandas DataFrame of one log to a one-row DataFrame."""
    import pandas as pd
    import pyarrow as pa

    inner = monitor(spec, by=by, **options)

    def fn(frame: pd.DataFrame) -> pd.DataFrame:
        return inner(pa.Table.from_pandas(frame, preserve_index=False)).to_pandas()

    return fn
