#!/usr/bin/env python3
"""stlpy's benchmark scenarios, solved by stlc and by stlpy's own MILP encoding on
HiGHS, side by side.

    pip install stlpy==0.3.0 highspy
    cargo build --release --features highs
    python3 benches/stlpy/suite.py --stlc target/release/stlc [--bounds] [--objective robustness]

Each scenario is built from the installed `stlpy.benchmarks` classes with the
parameters of stlpy's example scripts (double integrator, inputs in ±0.5, x0 as
there), and translated into a `.stl` file from the stlpy objects themselves: the
formula tree (`LinearPredicate`, `STLTree` with its time steps), the system's
A, B, C, D, x0, the input bounds and — with `--bounds` — the examples'
`AddStateBounds` as `state px in [lo, hi]` declarations. `--keep DIR` keeps the
files.

Both tools run as whole processes, one HiGHS thread each, one after the other
on the same problem:
- stlc: `stlc synth FILE --mode MODE --objective OBJ --solver highs`;
- stlpy: this script with `--peer`, which imports stlpy, builds the scenario and
  `GurobiMICPSolver`'s encoding row for row on highspy (gurobipy's licence blocks
  these sizes), and solves it. The encoding: y, x, u free for T + 1 samples, the
  dynamics and outputs as equalities, input (and state) bounds as rows, a binary
  per predicate occurrence with `a'y_t - b + (1 - z) M >= rho`, M = 1000,
  `z <= z_i` under "and", `z <= sum z_i` under "or", `z_spec = 1`, `rho >= 0`;
  objective 0 (feasibility) or -rho (robustness, stlpy's `robustness_cost`).

Every stlc trajectory is checked with stlpy's own `robustness()` (it must be
>= 0) and by `stlc monitor` on the CSV as written (exit 0) before its time is
reported. The table gives whole-process seconds, the
solver's seconds as each tool reports them, binaries (stlc: of its largest
MILP), the MILPs stlc solved, and the ratio stlc/stlpy of whole-process
times, with the geometric mean. Exit status 1 when some stlc run did not end
satisfied (a scenario both prove infeasible, as some seeds of the random ones
are, is not a failure).

stlpy's `until` (`a.until(b, t1, t2)`) asks for a on [t1, t') and b at t'; stlc's
`a U[t1,t2] b` asks for a on [t, t'] — the switching step included. With t1 = 0
the two agree on `(a | b) U[0,t2] b` (take the first t' where b holds), which is
what the translation writes; for t1 > 0 it writes `G[t1,t1] ((a | b) U[0,t2-t1] b)`.
The translation is exact in the boolean semantics, not in robustness values.
NonlinearReachAvoid (unicycle dynamics, circles) has no MILP encoding: stlc
refuses nonlinear dynamics with E0201.
"""

import argparse
import csv
import functools
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

STATE_NAMES = ["px", "py", "vx", "vy"]
INPUT_NAMES = ["ux", "uy"]
U_BOUND = 0.5


# ---------------------------------------------------------------- scenarios

def scenarios(seed_multitarget=0, seed_stones=1, stones=15, groups=5):
    """(name, scenario, x0, state bounds, T) with the examples' parameters."""
    from stlpy import benchmarks as b

    box = ([0.0, 0.0, -1.0, -1.0], [10.0, 10.0, 1.0, 1.0])
    return [
        ("ReachAvoid", b.ReachAvoid((7, 8, 8, 9), (3, 5, 4, 6), 10), [1.0, 2.0, 0, 0], box, 10),
        ("EitherOr", b.EitherOr((7, 8, 8, 9), (1, 2, 6, 7), (7, 8, 4.5, 5.5), (3, 5, 4, 6), 20, 5), [2.0, 2.0, 0, 0], box, 20),
        ("NarrowPassage", b.NarrowPassage(25), [3.0, 3.6, 0, 0], box, 25),
        ("RandomMultitarget", b.RandomMultitarget(1, groups, 2, 25, seed=seed_multitarget), [5.0, 2.0, 0, 0], box, 25),
        ("SteppingStones", b.SteppingStones(stones, 15, seed=seed_stones), [2.0, 1.3, 0, 0], box, 15),
        ("DoorPuzzle", b.DoorPuzzle(25, 2), [6.0, 1.0, 0, 0], ([0.0, 0.0, -2.0, -2.0], [15.0, 10.0, 2.0, 2.0]), 25),
    ]


# ---------------------------------------------------------------- translation

