"""stlpy formulas and systems as stlc specs (`stlc.from_stlpy`).

An stlpy formula is a tree of `LinearPredicate` (a·y − b ≥ 0) and `STLTree`
nodes ("and"/"or" of subformulas, each at its own time step); `always`,
`eventually` and `until` build such trees. The translation reads them back as
stlc operators: a node of one subformula repeated over consecutive steps is
G or F, the tree `a.until(b, t1, t2)` builds is an until, other nodes are
conjunctions and disjunctions with `G[t,t]` shifts. The system's outputs
y = C x + D u may include the inputs (stlpy's double integrator has y = (x, u)),
but a predicate may not read them: predicates become affine in the states
through C.

stlpy's `a.until(b, t1, t2)` asks for a on [t1, t') and b at t'; stlc's
`a U[t1,t2] b` asks for a on [t, t'], the switching step included. With t1 = 0
the two agree on `(a | b) U[0,t2] b` (take the first t' where b holds), which is
what is written; for t1 > 0, `G[t1,t1] ((a | b) U[0,t2-t1] b)`. The translation
is exact in the boolean semantics, not in robustness values.

This module does not import stlc's native part at load time, so that
`benches/stlpy/suite.py` can use the translation with the command line alone.
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence, Tuple

import numpy as np


def num(v: float) -> str:
    """A float as .stl text (shortest round-trip form, integers without `.0`)."""
    v = float(v)
    return str(int(v)) if v == int(v) and abs(v) < 1e15 else repr(v)


class Translation:
    """How outputs y = C x + D u become states, and the state names."""

    def __init__(self, C: np.ndarray, D: np.ndarray, names: Sequence[str]):
        self.C = np.asarray(C, dtype=float)
        self.D = np.asarray(D, dtype=float)
        self.names = list(names)

    def predicate(self, f: Any) -> str:
        """stlpy's a'y - b >= 0 as stlc text, over the states."""
        a, b = np.asarray(f.a, dtype=float).flatten(), float(np.asarray(f.b).flatten()[0])
        if a.shape[0] != self.C.shape[0]:
            raise ValueError(f"a predicate over {a.shape[0]} outputs; the system has {self.C.shape[0]}")
        if np.any(a @ self.D != 0):
            raise ValueError("a predicate on the inputs (its outputs have D != 0): stlc's predicates are over states")
        coeffs = a @ self.C
        nz = [(i, float(c)) for i, c in enumerate(coeffs) if c != 0.0]
        if len(nz) == 1 and abs(nz[0][1]) == 1.0:
            i, c = nz[0]
            return f"{self.names[i]} >= {num(b)}" if c > 0 else f"{self.names[i]} <= {num(-b)}"
        terms = " + ".join(f"{num(c)} * {self.names[i]}" for i, c in nz) or "0"
        return f"{terms} >= {num(b)}"

    def formula(self, f: Any) -> str:
        """An stlpy formula as stlc text."""
        from stlpy.STL import LinearPredicate

        if isinstance(f, LinearPredicate):
            return self.predicate(f)
        if not hasattr(f, "combination_type"):
            raise ValueError(f"no MILP encoding for {type(f).__name__} (nonlinear predicates: E0201 in stlc)")
        parts = until_parts(f)
        if parts is not None:
            a, b, t1, t2 = parts
            sa, sb = self.operand(a), self.operand(b)
            core = f"({sa} | {sb}) U[0,{t2 - t1}] {sb}"
            return core if t1 == 0 else f"G[{t1},{t1}] ({core})"
        op, temporal_op = ("&", "G") if f.combination_type == "and" else ("|", "F")
        if temporal(f):
            return f"{temporal_op}[{f.timesteps[0]},{f.timesteps[-1]}] {self.operand(f.subformula_list[0])}"
        parts = []
        for k, t in flat(f):
            parts.append(self.operand(k) if t == 0 else f"G[{t},{t}] {self.operand(k)}")
        if not parts:
            return "true" if f.combination_type == "and" else "false"
        return f" {op} ".join(parts)

    def operand(self, f: Any) -> str:
        """`f` as an operand of a binary or temporal operator: parenthesised unless a predicate."""
        from stlpy.STL import LinearPredicate

        text = self.formula(f)
        return text if isinstance(f, LinearPredicate) else f"({text})"


def until_parts(f: Any) -> Optional[Tuple[Any, Any, int, int]]:
    """(a, b, t1, t2) when `f` is the tree stlpy's `a.until(b, t1, t2)` builds."""
    from stlpy.STL import STLTree

    if f.combination_type != "or" or not all(isinstance(g, STLTree) and g.combination_type == "and" for g in f.subformula_list):
        return None
    kids = f.subformula_list
    if not kids:
        return None
    b = kids[0].subformula_list[-1]
    t1 = kids[0].timesteps[0]
    a = kids[1].subformula_list[0] if len(kids) > 1 else None
    for j, g in enumerate(kids):
        if len(g.subformula_list) != j + 1 or list(g.timesteps) != list(range(t1, t1 + j + 1)):
            return None
        if g.subformula_list[-1] is not b or any(s is not a for s in g.subformula_list[:-1]):
            return None
    if a is None or len(set(f.timesteps)) != 1 or f.timesteps[0] != 0:
        return None
    return a, b, t1, t1 + len(kids) - 1


