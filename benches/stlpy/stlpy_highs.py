#!/usr/bin/env python3
"""stlpy's mixed-integer encoding of a mission, solved by HiGHS: the peer column
of `cargo bench --bench synth` (see that file for how it is run).

stlpy 0.3 builds the formula (`LinearPredicate`, `STLTree`, `always`,
`eventually`) and its `GurobiMICPSolver` defines the encoding; that solver
imports gurobipy, so the same encoding is written here row for row on highspy:
states, outputs and inputs free, the start and the dynamics as equalities,
input bounds as rows (`AddControlBounds`), a binary per predicate occurrence and time step with
`a'y_t - b + (1 - z) M >= rho` (M = 1000), `z <= z_i` under a conjunction and
`z <= sum z_i` under a disjunction, `z_spec = 1`, `rho >= 0`. The objective is
stlc's effort objective, sum |u| - rho, so both tools solve the same problem.

Reads the mission as JSON on standard input (written by the bench from stlc's
IR); writes one JSON object: the monolithic MILP's size and solve, and a
modular run (the paper's Algorithm 1 over stlc's complete split: each segment
from where the last ended, its open target pieces tried first) on the same
encoding. Times are HiGHS' run() alone, model building excluded.
"""

import json
import os
import sys
import time

import highspy
import numpy as np
from stlpy.STL import LinearPredicate, STLTree

BIG_M = 1000.0


def to_stlpy(tree, shift=0):
    """stlc's IR (as the bench writes it) as an stlpy formula; the outermost
    temporal operators moved `shift` steps earlier (a segment starts at 0)."""
    op = tree["op"]
    if op == "pred":
        # stlc: coeffs . x + constant >= 0; stlpy: a'y - b >= 0.
        return LinearPredicate(np.array(tree["coeffs"]), -tree["constant"])
    if op == "not":
        inner = tree["arg"]
        assert inner["op"] == "pred", "stlpy takes negation of predicates only"
        return to_stlpy(inner).negation()
    if op in ("and", "or"):
        args = [to_stlpy(a, shift) for a in tree["args"]]
        return args[0] if len(args) == 1 else STLTree(args, op, [0] * len(args))
    if op in ("always", "eventually"):
        inner = to_stlpy(tree["arg"])
        a, b = tree["a"] - shift, tree["b"] - shift
        assert a >= 0, "a segment's formulas start within it"
        return inner.always(a, b) if op == "always" else inner.eventually(a, b)
    raise ValueError(f"no stlpy encoding for {op}")


class Milp:
    """Columns and rows, handed to HiGHS in one go."""

    def __init__(self):
        self.lo, self.hi, self.cost, self.integer = [], [], [], []
        self.rows = []  # (lo, hi, [(col, coeff)])

    def var(self, lo=-highspy.kHighsInf, hi=highspy.kHighsInf, integer=False):
        self.lo.append(lo)
        self.hi.append(hi)
        self.cost.append(0.0)
        self.integer.append(integer)
        return len(self.lo) - 1

    def row(self, terms, lo=-highspy.kHighsInf, hi=highspy.kHighsInf):
        self.rows.append((lo, hi, terms))

    def binaries(self):
        return sum(self.integer)

    def solve(self, time_limit):
        h = highspy.Highs()
        h.setOptionValue("output_flag", False)
        h.setOptionValue("threads", 1)
        h.setOptionValue("time_limit", float(time_limit))
        n = len(self.lo)
        h.addVars(n, np.array(self.lo), np.array(self.hi))
        h.changeColsCost(n, np.arange(n, dtype=np.int32), np.array(self.cost))
        ints = [i for i, b in enumerate(self.integer) if b]
        if ints:
            h.changeColsIntegrality(len(ints), np.array(ints, dtype=np.int32), np.array([highspy.HighsVarType.kInteger] * len(ints), dtype=np.uint8))
        starts, index, value = [], [], []
        for _, _, terms in self.rows:
            starts.append(len(index))
            for c, v in terms:
                index.append(c)
                value.append(v)
        h.addRows(len(self.rows), np.array([r[0] for r in self.rows]), np.array([r[1] for r in self.rows]), len(index),
                  np.array(starts, dtype=np.int32), np.array(index, dtype=np.int32), np.array(value))
        if os.environ.get("STLC_STLPY_WRITE"):
            # The model as solved, for reading it with another tool.
            h.writeModel(os.environ["STLC_STLPY_WRITE"])
        began = time.perf_counter()
        h.run()
        seconds = time.perf_counter() - began
        status = h.getModelStatus()
        values = None
        if h.getInfo().primal_solution_status == 2:  # feasible
            values = list(h.getSolution().col_value)
        name = {
            highspy.HighsModelStatus.kOptimal: "optimal",
            highspy.HighsModelStatus.kInfeasible: "infeasible",
            highspy.HighsModelStatus.kTimeLimit: "feasible" if values is not None else "timeout",
        }.get(status, h.modelStatusToString(status))
        return name, seconds, values


