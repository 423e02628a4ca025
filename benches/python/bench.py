#!/usr/bin/env python3
"""The Python package's speed, side by side with the command line and RTAMT.

    pip install ./python polars pandas pyarrow rtamt      # a release build of the package
    cargo build --release
    python3 benches/python/bench.py --stlc target/release/stlc [--rows 1000000]

Monitoring: the case-study mission (specs/robot_monitoring.stl) over a smooth
trajectory of `--rows` samples that stays in the room, as a Polars DataFrame,
a pandas DataFrame, a pyarrow Table and a dict of numpy arrays, through
`Spec.monitor` (end to end: the data handed over, the report and the
robustness signal back); the command line on the same samples as a CSV file
(whole process); the streaming monitor (`Spec.online().update`) fed the same
samples in chunks of 10^4 arrays; RTAMT 0.4.10's discrete-time offline monitor on the first
`--rtamt-rows` samples (it is ~500 times slower). Best of `--repeat` runs;
samples per second.

Synthesis: the case study's modular synthesis (its declared split, microlp,
the same solver in both) from Python (`Spec.synthesize`, in-process) and from the
command line (`stlc synth --solver microlp`, whole process), median of
`--repeat` runs each, and the ratio. Then stlpy's benchmark scenarios
(ReachAvoid, EitherOr, and NarrowPassage with HiGHS; stlpy 0.3.0, highspy)
from Python:
`stlc.from_stlpy(...).synthesize()` (modular where the formula is in the
fragment; `--stlpy-solver`, default microlp, the wheel's own solver; `highs`
with a wheel built with the `highs` feature) beside stlpy's own MICP encoding of the same problem solved by HiGHS
(benches/stlpy/suite.py's port of GurobiMICPSolver), in the same process; each
trajectory checked by stlpy's robustness. (benches/stlpy/suite.py compares the
two on one solver, HiGHS, through the CLI.)
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
MISSION = os.path.join(ROOT, "specs", "robot_monitoring.stl")

# The case study in RTAMT's syntax (the same regions and windows).
BOX = "((x >= {0}) and (x <= {1}) and (y >= {2}) and (y <= {3}))"
RTAMT_SPEC = (
    f"always[0:35](eventually[0:5]({BOX.format(1, 3, 4, 6)})) and "
    f"always[15:40](eventually[0:5]({BOX.format(5, 7, 4, 6)})) and "
    f"eventually[20:42](always[0:3]({BOX.format(5, 7, 1, 3)})) and "
    f"always[0:45]({BOX.format(0, 8, 0, 7)})"
)


def trajectory(n):
    k = np.arange(n, dtype=np.float64)
    return 4.0 + 3.5 * np.sin(k / 50.0), 3.5 + 3.0 * np.cos(k / 70.0)


def best(f, repeat):
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        f()
        times.append(time.perf_counter() - began)
    return min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stlc", default=os.path.join(ROOT, "target", "release", "stlc"))
    ap.add_argument("--rows", type=int, default=1_000_000)
    ap.add_argument("--rtamt-rows", type=int, default=10_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--stlpy-solver", default="microlp", choices=["microlp", "highs"])
    args = ap.parse_args()

    import stlc

    spec = stlc.load(MISSION).spec()
    x, y = trajectory(args.rows)
    print(f"monitoring {os.path.relpath(MISSION, ROOT)}, {args.rows} samples, best of {args.repeat}")
    print(f"{'input':<34} {'seconds':>8} {'M samples/s':>12}")
    kinds = {"dict of numpy arrays": {"x": x, "y": y}}
    try:
        import polars as pl

        kinds["Polars DataFrame"] = pl.DataFrame({"x": x, "y": y})
    except ImportError:
        pass
    try:
        import pandas as pd

        kinds["pandas DataFrame"] = pd.DataFrame({"x": x, "y": y})
    except ImportError:
        pass
    try:
        import pyarrow as pa

        kinds["pyarrow Table"] = pa.table({"x": x, "y": y})
    except ImportError:
        pass
    reference = None
    for name, data in kinds.items():
        r = spec.monitor(data)
        if reference is None:
            reference = r
        assert r.report == reference.report, name
        s = best(lambda: spec.monitor(data), args.repeat)
        print(f"{'stlc.monitor, ' + name:<34} {s:8.3f} {args.rows / s / 1e6:12.1f}")

    # The streaming monitor fed chunks of 10^4 samples (as a callback queue
    # or a socket delivers them): its steps equal the offline signal's.
    def chunked():
        online, decided = spec.online(), 0
        for a in range(0, args.rows, 10_000):
            decided += len(online.update(x=x[a:a + 10_000], y=y[a:a + 10_000]))
        online.finish()
        return decided

    assert chunked() == int(np.count_nonzero(~np.isnan(reference.robustness)))
    s = best(chunked, args.repeat)
    print(f"{'online.update, chunks of 10^4':<34} {s:8.3f} {args.rows / s / 1e6:12.1f}")

    with tempfile.TemporaryDirectory() as work:
        csv = os.path.join(work, "trace.csv")
        with open(csv, "w") as f:
            f.write("x,y\n")
            for a, b in zip(x.tolist(), y.tolist()):
                f.write(f"{a!r},{b!r}\n")
        if os.path.exists(args.stlc):
            s = best(lambda: subprocess.run([args.stlc, "monitor", MISSION, csv], capture_output=True), args.repeat)
            print(f"{'stlc monitor (CLI, CSV, process)':<34} {s:8.3f} {args.rows / s / 1e6:12.1f}")
        try:
            import warnings

            import rtamt

            warnings.filterwarnings("ignore")
            n = min(args.rtamt_rows, args.rows)
            r = rtamt.StlDiscreteTimeSpecification()
            r.declare_var("x", "float")
            r.declare_var("y", "float")
            r.spec = RTAMT_SPEC
            r.parse()
            data = {"time": list(range(n)), "x": x[:n].tolist(), "y": y[:n].tolist()}
            s = best(lambda: r.evaluate(data), 1)
            print(f"{f'RTAMT 0.4.10 offline ({n} samples)':<34} {s:8.3f} {n / s / 1e6:12.3f}")
        except ImportError:
            print("RTAMT is not installed: pip install rtamt==0.4.10")

    print()
    print(f"synthesis of the case study, modular over its declared split, microlp; median of {args.repeat}")
    py = []
    for _ in range(args.repeat):
        began = time.perf_counter()
        run = spec.synthesize(mode="modular", solver="microlp")
        py.append(time.perf_counter() - began)
        assert run.satisfied, run.message
    line = f"stlc.synthesize (in-process)   {statistics.median(py):8.3f} s"
    if os.path.exists(args.stlc):
        cli = []
        for _ in range(args.repeat):
            began = time.perf_counter()
            out = subprocess.run([args.stlc, "synth", MISSION, "--solver", "microlp"], capture_output=True)
            cli.append(time.perf_counter() - began)
            assert out.returncode == 0, out.stderr
        line += f"; stlc synth (CLI, process) {statistics.median(cli):8.3f} s; Python / CLI {statistics.median(py) / statistics.median(cli):.2f}"
    print(line)
    stlpy_scenarios(stlc, args.repeat, args.stlpy_solver)
    return 0


def stlpy_scenarios(stlc, repeat, solver="microlp"):
    """stlpy's scenarios through from_stlpy, beside stlpy's encoding on HiGHS."""
    try:
        import importlib.util

        path = os.path.join(ROOT, "benches", "stlpy", "suite.py")
        loader = importlib.util.spec_from_file_location("stlpy_suite", path)
        suite = importlib.util.module_from_spec(loader)
        loader.loader.exec_module(suite)
        # microlp takes minutes on NarrowPassage's 2 × 25-step passage: HiGHS only.
        names = ("ReachAvoid", "EitherOr", "NarrowPassage") if solver == "highs" else ("ReachAvoid", "EitherOr")
        chosen = [s for s in suite.scenarios() if s[0] in names]
    except ImportError as e:
        print(f"stlpy scenarios skipped ({e}): pip install stlpy==0.3.0 highspy==1.16.0")
        return
    print()
    print(f"stlpy's scenarios from Python, median of {repeat} (whole call: build and solve)")
    print(f"{'scenario':<16} {'mode':<11} {f'stlc ({solver}) s':>17} {'stlpy encoding (HiGHS) s':>25} {'ratio':>7}")
    for name, scenario, x0, _, T in chosen:
        spec = stlc.from_stlpy(scenario.GetSpecification(), scenario.GetSystem(), x0, (-suite.U_BOUND, suite.U_BOUND), states=suite.STATE_NAMES, inputs=suite.INPUT_NAMES, name=name.lower())
        # Modular where the formula is in the fragment, else one MILP.
        mode = "modular" if spec.check()["in_fragment"] else "monolithic"
        ours, theirs = [], []
        for _ in range(repeat):
            began = time.perf_counter()
            run = spec.synthesize(mode=mode, solver=solver)
            ours.append(time.perf_counter() - began)
            assert run.satisfied, (name, run.message)
            began = time.perf_counter()
            peer = suite.solve_peer(scenario, x0, None, T)
            theirs.append(time.perf_counter() - began)
            assert peer.get("robustness", -1.0) >= 0.0, (name, peer)
        # The trajectory stlc found, by stlpy's robustness.
        ys = scenario.GetSystem().C @ run.states.T + scenario.GetSystem().D @ np.vstack([run.inputs, np.zeros((1, run.inputs.shape[1]))]).T
        assert float(scenario.GetSpecification().robustness(ys, 0)[0]) >= 0.0, name
        a, b = statistics.median(ours), statistics.median(theirs)
        print(f"{name:<16} {mode:<11} {a:17.3f} {b:25.3f} {a / b:7.2f}")


if __name__ == "__main__":
    sys.exit(main())