@functools.lru_cache(maxsize=None)
def _translation():
    """The Python package's stlpy translation (python/stlc/stlpy.py), loaded by
    path once: it needs neither the package's native module nor its installation."""
    import importlib.util

    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python", "stlc", "stlpy.py")
    spec = importlib.util.spec_from_file_location("stlc_stlpy_translation", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def stl_file(name, scenario, x0, bounds, T):
    """The scenario as a `.stl` file; `bounds` (lo, hi) per state or None."""
    system = scenario.GetSystem()
    if system.n != len(STATE_NAMES) or system.m != len(INPUT_NAMES):
        raise ValueError("the translation names the states of stlpy's 2-D double integrator")
    return _translation().stl_text(
        scenario.GetSpecification(), system, x0, (-U_BOUND, U_BOUND), bounds, STATE_NAMES, INPUT_NAMES,
        name=name.lower(), comment=f"stlpy.benchmarks.{type(scenario).__name__}, translated by benches/stlpy/suite.py")


# ---------------------------------------------------------------- stlpy's encoding on HiGHS

def peer(name, objective, with_bounds, time_limit, args):
    """Build and solve GurobiMICPSolver's encoding of scenario `name` on HiGHS;
    print one JSON line."""
    found = [s for s in scenarios(args.seed_multitarget, args.seed_stones, args.stones, args.groups) if s[0] == name]
    _, scenario, x0, bounds, T = found[0]
    print(json.dumps(solve_peer(scenario, x0, bounds, T, objective, with_bounds, time_limit)))


def solve_peer(scenario, x0, bounds, T, objective="feasibility", with_bounds=False, time_limit=60.0):
    """stlpy's MICP encoding of `scenario` solved by HiGHS: status, solver
    seconds, binaries, rows and (when solved) stlpy's robustness of the result."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from stlpy_highs import Milp, add_stl

    spec, system = scenario.GetSpecification(), scenario.GetSystem()
    n, m, p = system.n, system.m, system.p
    S = T + 1  # stlpy's solvers use T + 1 samples
    milp = Milp()
    y = [[milp.var() for _ in range(p)] for _ in range(S)]
    x = [[milp.var() for _ in range(n)] for _ in range(S)]
    u = [[milp.var() for _ in range(m)] for _ in range(S)]
    rho = milp.var(lo=0.0)
    for i in range(n):
        milp.row([(x[0][i], 1.0)], x0[i], x0[i])
    for t in range(S):
        if t + 1 < S:
            for i in range(n):
                terms = [(x[t + 1][i], 1.0)] + [(x[t][j], -c) for j, c in enumerate(system.A[i]) if c] + [(u[t][j], -c) for j, c in enumerate(system.B[i]) if c]
                milp.row(terms, 0.0, 0.0)
        for i in range(p):
            terms = [(y[t][i], 1.0)] + [(x[t][j], -c) for j, c in enumerate(system.C[i]) if c] + [(u[t][j], -c) for j, c in enumerate(system.D[i]) if c]
            milp.row(terms, 0.0, 0.0)
        for j in range(m):  # AddControlBounds
            milp.row([(u[t][j], 1.0)], lo=-U_BOUND)
            milp.row([(u[t][j], 1.0)], hi=U_BOUND)
        if with_bounds:  # AddStateBounds
            for i in range(n):
                milp.row([(x[t][i], 1.0)], lo=bounds[0][i])
                milp.row([(x[t][i], 1.0)], hi=bounds[1][i])

    add_stl(milp, spec, y, rho)
    if objective == "robustness":
        milp.cost[rho] = -1.0
    status, seconds, values = milp.solve(time_limit)
    out = {"status": status, "solver_seconds": seconds, "binaries": milp.binaries(), "rows": len(milp.rows)}
    if values is not None:
        ys = np.array([[values[c] for c in row] for row in y]).T
        out["robustness"] = float(spec.robustness(ys, 0)[0])
    return out


# ---------------------------------------------------------------- driver

def run_timed(cmd):
    began = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    return time.perf_counter() - began, proc


def stlpy_robustness(scenario, csv_path, T):
    """stlpy's robustness of the trajectory stlc wrote (inputs padded with 0 at T)."""
    spec, system = scenario.GetSpecification(), scenario.GetSystem()
    with open(csv_path) as f:
        rows = list(csv.DictReader(f))
    xs = np.array([[float(r[s]) for s in STATE_NAMES] for r in rows]).T
    us = np.array([[float(r[u]) if r.get(u) not in (None, "") else 0.0 for u in INPUT_NAMES] for r in rows]).T
    if xs.shape[1] != T + 1:
        raise ValueError(f"stlc wrote {xs.shape[1]} samples, expected {T + 1}")
    ys = system.C @ xs + system.D @ us
    return float(spec.robustness(ys, 0)[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stlc", default="target/release/stlc", help="an stlc built with --features highs")
    ap.add_argument("--objective", choices=["feasibility", "robustness"], default="feasibility")
    ap.add_argument("--mode", default="monolithic", help="stlc's --mode (monolithic, modular, algorithm1)")
    ap.add_argument("--bounds", action="store_true", help="the examples' state bounds (stlpy's AddStateBounds)")
    ap.add_argument("--time-limit", type=float, default=120.0)
    ap.add_argument("--only", default="", help="scenarios whose name contains this")
    ap.add_argument("--seed-multitarget", type=int, default=0)
    ap.add_argument("--seed-stones", type=int, default=1)
    ap.add_argument("--stones", type=int, default=15)
    ap.add_argument("--groups", type=int, default=5)
    ap.add_argument("--keep", help="write the .stl files and trajectories here")
    ap.add_argument("--json", help="write the rows as JSON here")
    ap.add_argument("--peer", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.peer:
        return peer(args.peer, args.objective, args.bounds, args.time_limit, args)

    work = args.keep or tempfile.mkdtemp(prefix="stlc-stlpy-")
    os.makedirs(work, exist_ok=True)
    rows = []
    header = f"{'scenario':<18} {'stlc s':>8} {'(solver)':>9} {'bin':>5} {'MILPs':>5} {'stlpy s':>8} {'(solver)':>9} {'bin':>5} {'ratio':>6}  stlc outcome / stlpy status"
    print(f"objective {args.objective}, mode {args.mode}, state bounds {'on' if args.bounds else 'off'}; whole-process seconds, one HiGHS thread each")
    print(header)
    for name, scenario, x0, bounds, T in scenarios(args.seed_multitarget, args.seed_stones, args.stones, args.groups):
        if args.only and args.only.lower() not in name.lower():
            continue
        path = os.path.join(work, f"{name}.stl")
        with open(path, "w") as f:
            f.write(stl_file(name, scenario, x0, bounds if args.bounds else None, T))
        traj, stats = os.path.join(work, f"{name}.csv"), os.path.join(work, f"{name}.json")
        cmd = [args.stlc, "synth", path, "--mode", args.mode, "--objective", args.objective, "--solver", "highs",
               "--time-limit", str(args.time_limit), "--out", traj, "--stats", stats]
        stlc_wall, proc = run_timed(cmd)
        try:
            with open(stats) as f:
                report = json.load(f)
        except (OSError, ValueError):
            report = {}
        outcome = report.get("status", f"exit {proc.returncode}: {proc.stderr.strip()[-200:]}")
        problems = report.get("problems", [])
        stlc_solver = sum(p.get("seconds", 0.0) for p in problems)
        stlc_bin = max((p.get("binaries", 0) for p in problems), default=0)
        checked = None
        if outcome == "satisfied":
            checked = stlpy_robustness(scenario, traj, T)
            if checked < 0:
                outcome = f"VIOLATES (stlpy robustness {checked:.3g})"
            # And stlc's own monitor, reading the trajectory back as written.
            monitor = subprocess.run([args.stlc, "monitor", path, traj], capture_output=True, text=True)
            if monitor.returncode != 0:
                outcome = f"monitor exit {monitor.returncode}: {monitor.stdout.strip()[-200:]}"
        peer_cmd = [sys.executable, os.path.abspath(__file__), "--peer", name, "--objective", args.objective,
                    "--time-limit", str(args.time_limit), "--seed-multitarget", str(args.seed_multitarget),
                    "--seed-stones", str(args.seed_stones), "--stones", str(args.stones), "--groups", str(args.groups)]
        if args.bounds:
            peer_cmd.append("--bounds")
        peer_wall, pproc = run_timed(peer_cmd)
        try:
            pout = json.loads(pproc.stdout.strip().splitlines()[-1])
        except (IndexError, ValueError):
            pout = {"status": f"error: {pproc.stderr.strip()[-200:]}", "solver_seconds": float("nan"), "binaries": 0}
        ratio = stlc_wall / peer_wall
        rows.append({"scenario": name, "stlc_seconds": stlc_wall, "stlc_solver_seconds": stlc_solver, "stlc_binaries": stlc_bin, "stlc_milps": len(problems),
                     "stlc_outcome": outcome, "stlc_robustness_by_stlpy": checked, "stlpy_seconds": peer_wall,
                     "stlpy_solver_seconds": pout["solver_seconds"], "stlpy_binaries": pout["binaries"], "stlpy_status": pout["status"],
                     "stlpy_robustness": pout.get("robustness"), "ratio": ratio})
        print(f"{name:<18} {stlc_wall:8.3f} {stlc_solver:9.3f} {stlc_bin:5d} {len(problems):5d} {peer_wall:8.3f} {pout['solver_seconds']:9.3f} {pout['binaries']:5d} {ratio:6.2f}  {outcome} / {pout['status']}", flush=True)
    if rows:
        gm = math.exp(sum(math.log(r["ratio"]) for r in rows) / len(rows))
        print(f"geometric mean of stlc/stlpy (whole process): {gm:.2f}; slowest ratio {max(r['ratio'] for r in rows):.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    # A scenario both encodings prove infeasible (some seeds of the random ones)
    # is an agreement, not a failure.
    bad = [r for r in rows if r["stlc_outcome"] != "satisfied" and not (r["stlc_outcome"] == "infeasible" and r["stlpy_status"] == "infeasible")]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