def flat(f: Any) -> List[Tuple[Any, int]]:
    """(operand, time step) pairs of `f`, nested operands of the same kind at
    offset 0 lifted into `f` (stlpy nests `a & b & c` as ((a & b) & c))."""
    out = []
    for k, t in zip(f.subformula_list, f.timesteps):
        same = getattr(k, "combination_type", None) == f.combination_type
        if t == 0 and same and until_parts(k) is None and not temporal(k):
            out += flat(k)
        else:
            out.append((k, t))
    return out


def temporal(f: Any) -> bool:
    """`f` is stlpy's always/eventually: one operand repeated over consecutive steps."""
    kids, steps = f.subformula_list, list(f.timesteps)
    return len(kids) > 1 and all(k is kids[0] for k in kids) and steps == list(range(steps[0], steps[0] + len(steps)))


def stl_text(
    formula: Any,
    system: Any,
    x0: Sequence[float],
    u_bounds: Tuple[Any, Any],
    state_bounds: Optional[Tuple[Sequence[float], Sequence[float]]] = None,
    states: Optional[Sequence[str]] = None,
    inputs: Optional[Sequence[str]] = None,
    name: str = "stlpy",
    comment: Optional[str] = None,
) -> str:
    """The `.stl` text of an stlpy formula over an stlpy `LinearSystem`.

    `x0` is the initial state, `u_bounds` the inputs' (lo, hi), each a number
    or one per input (stlpy's `AddControlBounds`), `state_bounds` optional
    (lo, hi) per state (`AddStateBounds`). States are named `states` (default
    x0, x1, …), inputs `inputs` (u0, u1, …)."""
    A, B = np.atleast_2d(np.asarray(system.A, dtype=float)), np.atleast_2d(np.asarray(system.B, dtype=float))
    C, D = np.atleast_2d(np.asarray(system.C, dtype=float)), np.atleast_2d(np.asarray(system.D, dtype=float))
    n, m = A.shape[0], B.shape[1]
    states = list(states) if states is not None else [f"x{i}" for i in range(n)]
    inputs = list(inputs) if inputs is not None else [f"u{j}" for j in range(m)]
    if len(states) != n or len(inputs) != m:
        raise ValueError(f"{len(states)} state names and {len(inputs)} input names for a system of {n} states and {m} inputs")
    x0 = [float(v) for v in np.asarray(x0, dtype=float).flatten()]
    if len(x0) != n:
        raise ValueError(f"x0 has {len(x0)} values; the system has {n} states")
    lo, hi = (np.broadcast_to(np.asarray(b, dtype=float).flatten(), (m,)) for b in u_bounds)
    tr = Translation(C, D, states)
    lines = [f"// {comment}" if comment else "// an stlpy formula and system, translated by stlc.from_stlpy", "model plant {"]
    if state_bounds is None:
        lines.append(f"    state {', '.join(states)};")
    else:
        slo, shi = (np.broadcast_to(np.asarray(b, dtype=float).flatten(), (n,)) for b in state_bounds)
        lines.append("    state " + ", ".join(f"{s} in [{num(a)}, {num(b)}]" for s, a, b in zip(states, slo, shi)) + ";")
    for u, a, b in zip(inputs, lo, hi):
        lines.append(f"    input {u} in [{num(a)}, {num(b)}];")
    names = states + inputs
    for i, s in enumerate(states):
        row = list(A[i]) + list(B[i])
        terms = [(c, names[j]) for j, c in enumerate(row) if c != 0.0]
        rhs = " + ".join(v if c == 1.0 else f"{num(c)} * {v}" for c, v in terms) or "0"
        lines.append(f"    {s}' = {rhs};")
    lines.append("    init " + ", ".join(f"{s} = {num(v)}" for s, v in zip(states, x0)) + ";")
    lines.append("}")
    lines.append("")
    lines.append(f"spec {name} for plant = {tr.formula(formula)};")
    lines.append("")
    return "\n".join(lines)