def add_stl(milp, formula, y, rho):
    """GurobiMICPSolver.AddSTLConstraints: `formula` holds at time 0 of the
    outputs `y[t][i]` with robustness at least `rho`. A binary per predicate
    occurrence and step, a'y_t - b + (1 - z) M >= rho; continuous z >= 0 for
    every other node (gurobipy's default lower bound), z <= z_i under "and",
    z <= sum z_i under "or"; z_spec = 1."""

    def sub(f, z, t):
        if isinstance(f, LinearPredicate):
            a, b = f.a.flatten(), float(np.asarray(f.b).flatten()[0])
            terms = [(y[t][i], float(c)) for i, c in enumerate(a) if c] + [(z, -BIG_M), (rho, -1.0)]
            milp.row(terms, b - BIG_M)
            bin_ = milp.var(0.0, 1.0, integer=True)
            milp.row([(z, 1.0), (bin_, -1.0)], 0.0, 0.0)
            return
        zs = []
        for g, dt in zip(f.subformula_list, f.timesteps):
            zg = milp.var(lo=0.0)
            sub(g, zg, t + dt)
            zs.append(zg)
            if f.combination_type == "and":
                milp.row([(z, 1.0), (zg, -1.0)], hi=0.0)
        if f.combination_type == "or":
            milp.row([(z, 1.0)] + [(zg, -1.0) for zg in zs], hi=0.0)

    z_spec = milp.var(lo=0.0)
    sub(formula, z_spec, 0)
    milp.row([(z_spec, 1.0)], 1.0, 1.0)


def encode(mission, formula, steps, x0):
    """GurobiMICPSolver's encoding of `formula` over `steps` + 1 samples from x0,
    with stlc's effort objective. Returns the model and the state columns."""
    n, m = len(x0), len(mission["inputs"])
    T = steps + 1
    milp = Milp()
    y = [[milp.var() for _ in range(n)] for _ in range(T)]
    x = [[milp.var() for _ in range(n)] for _ in range(T)]
    u = [[milp.var() for _ in range(m)] for _ in range(T)]
    rho = milp.var(lo=0.0)
    for i in range(n):
        milp.row([(x[0][i], 1.0)], x0[i], x0[i])
    for t in range(T):
        if t + 1 < T:
            for i, dyn in enumerate(mission["dynamics"]):
                terms = [(x[t + 1][i], 1.0)] + [(x[t][j], -c) for j, c in enumerate(dyn["coeffs"][:n]) if c] + \
                        [(u[t][j], -c) for j, c in enumerate(dyn["coeffs"][n:]) if c]
                milp.row(terms, dyn["constant"], dyn["constant"])
        for i in range(n):
            milp.row([(y[t][i], 1.0), (x[t][i], -1.0)], 0.0, 0.0)
        for j, (lo, hi) in enumerate(mission["inputs"]):
            # AddControlBounds: u_min <= u_t and u_t <= u_max, one row each.
            milp.row([(u[t][j], 1.0)], lo=lo)
            milp.row([(u[t][j], 1.0)], hi=hi)

    add_stl(milp, formula, y, rho)
    for t in range(T):
        for j in range(m):
            a = milp.var(lo=0.0)
            milp.row([(a, 1.0), (u[t][j], -1.0)], lo=0.0)
            milp.row([(a, 1.0), (u[t][j], 1.0)], lo=0.0)
            milp.cost[a] = 1.0
    milp.cost[rho] = -1.0
    return milp, x, u


def values_of(values, cols):
    return [[values[c] for c in row] for row in cols]


def modular(mission, time_limit):
    """Algorithm 1 over the split: greedy, no backtracking."""
    x0 = mission["init"]
    trajectory, inputs = [x0], []
    met = [False] * len(mission["segments"][0]["targets"])
    seconds, problems, largest = 0.0, 0, (0, 0)
    for seg in mission["segments"]:
        start, end = seg["start"], seg["end"]
        here = to_stlpy(seg["formula"], start)
        open_pieces = [(k, to_stlpy(p, start)) for k, p in enumerate(seg["targets"]) if p is not None and not met[k]]
        attempts = []
        if open_pieces:
            attempts.append(STLTree([here] + [p for _, p in open_pieces], "and", [0] * (1 + len(open_pieces))))
        attempts.append(here)
        solved = None
        for formula in attempts:
            milp, x, u = encode(mission, formula, end - start, trajectory[-1])
            status, s, values = milp.solve(time_limit)
            seconds += s
            problems += 1
            largest = max(largest, (milp.binaries(), len(milp.rows)))
            if values is not None:
                solved = values_of(values, x)
                inputs.extend(values_of(values, u)[:end - start])
                break
            if status == "timeout":
                return {"status": "timeout", "seconds": seconds, "problems": problems, "binaries": largest[0], "rows": largest[1]}
        if solved is None:
            return {"status": "infeasible", "seconds": seconds, "problems": problems, "binaries": largest[0], "rows": largest[1]}
        for k, piece in open_pieces:
            if piece.robustness(np.array(solved).T, 0)[0] >= -1e-6:
                met[k] = True
        trajectory.extend(solved[1:])
    status = "ok" if all(met) else "target not met"
    rho = to_stlpy(mission["formula"]).robustness(np.array(trajectory).T, 0)[0]
    if status == "ok" and rho < -1e-6:
        status = f"violates the spec (robustness {rho})"
    # stlc's effort objective on the whole trajectory.
    objective = sum(abs(v) for row in inputs for v in row) - max(rho, 0.0)
    return {"status": status, "seconds": seconds, "problems": problems, "binaries": largest[0], "rows": largest[1], "objective": objective}


def main():
    mission = json.load(sys.stdin)
    time_limit = mission["time_limit"]
    milp, _, _ = encode(mission, to_stlpy(mission["formula"]), mission["length"], mission["init"])
    status, seconds, values = milp.solve(time_limit)
    objective = None if values is None else sum(c * v for c, v in zip(milp.cost, values))
    out = {
        "monolithic": {"binaries": milp.binaries(), "rows": len(milp.rows), "status": status, "seconds": seconds, "objective": objective},
        "modular": modular(mission, time_limit),
    }
    json.dump(out, sys.stdout)
    print()


if __name__ == "__main__":
    main()
