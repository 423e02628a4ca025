#!/usr/bin/env python3
"""stlpy's EitherOr and DoorPuzzle scenarios at growing horizons T, modular and
monolithic on HiGHS: whether stlc's default (modular) mode stays satisfied and
how its time grows with T, beside one monolithic MILP of the same problem.

    pip install stlpy==0.3.0 highspy
    cargo build --release --features highs
    python3 benches/stlpy/scaling.py --stlc target/release/stlc [--horizons 25,50,100,200]

The scenarios are stlpy's own classes (`stlpy.benchmarks.EitherOr`,
`DoorPuzzle(T, N=2)`), translated as benches/stlpy/suite.py translates them.
Every trajectory stlc reports satisfied is checked with stlpy's own
`robustness()` (>= 0) before its time is printed; the exit status is 1 when a
modular run is not satisfied so confirmed.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import suite  # noqa: E402


def scenario(name, T):
    from stlpy import benchmarks as b

    if name == "EitherOr":
        return b.EitherOr((7, 8, 8, 9), (1, 2, 6, 7), (7, 8, 4.5, 5.5), (3, 5, 4, 6), T, 5), [2.0, 2.0, 0, 0]
    return b.DoorPuzzle(T, 2), [6.0, 1.0, 0, 0]


def run(stlc, path, mode, time_limit, work, tag):
    traj, stats = os.path.join(work, f"{tag}.csv"), os.path.join(work, f"{tag}.json")
    cmd = [stlc, "synth", path, "--mode", mode, "--solver", "highs", "--time-limit", str(time_limit), "--out", traj, "--stats", stats]
    began = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - began
    try:
        with open(stats) as f:
            report = json.load(f)
    except (OSError, ValueError):
        report = {}
    problems = report.get("problems", [])
    outcome = report.get("status", f"exit {proc.returncode}")
    return wall, outcome, traj, max((p.get("binaries", 0) for p in problems), default=0), len(problems)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stlc", default="target/release/stlc")
    ap.add_argument("--horizons", default="25,50,100,200")
    ap.add_argument("--time-limit", type=float, default=150.0)
    ap.add_argument("--monolithic-up-to", type=int, default=200, help="skip monolithic runs beyond this T")
    ap.add_argument("--keep", help="write the .stl files and trajectories here")
    args = ap.parse_args()
    work = args.keep or tempfile.mkdtemp(prefix="stlc-scaling-")
    os.makedirs(work, exist_ok=True)
    bad = 0
    print(f"{'scenario':<10} {'T':>4}  {'modular s':>9} {'bin':>4} {'MILPs':>5} {'stlpy rho':>9}   {'monolithic s':>12} {'bin':>5}  outcome (modular / monolithic)")
    for name in ["EitherOr", "DoorPuzzle"]:
        for T in [int(t) for t in args.horizons.split(",")]:
            sc, x0 = scenario(name, T)
            bounds = ([0.0, 0.0, -2.0, -2.0], [15.0, 10.0, 2.0, 2.0]) if name == "DoorPuzzle" else None
            path = os.path.join(work, f"{name}-{T}.stl")
            with open(path, "w") as f:
                f.write(suite.stl_file(name, sc, x0, bounds, T))
            wall, outcome, traj, binaries, milps = run(args.stlc, path, "modular", args.time_limit, work, f"{name}-{T}-modular")
            rho = float("nan")
            if outcome == "satisfied":
                rho = suite.stlpy_robustness(sc, traj, T)
                if rho < 0:
                    outcome = f"VIOLATES ({rho:.3g})"
            if outcome != "satisfied":
                bad += 1
            if T <= args.monolithic_up_to:
                mwall, moutcome, _, mbin, _ = run(args.stlc, path, "monolithic", args.time_limit, work, f"{name}-{T}-monolithic")
            else:
                mwall, moutcome, mbin = float("nan"), "not run", 0
            print(f"{name:<10} {T:4d}  {wall:9.3f} {binaries:4d} {milps:5d} {rho:9.3f}   {mwall:12.3f} {mbin:5d}  {outcome} / {moutcome}", flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
