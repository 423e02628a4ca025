"""A drop-in for RTAMT's discrete-time STL monitors.

    from stlc.rtamt import StlDiscreteTimeSpecification
    spec = StlDiscreteTimeSpecification()
    spec.declare_var('x', 'float')
    spec.spec = 'always[0:10](x >= 3)'
    spec.parse()
    spec.evaluate({'time': [0, 1, 2], 'x': [4.0, 5.0, 2.0]})   # [[t, robustness], …]

The specification is RTAMT's language, parsed with RTAMT's precedence: terms
(`+ - * /`, `abs`, `sqrt`, `exp`, `pow`, constants, declared constants) and
comparisons (`<= >= < > == !==`); `not`, `and`, `or`, `implies`, `iff`, `xor`;
`always`/`eventually`/`until`/`unless` and `historically`/`once`/`since`,
bounded (`[a:b]` or `[a,b]`, with or without a unit `s ms us ns`) or not;
`next`, `prev`, `s_next`, `s_prev`, `rise`, `fall`; an optional `out = ` before
the formula. A term is a formula whose robustness is its value, as in RTAMT.

`evaluate` (offline) translates the formula into stlc's language and monitors it
with stlc: unbounded operators span the trace, bounds are converted to steps as
RTAMT converts them (a unitless bound is in seconds; the bound over the sampling
period must be a whole number), and what stlc's robustness cannot say — a term
that is not a bare variable or constant, `==`, `!==`, `iff`, `xor` — becomes a
signal computed pointwise, sample by sample as RTAMT computes it, and read by
the formula as `signal >= 0`. RTAMT's operators that differ from stlc's are
written in stlc's: RTAMT's until does not require its left operand at the step
where the right one holds, stlc's does, so `a until[t1:t2] b` is written
`a U[t1-1,t2-1] F[1,1] b` (or `b | …` when t1 = 0), and since likewise with
`O[1,1]`; `prev` is `H[1,1]` (true before the first sample), `s_prev` is
`O[1,1]`, `next` is `G[1,1]` and `s_next` `F[1,1]`.

`update(t, [(name, value), …])` is RTAMT's online monitor: past-time formulas
directly, future-time ones after `pastify()`, which rewrites them with past-time
operators as RTAMT's pastifier rewrites them (each subformula delayed to the
horizon of the formula around it; windows that reach before the first sample
read ±inf). Where that rewriting is not the offline robustness shifted by the
horizon (a predicate under a delay is delayed twice by RTAMT's pastifier; two
equal subformulas share one operator's state), `update` gives what RTAMT gives:
it is a drop-in. RTAMT's exceptions are raised where RTAMT raises them, with its
words where a program might read them.
"""

from __future__ import annotations

import collections
import enum
import math
import re
from decimal import Decimal, InvalidOperation
from fractions import Fraction
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import StlError, parse

__all__ = [
    "StlDiscreteTimeSpecification",
    "StlDiscreteTimeOfflineSpecification",
    "StlDiscreteTimeOnlineSpecification",
    "StlAst",
    "StlDiscreteTimeOfflineInterpreter",
    "StlDiscreteTimeOnlineInterpreter",
    "RTAMTException",
]


class RTAMTException(StlError):
    """A specification that does not parse, or a call RTAMT refuses; its text
    reads as RTAMT's exception's does."""

    def __str__(self) -> str:
        return f"RTAMT Exception: {self.args[0]} " if self.args else "RTAMT Exception has been raised"


# ---------------------------------------------------------------- lexer

_TOKEN = re.compile(
    r"\s*(?:(?P<num>\d+\.\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|\d+(?:[eE][-+]?\d+)?)"
    r"|(?P<id>[A-Za-z_][A-Za-z0-9_.]*)|(?P<op><->|->|>=|<=|!==|==|[-+*/()\[\]:,<>=!&|]))"
)

# Words and symbols of RTAMT's lexer, by the token they are.
_WORDS = {
    "not": "not", "!": "not", "and": "and", "&": "and", "or": "or", "|": "or",
    "iff": "iff", "<->": "iff", "implies": "implies", "->": "implies", "xor": "xor",
    "rise": "rise", "fall": "fall", "always": "always", "G": "always", "eventually": "eventually", "F": "eventually",
    "until": "until", "U": "until", "unless": "unless", "W": "unless", "historically": "hist", "H": "hist",
    "once": "once", "O": "once", "since": "since", "S": "since", "next": "next", "X": "next",
    "prev": "prev", "Y": "prev", "s_next": "s_next", "sX": "s_next", "s_prev": "s_prev", "sY": "s_prev",
    "abs": "abs", "sqrt": "sqrt", "exp": "exp", "pow": "pow",
}

# Nanoseconds per unit, as RTAMT counts them.
_NS = {"s": 1_000_000_000, "ms": 1_000_000, "us": 1_000, "ns": 1}

# Binary operators by binding power (tighter first), as RTAMT's grammar lists
# them: each alternative its own level, so `a / 2 * 4` is `a / (2 * 4)` and
# `a - b + c` is `a - (b + c)`; all are left-associative otherwise.
_BINARY = {
    "*": 14, "/": 13, "+": 12, "-": 11,
    "<=": 10, ">=": 10, "<": 10, ">": 10, "==": 10, "!==": 10,
    "until": 8, "unless": 7, "since": 6, "and": 5, "or": 4, "implies": 3, "iff": 2, "xor": 1,
}
_PREFIX_OPERAND = 10  # a prefix operator takes comparisons and arithmetic, nothing looser
_TEMPORAL_PREFIX = ("always", "eventually", "hist", "once")
_STEP_PREFIX = ("next", "prev", "s_next", "s_prev", "not")
_TERMS = ("num", "var", "neg", "+", "-", "*", "/", "abs", "sqrt", "exp", "pow")


class _Parser:
    """RTAMT's grammar by precedence climbing: `_BINARY` for the infix
    operators, prefix operators taking an operand of comparisons and terms."""

    def __init__(self, text: str, variables: Sequence[str], constants: Dict[str, float]):
        self.tokens: List[Tuple[str, str]] = []
        pos = 0
        text = text.strip()
        while pos < len(text):
            m = _TOKEN.match(text, pos)
            if not m or m.end() == pos:
                rest = text[pos:].strip()
                if not rest:
                    break
                raise RTAMTException(f"unexpected `{rest[0]}` in the specification at column {pos + 1}")
            kind = m.lastgroup
            self.tokens.append((kind, m.group(kind)))
            pos = m.end()
        self.i = 0
        self.variables = set(variables)
        self.constants = constants
        self.out: Optional[str] = None

    def peek(self, k: int = 0) -> Tuple[str, str]:
        return self.tokens[self.i + k] if self.i + k < len(self.tokens) else ("end", "")

    def word(self, k: int = 0) -> Optional[str]:
        kind, value = self.peek(k)
        return _WORDS.get(value) if kind in ("id", "op") else None

    def take(self, value: Optional[str] = None) -> Tuple[str, str]:
        tok = self.peek()
        if value is not None and tok[1] != value:
            raise RTAMTException(f"expected `{value}`, found `{tok[1] or 'the end'}`")
        self.i += 1
        return tok

    def spec(self):
        # `out = ` names the output variable.
        if self.peek()[0] == "id" and self.peek(1)[1] == "=" and self.word() is None:
            self.out = self.take()[1]
            self.take("=")
        f = self.expr(0)
        if self.peek()[0] != "end":
            raise RTAMTException(f"unexpected `{self.peek()[1]}` after the formula")
        return f

    def binary_op(self) -> Optional[str]:
        kind, value = self.peek()
        if kind == "op" and value in _BINARY:
            return value
        w = self.word()
        return w if w in _BINARY else None

    def expr(self, min_bp: int):
        left = self.primary()
        while True:
            op = self.binary_op()
            if op is None or _BINARY[op] < min_bp:
                return left
            self.take()
            if op in ("until", "unless", "since"):
                interval = self.interval() if self.peek()[1] == "[" else None
                left = (op, interval, left, self.expr(_BINARY[op] + 1))
            elif _BINARY[op] == 10:
                left = ("cmp", op, left, self.expr(11))
            else:
                left = (op, left, self.expr(_BINARY[op] + 1))

    def call(self, arity: int):
        self.take("(")
        args = [self.expr(0)]
        for _ in range(arity - 1):
            self.take(",")
            args.append(self.expr(0))
        self.take(")")
        return args

    def primary(self):
        w = self.word()
        if w in _TEMPORAL_PREFIX:
            self.take()
            interval = self.interval() if self.peek()[1] == "[" else None
            return (w, interval, self.expr(_PREFIX_OPERAND))
        if w in _STEP_PREFIX:
            self.take()
            return (w, self.expr(_PREFIX_OPERAND))
        if w in ("abs", "sqrt", "exp", "rise", "fall"):
            self.take()
            return (w, *self.call(1))
        if w == "pow":
            self.take()
            return ("pow", *self.call(2))
        kind, value = self.take()
        if value == "(":
            e = self.expr(0)
            self.take(")")
            return e
        if value == "-":
            # RTAMT reads `-1` as one literal.
            if self.peek()[0] == "num":
                return ("num", -float(self.take()[1]))
            return ("neg", self.primary())
        if kind == "num":
            return ("num", float(value))
        if kind == "id" and w is None:
            if value in self.constants:
                return ("num", self.constants[value])
            if value in self.variables:
                return ("var", value)
            raise RTAMTException(f"the variable `{value}` is not declared (declare_var)")
        raise RTAMTException(f"unexpected `{value or 'the end'}`")

    def interval(self):
        self.take("[")
        lo = self.bound()
        if self.peek()[1] not in (":", ","):
            raise RTAMTException(f"expected `:` in the interval, found `{self.peek()[1]}`")
        self.take()
        hi = self.bound()
        self.take("]")
        return (lo, hi)

    def bound(self) -> Tuple[Fraction, str]:
        negative = self.peek()[1] == "-"
        if negative:
            self.take()
        kind, value = self.take()
        if kind == "num":
            try:
                v = Fraction(Decimal(value))
            except InvalidOperation:
                raise RTAMTException(f"`{value}` is not a number") from None
        elif kind == "id" and value in self.constants:
            v = Fraction(Decimal(repr(self.constants[value])))
        else:
            raise RTAMTException(f"expected a number in the interval, found `{value}`")
        unit = ""
        if self.peek()[0] == "id" and self.peek()[1] in _NS:
            unit = self.take()[1]
        return (-v if negative else v, unit)


def _steps(interval, unit: str, period: Fraction, ordered: bool = True) -> Tuple[int, int]:
    """RTAMT's bound to steps: a lower bound without a unit takes the upper
    bound's, both the specification's when neither has one; over the sampling
    period a bound must be whole. (`ordered`: refuse an interval whose bounds
    are reversed, as RTAMT's offline monitor fails on one; its online monitor
    reads it as an empty window.)"""
    (b, b_unit), (e, e_unit) = interval
    if not b_unit:
        if e_unit:
            b_unit = e_unit
        else:
            b_unit = e_unit = unit
    if not e_unit:
        # (RTAMT fails here, a KeyError: a unit on the lower bound only.)
        raise RTAMTException(f"the interval's upper bound {e} needs a unit, as its lower bound has one")
    out = []
    for v, u in ((b, b_unit), (e, e_unit)):
        steps = v * _NS[u] / period
        if steps.numerator % steps.denominator > 0:
            raise RTAMTException("The operator bound must be a multiple of the sampling period")
        out.append(int(steps))
    if ordered and (out[0] < 0 or out[1] < out[0]):
        raise RTAMTException(f"the interval [{out[0]}:{out[1]}] (in steps) is empty or negative")
    return out[0], out[1]


def _map_intervals(f, fn):
    """The tree with `fn` applied to every interval (`None`, unbounded, stays)."""
    if not isinstance(f, tuple):
        return f
    kind = f[0]
    if kind in _TEMPORAL_PREFIX or kind in ("until", "unless", "since", "prec"):
        return (kind, f[1] and fn(f[1]), *(_map_intervals(x, fn) for x in f[2:]))
    if kind == "num":
        return f
    if kind == "cmp":
        return ("cmp", f[1], *(_map_intervals(x, fn) for x in f[2:]))
    return (kind, *(_map_intervals(x, fn) for x in f[1:]))


def _resolve(f, unit: str, period: Fraction, ordered: bool = True):
    """The tree with every interval in steps."""
    return _map_intervals(f, lambda i: _steps(i, unit, period, ordered))


def _raw(f):
    """The tree with every interval's bounds as bare numbers, units dropped:
    what RTAMT's pastifier reads (`always[0:500ms]` is `always[0:500]` there)."""
    return _map_intervals(f, lambda i: (i[0][0], i[1][0]))


def _unitless(f):
    """A pastified tree's bare bounds as unitless intervals again."""
    return _map_intervals(f, lambda i: ((Fraction(i[0]), ""), (Fraction(i[1]), "")))


def _variables(f) -> set:
    out = set()

    def walk(e):
        if isinstance(e, tuple):
            if e[0] == "var":
                out.add(e[1])
            for x in e[1:]:
                walk(x)

    walk(f)
    return out


# ---------------------------------------------------------------- offline: stlc, and pointwise signals


def _pointwise(kind: str, args: List[List[float]]) -> List[float]:
    """A pointwise operator on its operands' signals, sample by sample with
    Python's floats and math, as RTAMT's offline interpreter computes it."""
    if kind == "neg":
        return [-a for a in args[0]]
    if kind in ("+", "-", "*", "/", "pow", "iff", "xor"):
        fn = {
            "+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b, "/": lambda a, b: a / b,
            "pow": math.pow, "iff": lambda a, b: -abs(a - b), "xor": lambda a, b: abs(a - b),
        }[kind]
        return [fn(a, b) for a, b in zip(*args)]
    fn1 = {"abs": abs, "sqrt": math.sqrt, "exp": math.exp}[kind]
    return [fn1(a) for a in args[0]]


def _comparison(op: str, left: List[float], right: List[float]) -> List[float]:
    if op == "==":
        return [-abs(a - b) for a, b in zip(left, right)]
    if op == "!==":
        return [abs(a - b) for a, b in zip(left, right)]
    if op in (">=", ">"):
        return [a - b for a, b in zip(left, right)]
    return [b - a for a, b in zip(left, right)]


# One step ahead or back in stlc's operators: weak (`next`, `prev`: true where
# the step does not exist) and strong.
_ONE_STEP = {"next": "G[1,1]", "s_next": "F[1,1]", "prev": "H[1,1]", "s_prev": "O[1,1]"}


def _num(v: float) -> str:
    return repr(v) if v >= 0 else f"(0 - {-v!r})"


class _Offline:
    """One offline evaluation: the formula in stlc's language over the
    variables and the pointwise signals it needs, monitored by stlc."""

    def __init__(self, data: Dict[str, List[float]], n: int):
        self.n = n
        self.data = data
        self.names = {v: f"v{i}" for i, v in enumerate(data)}
        self.columns: Dict[str, List[float]] = {self.names[v]: data[v] for v in data}

    def column(self, values: List[float]) -> str:
        name = f"d{len(self.columns)}"
        self.columns[name] = values
        return f"({name} >= 0)"

    def values(self, e) -> List[float]:
        """The signal of `e`: a term's values, a formula's robustness."""
        kind = e[0]
        if kind == "num":
            return [e[1]] * self.n
        if kind == "var":
            return list(self.data[e[1]])
        if kind in _TERMS or kind in ("iff", "xor"):
            return _pointwise(kind, [self.values(x) for x in e[1:]])
        if kind == "cmp":
            return _comparison(e[1], self.values(e[2]), self.values(e[3]))
        return self.signal(e)

    def signal(self, f) -> List[float]:
        text = self.stl(f)
        if not all(math.isfinite(v) for c in self.columns.values() for v in c):
            # A pointwise signal of robustness values that are infinite (an empty
            # window, `prev` at the first sample): stlc takes finite samples only,
            # so this formula is evaluated here, with the same semantics.
            return self.reference(f)
        states = ", ".join(self.columns)
        source = f"model signals {{\n    state {states};\n}}\n\nspec rtamt for signals = {text};\n"
        try:
            spec = parse(source, name="<rtamt spec>").spec("rtamt")
        except StlError as e:
            raise RTAMTException(f"the specification has no stlc translation: {e.message}") from None
        data = {name: np.asarray(v, dtype=np.float64) for name, v in self.columns.items()}
        return [float(r) for r in spec.monitor(data, tail="truncate").robustness]

    def reference(self, f) -> List[float]:
        """RTAMT's offline semantics of `f`, operator by operator (for what
        stlc cannot take: infinite pointwise values)."""
        kind, n, inf = f[0], self.n, math.inf
        if kind in _TERMS or kind in ("cmp", "iff", "xor"):
            return self.values(f)
        if kind == "not":
            return [-v for v in self.reference(f[1])]
        if kind in ("and", "or", "implies"):
            left, right = self.reference(f[1]), self.reference(f[2])
            fn = {"and": min, "or": max, "implies": lambda p, q: max(-p, q)}[kind]
            return [fn(p, q) for p, q in zip(left, right)]
        if kind in _TEMPORAL_PREFIX:
            a, b = self.window(f[1])
            g = self.reference(f[2])
            future = kind in ("always", "eventually")
            pick, empty = (min, inf) if kind in ("always", "hist") else (max, -inf)
            out = []
            for k in range(n):
                steps = range(k + a, min(k + b, n - 1) + 1) if future else range(max(k - b, 0), k - a + 1)
                out.append(pick([g[t] for t in steps], default=empty))
            return out
        if kind in ("next", "s_next", "prev", "s_prev"):
            g = self.reference(f[1])
            edge = inf if kind in ("next", "prev") else -inf
            return g[1:] + [edge] if kind in ("next", "s_next") else [edge] + g[:-1]
        if kind in ("rise", "fall"):
            g = self.reference(f[1])
            before = [-inf if kind == "rise" else inf] + g[:-1]
            return [min(-p, v) for p, v in zip(before, g)] if kind == "rise" else [min(p, -v) for p, v in zip(before, g)]
        if kind in ("until", "unless", "since"):
            a, b = self.window(f[1])
            left, right = self.reference(f[2]), self.reference(f[3])
            out = []
            for k in range(n):
                best = -inf
                if kind == "since":
                    for t in range(max(k - b, 0), k - a + 1):
                        best = max(best, min([right[t]] + left[t + 1 : k + 1]))
                else:
                    for t in range(k + a, min(k + b, n - 1) + 1):
                        best = max(best, min([right[t]] + left[k:t]))
                out.append(best)
            if kind == "unless":
                held = [min(left[k : min(k + b, n - 1) + 1], default=inf) for k in range(n)]
                out = [max(h, u) for h, u in zip(held, out)]
            return out
        raise AssertionError(kind)

    def window(self, i) -> Tuple[int, int]:
        return i if i is not None else (0, max(self.n - 1, 0))

    def stl(self, f) -> str:
        """stlc text of `f`, fully parenthesised."""
        kind = f[0]
        if kind == "var":
            return f"({self.names[f[1]]} >= 0)"
        if kind == "cmp" and f[1] not in ("==", "!==") and all(x[0] in ("var", "num") for x in f[2:]) and any(x[0] == "var" for x in f[2:]):
            # A bare comparison of a variable is stlc's predicate, to the bit.
            side = lambda x: self.names[x[1]] if x[0] == "var" else _num(x[1])  # noqa: E731
            op = ">=" if f[1] in (">=", ">") else "<="
            return f"({side(f[2])} {op} {side(f[3])})"
        if kind in _TERMS or kind in ("cmp", "iff", "xor"):
            return self.column(self.values(f))
        if kind == "not":
            return f"(!{self.stl(f[1])})"
        if kind in ("and", "or", "implies"):
            op = {"and": "&", "or": "|", "implies": "->"}[kind]
            return f"({self.stl(f[1])} {op} {self.stl(f[2])})"
        if kind in _TEMPORAL_PREFIX:
            a, b = self.window(f[1])
            letter = {"always": "G", "eventually": "F", "hist": "H", "once": "O"}[kind]
            return f"({letter}[{a},{b}] {self.stl(f[2])})"
        if kind in _ONE_STEP:
            return f"({_ONE_STEP[kind]} {self.stl(f[1])})"
        if kind == "rise":
            g = self.stl(f[1])
            return f"({g} & (!(O[1,1] {g})))"
        if kind == "fall":
            g = self.stl(f[1])
            return f"((H[1,1] {g}) & (!{g}))"
        if kind in ("until", "unless"):
            a, b = self.window(f[1])
            left, right = self.stl(f[2]), self.stl(f[3])
            # RTAMT: max over t' in [t+a, t+b] of min(right(t'), left on [t, t')).
            if b == 0:
                until = right
            else:
                shifted = f"({left} U[{max(a, 1) - 1},{b - 1}] (F[1,1] {right}))"
                until = f"({right} | {shifted})" if a == 0 else shifted
            # RTAMT's unless: always[0:b] left, or left until[a:b] right.
            return until if kind == "until" else f"((G[0,{b}] {left}) | {until})"
        if kind == "since":
            a, b = self.window(f[1])
            left, right = self.stl(f[2]), self.stl(f[3])
            # RTAMT: max over t' in [t-b, t-a] of min(right(t'), left on (t', t]).
            if b == 0:
                return right
            shifted = f"({left} S[{max(a, 1) - 1},{b - 1}] (O[1,1] {right}))"
            return f"({right} | {shifted})" if a == 0 else shifted
        raise AssertionError(kind)


# ---------------------------------------------------------------- online: RTAMT's operators, after its pastifier


def _first_future(f) -> Optional[str]:
    """RTAMT's message for the first future-time operator of `f` (outermost
    first, then left to right, as RTAMT's online monitor meets them), or None."""
    kind = f[0]
    if kind in ("always", "eventually"):
        if f[1] is None:
            return f"{kind.capitalize()} operator is not implemented in the STL online monitor."
        return f"Bounded {kind} operator not implemented in STL online monitor."
    if kind in ("until", "unless"):
        if f[1] is None:
            return "Until operator is not implemented in the STL online monitor."
        return "Bounded until operator not implemented in STL online monitor."
    if kind == "next":
        return "Next operator not implemented in STL online monitor."
    if kind == "s_next":
        return "Strong Next operator not implemented in STL online monitor."
    for g in f[1:]:
        if isinstance(g, tuple):
            op = _first_future(g)
            if op:
                return op
    return None


def _rtamt_horizon(f) -> int:
    """RTAMT's horizon of a formula: how far into the future it reads."""
    kind = f[0]
    if kind in ("num", "var"):
        return 0
    if kind in ("always", "eventually"):
        return _rtamt_horizon(f[2]) + f[1][1]
    if kind in ("until", "unless"):
        return max(_rtamt_horizon(f[2]), _rtamt_horizon(f[3])) + f[1][1]
    if kind in ("hist", "once"):
        return _rtamt_horizon(f[2])
    if kind == "since":
        return max(_rtamt_horizon(f[2]), _rtamt_horizon(f[3]))
    if kind == "cmp":
        return max(_rtamt_horizon(f[2]), _rtamt_horizon(f[3]))
    # (RTAMT counts no step for `next`.)
    return max((_rtamt_horizon(g) for g in f[1:] if isinstance(g, tuple)), default=0)


def _delayed(node, h: int):
    return ("once", (h, h), node) if h > 0 else node


def _pastify(f, h: int):
    """The past-time form of `f` read with remaining horizon `h`, as RTAMT's
    STL pastifier writes it (`f` has no unbounded future operator)."""
    kind = f[0]
    if kind == "num":
        return f
    if kind == "var":
        return _delayed(f, h)
    if kind == "cmp":
        # RTAMT visits the operands with the remaining horizon and delays the
        # predicate by it as well.
        own = _rtamt_horizon(f)
        return _delayed(("cmp", f[1], _pastify(f[2], h), _pastify(f[3], h)), h - own)
    if kind in ("next", "s_next"):
        # RTAMT reads `next φ` as φ one step less late.
        return _pastify(f[1], h - 1)
    if kind in ("always", "eventually"):
        a, b = f[1]
        node = _pastify(f[2], h - b)
        if b - a > 0:
            node = ("hist" if kind == "always" else "once", (0, b - a), node)
        return node
    if kind == "until":
        a, b = f[1]
        return ("prec", (a, b), _pastify(f[2], h - b), _pastify(f[3], h - b))
    if kind == "unless":
        a, b = f[1]
        return _pastify(("or", ("always", (0, b), f[2]), ("until", (a, b), f[2], f[3])), h)
    own = _rtamt_horizon(f)
    if kind in ("once", "hist") and f[1] is not None:
        child = _pastify(f[2], own)
        if h - own > 0:
            if kind == "once":
                a, b = f[1]
                return ("once", (a + h - own, b + h - own), child)
            # (RTAMT's pastifier keeps only the delay of a delayed historically's operand.)
            return ("once", (h - own, h - own), child)
        return (kind, f[1], child)
    if kind == "since" and f[1] is not None:
        return _delayed(("since", f[1], _pastify(f[2], own), _pastify(f[3], own)), h - own)
    if kind in ("once", "hist", "since"):
        # Unbounded past operators.
        return _delayed((kind, None, *(_pastify(g, own) for g in f[2:])), h - own)
    node = (kind, *(_pastify(g, own) for g in f[1:]))
    return _delayed(node, h - own)


class _Online:
    """RTAMT's online operators over a (past-time) formula. State is kept per
    subformula, as RTAMT keeps it per node name: equal subformulas share one
    operator (and RTAMT updates it once for each)."""

    def __init__(self, tree):
        self.tree = tree
        self.state: Dict[Any, Any] = {}

    def update(self, x: Dict[str, float]) -> float:
        return self._eval(self.tree, x)

    def _buffer(self, key, size: int, fill: float):
        if key not in self.state:
            self.state[key] = collections.deque([fill] * size, maxlen=size)
        return self.state[key]

    def _eval(self, e, x: Dict[str, float]) -> float:
        kind = e[0]
        if kind == "num":
            return e[1]
        if kind == "var":
            return x[e[1]]
        if kind == "cmp":
            left, right = self._eval(e[2], x), self._eval(e[3], x)
            return _comparison(e[1], [left], [right])[0]
        if kind in _TERMS or kind in ("iff", "xor"):
            return _pointwise(kind, [[self._eval(g, x)] for g in e[1:]])[0]
        if kind == "not":
            return -self._eval(e[1], x)
        if kind in ("and", "or", "implies"):
            left, right = self._eval(e[1], x), self._eval(e[2], x)
            return min(left, right) if kind == "and" else max(left, right) if kind == "or" else max(-left, right)
        if kind in ("prev", "s_prev", "rise", "fall"):
            sample = self._eval(e[1], x)
            start = math.inf if kind in ("prev", "fall") else -math.inf
            before = self.state.get(e, start)
            self.state[e] = sample
            if kind in ("prev", "s_prev"):
                return before
            return min(-before, sample) if kind == "rise" else min(before, -sample)
        if kind in ("once", "hist") and e[1] is None:
            sample = self._eval(e[2], x)
            start = -math.inf if kind == "once" else math.inf
            out = max(sample, self.state.get(e, start)) if kind == "once" else min(sample, self.state.get(e, start))
            self.state[e] = out
            return out
        if kind in ("once", "hist"):
            a, b = e[1]
            sample = self._eval(e[2], x)
            buf = self._buffer(e, b + 1, -math.inf if kind == "once" else math.inf)
            buf.append(sample)
            # Folded from ±inf in RTAMT's order (so that a NaN falls as there;
            # a window with its bounds reversed is empty).
            out = -math.inf if kind == "once" else math.inf
            for i in range(b - a + 1):
                out = max(out, buf[i]) if kind == "once" else min(out, buf[i])
            return out
        if kind == "since" and e[1] is None:
            left, right = self._eval(e[2], x), self._eval(e[3], x)
            out = max(min(left, self.state.get(e, -math.inf)), right)
            self.state[e] = out
            return out
        if kind in ("since", "prec"):
            a, b = e[1]
            left, right = self._eval(e[2], x), self._eval(e[3], x)
            lefts = self._buffer((kind, "left", e), b + 1, math.inf)
            rights = self._buffer((kind, "right", e), b + 1, -math.inf)
            lefts.append(left)
            rights.append(right)
            out = -math.inf
            # Witnesses at t − b … t − a and the left operand after them (since),
            # or the pastified until's; folded in RTAMT's order.
            witnesses = range(b - a + 1) if kind == "since" else range(a, b + 1)
            for i in witnesses:
                held = math.inf
                for j in range(i + 1, b + 1) if kind == "since" else range(i):
                    held = min(held, lefts[j])
                out = max(out, min(held, rights[i]))
            return out
        raise AssertionError(kind)


def _unbounded_future(f) -> Optional[str]:
    kind = f[0]
    if kind in ("always", "eventually", "until", "unless") and f[1] is None:
        return {"unless": "until"}.get(kind, kind)
    for g in f[1:]:
        if isinstance(g, tuple) and g and isinstance(g[0], str):
            found = _unbounded_future(g)
            if found:
                return found
    return None


# ---------------------------------------------------------------- the specification classes


class StlAst:
    """RTAMT's parsed specification (`StlAst`): variables, constants, the
    formula, its sampling period and unit; what the interpreters read."""

    def __init__(self):
        self.spec: Optional[str] = None
        self.name = "STL Specification"
        self.unit = "s"
        self._vars: List[str] = []
        self._types: Dict[str, str] = {}
        self._io: Dict[str, str] = {}
        self._topics: Dict[str, str] = {}
        self._consts: Dict[str, float] = {}
        self._subspecs: List[str] = []
        self._tree = None
        self.out_var: Optional[str] = None

    def declare_var(self, name: str, type: str = "float") -> None:
        """A variable of the specification (`float`, `real`, `int`, `long` or `bool`)."""
        if type not in ("float", "real", "int", "long", "double", "bool", "complex"):
            raise RTAMTException(f"variables of type `{type}` are not signals stlc.rtamt can monitor")
        if name not in self._vars:
            self._vars.append(name)
        self._types[name] = type

    def declare_const(self, name: str, type: str, value: Any) -> None:
        """A constant, substituted into the formula."""
        self._consts[name] = float(value)

    def set_var_io_type(self, name: str, io_type: str) -> None:
        """Whether a variable is an `input` or an `output` (kept; IA-STL's
        semantics, which reads it, is RTAMT's own)."""
        if io_type not in ("input", "output"):
            raise RTAMTException(f"`{io_type}` is not an io type: input or output")
        self._io[name] = io_type

    def set_var_topic(self, name: str, topic: str) -> None:
        """The ROS topic a variable comes from (kept, for RTAMT4ROS-style wrappers)."""
        self._topics[name] = topic

    def add_sub_spec(self, text: str) -> None:
        """A named subformula `name = formula`, usable as a variable in the spec."""
        self._subspecs.append(text)

    def parse(self) -> None:
        """Parse `self.spec` with RTAMT's grammar."""
        if self.spec is None:
            raise RTAMTException("STL specification if empty")
        subs: Dict[str, Any] = {}
        for text in self._subspecs:
            p = _Parser(text, self._vars + list(subs), self._consts)
            body = p.spec()
            if p.out is None:
                raise RTAMTException(f"the sub-specification `{text}` needs a name: `name = formula`")
            subs[p.out] = body
        p = _Parser(self.spec, self._vars + list(subs), self._consts)
        tree = p.spec()
        self._tree = _inline(tree, subs)
        self.out_var = p.out

    def _require(self):
        if self._tree is None:
            raise RTAMTException("call parse() first")
        return self._tree


def _inline(f, subs: Dict[str, Any]):
    if not isinstance(f, tuple):
        return f
    if f[0] == "var" and f[1] in subs:
        return subs[f[1]]
    return tuple(_inline(x, subs) if isinstance(x, tuple) else x for x in f)


class _Interpreter:
    """What RTAMT's discrete-time interpreters share: the sampling period and
    its tolerance, and the count of samples off it."""

    def __init__(self):
        self.sampling_period: Any = 1
        self.sampling_period_unit = "s"
        self.sampling_tolerance = 0.1
        self.sampling_violation_counter = 0
        self._ast: Optional[StlAst] = None

    def set_sampling_period(self, period: Any = 1, unit: str = "s", tolerance: float = 0.1) -> None:
        """The period of the samples, in `unit` (`s`, `ms`, `us`, `ns`)."""
        if unit not in _NS:
            raise RTAMTException(f"unknown time unit `{unit}`: s, ms, us or ns")
        if tolerance < 0.0 or tolerance > 1.0:
            # RTAMT raises a plain Exception here, with these words.
            raise Exception("Tolerance must be in [0,1]")
        self.sampling_period = period
        self.sampling_period_unit = unit
        self.sampling_tolerance = tolerance

    def get_sampling_period(self) -> Any:
        """The sampling period in nanoseconds."""
        return self.sampling_period * _NS[self.sampling_period_unit]

    def get_sampling_frequency(self) -> float:
        """Samples per second."""
        return 1e9 * 1 / self.get_sampling_period()

    def _count(self, duration: float) -> None:
        # As RTAMT: the duration against the period in its own unit.
        tolerance = self.sampling_period * self.sampling_tolerance
        if duration < self.sampling_period - tolerance or duration > self.sampling_period + tolerance:
            self.sampling_violation_counter += 1

    def set_ast(self, ast: StlAst) -> None:
        """The parsed specification to monitor."""
        ast._require()
        self._ast = ast
        self.reset()

    def _tree(self, ordered: bool = True):
        if self._ast is None:
            raise RTAMTException("no specification: call set_ast() (or parse()) first")
        tree = self._ast._require()
        return _resolve(tree, self._ast.unit, Fraction(self.get_sampling_period()), ordered)

    def reset(self) -> None:
        self.sampling_violation_counter = 0


class StlDiscreteTimeOfflineInterpreter(_Interpreter):
    """RTAMT's offline discrete-time interpreter, on stlc."""

    def evaluate(self, dataset: Dict[str, Sequence[float]]) -> List[List[float]]:
        """Robustness at every sample: `[[time, robustness], …]`; `dataset` maps
        'time' and every variable to a sequence of samples (sample k is step k)."""
        if not isinstance(dataset, dict):
            raise TypeError("evaluate() takes a dict: {'time': [...], 'x': [...], ...} (RTAMT's discrete-time form)")
        if "time" not in dataset:
            raise RTAMTException("evaluate: The input does not contain the time field")
        tree = self._tree()
        times = list(dataset["time"])
        if not times:
            raise RTAMTException("evaluate: The input does not contain the time field")
        n = len(times)
        data: Dict[str, List[float]] = {}
        for v in sorted(_variables(tree), key=self._ast._vars.index):
            if v not in dataset:
                raise RTAMTException(f"the dataset has no variable `{v}`")
            column = [float(x) for x in dataset[v]]
            if len(column) != n:
                raise RTAMTException(f"the dataset's `{v}` has {len(column)} samples for {n} times")
            data[v] = column
        robustness = _Offline(data, n).values(tree)
        if n > 1:
            # (RTAMT counts the last interval between samples only.)
            self._count(times[-1] - times[-2])
        return [[t, r] for t, r in zip(times, robustness)]


class StlDiscreteTimeOnlineInterpreter(_Interpreter):
    """RTAMT's online discrete-time interpreter: past-time formulas, and
    future-time ones once pastified."""

    def __init__(self):
        super().__init__()
        self._online: Optional[_Online] = None
        self._pastified = False
        self._previous_time = 0.0
        self._updates = 0
        # The variables' last values: RTAMT keeps a variable an update leaves out.
        self._last: Dict[str, float] = {}

    def set_ast(self, ast: StlAst) -> None:
        """The parsed specification to monitor (not pastified yet)."""
        self._pastified = False
        super().set_ast(ast)

    def pastify(self) -> None:
        """Rewrite the formula with past-time operators, as RTAMT's pastifier
        does: on the bounds' bare numbers (RTAMT's pastifier drops their
        units), then read in the specification's unit over the period."""
        if self._ast is None:
            raise RTAMTException("no specification: call set_ast() (or parse()) first")
        unbounded = _unbounded_future(self._ast._require())
        if unbounded:
            raise RTAMTException(f"Cannot pastify an unbounded {unbounded}.")
        # The bounds are read over the period at the next update, as RTAMT reads them.
        self._pastified = True
        self._online = None

    def _pastified_monitor(self) -> "_Online":
        tree = _raw(self._ast._require())
        past = _unitless(_pastify(tree, _rtamt_horizon(tree)))
        return _Online(_resolve(past, self._ast.unit, Fraction(self.get_sampling_period()), ordered=False))

    def reset(self) -> None:
        """Forget the samples seen."""
        super().reset()
        self._online = None
        self._previous_time = 0.0
        self._updates = 0

    def update(self, time: Any, values: Sequence[Tuple[str, float]]) -> float:
        """The next sample (`[('x', 1.0), …]`): the robustness RTAMT's online
        monitor returns for it."""
        if self._online is None:
            if self._pastified:
                self._online = self._pastified_monitor()
            else:
                tree = self._tree(ordered=False)
                future = _first_future(tree)
                if future:
                    # As RTAMT: a future-time formula is monitored online after pastify().
                    raise RTAMTException(future)
                self._online = _Online(tree)
        row = self._row(self._online.tree, values)
        out = self._online.update(row)
        if self._updates > 0:
            self._count(time - self._previous_time)
        self._previous_time = time
        self._updates += 1
        return out

    def _row(self, tree, values) -> Dict[str, float]:
        row = self._last
        row.update({k: float(v) for k, v in (values.items() if isinstance(values, dict) else values)})
        missing = [v for v in _variables(tree) if v not in row]
        if missing:
            raise RTAMTException(f"update() is missing a value for {', '.join(sorted(missing))}")
        return row


class StlDiscreteTimeSpecification:
    """RTAMT's `StlDiscreteTimeSpecification`: the specification and both
    interpreters, offline (`evaluate`) and online (`update`), on stlc."""

    def __init__(self, semantics: Any = None, language: Any = None):
        self.ast = StlAst()
        self._offline = StlDiscreteTimeOfflineInterpreter()
        self._online = StlDiscreteTimeOnlineInterpreter()

    # The specification, as RTAMT's attributes.
    spec = property(lambda self: self.ast.spec, lambda self, v: setattr(self.ast, "spec", v))
    name = property(lambda self: self.ast.name, lambda self, v: setattr(self.ast, "name", v))
    unit = property(lambda self: self.ast.unit, lambda self, v: setattr(self.ast, "unit", v))
    out_var = property(lambda self: self.ast.out_var)

    def declare_var(self, name: str, type: str = "float") -> None:
        """A variable of the specification (`float`, `real`, `int`, `long` or `bool`)."""
        self.ast.declare_var(name, type)

    def declare_const(self, name: str, type: str, value: Any) -> None:
        """A constant, substituted into the formula."""
        self.ast.declare_const(name, type, value)

    def set_var_io_type(self, name: str, io_type: str) -> None:
        """Whether a variable is an `input` or an `output`."""
        self.ast.set_var_io_type(name, io_type)

    def set_var_topic(self, name: str, topic: str) -> None:
        """The ROS topic a variable comes from."""
        self.ast.set_var_topic(name, topic)

    def add_sub_spec(self, text: str) -> None:
        """A named subformula `name = formula`, usable as a variable in the spec."""
        self.ast.add_sub_spec(text)

    def parse(self) -> None:
        """Parse `self.spec`."""
        self.ast.parse()
        self._offline.set_ast(self.ast)
        self._online.set_ast(self.ast)

    def set_sampling_period(self, period: Any = 1, unit: str = "s", tolerance: float = 0.1) -> None:
        """The period of the samples: bounds with or without a unit become steps of it."""
        self._offline.set_sampling_period(period, unit, tolerance)
        self._online.set_sampling_period(period, unit, tolerance)

    def get_sampling_frequency(self) -> float:
        """Samples per second."""
        return self._online.get_sampling_frequency()

    @property
    def sampling_tolerance(self) -> float:
        return self._online.sampling_tolerance

    @property
    def sampling_violation_counter(self) -> int:
        return self._online.sampling_violation_counter + self._offline.sampling_violation_counter

    def evaluate(self, dataset: Dict[str, Sequence[float]]) -> List[List[float]]:
        """Offline robustness at every sample: `[[time, robustness], …]`."""
        self.ast._require()
        return self._offline.evaluate(dataset)

    def pastify(self) -> None:
        """Rewrite the formula with past-time operators for `update`, as RTAMT does."""
        self.ast._require()
        self._online.pastify()

    def reset(self) -> None:
        """Forget the samples `update` has seen."""
        self._online.reset()
        self._offline.reset()

    def update(self, time: Any, values: Any) -> Any:
        """The next sample (`update(t, [('x', 1.0), …])`); returns what RTAMT's
        online monitor returns for it, from the first sample on (after
        `pastify()` for a future-time formula).

        A chunk of samples is taken too, as streams arrive in batches: `time`
        an array and `values` a dict of arrays, a pandas DataFrame, a pyarrow
        RecordBatch or Table (a column per variable); the values for each
        sample come back as a list, the same as one `update` per sample."""
        self.ast._require()
        if np.ndim(time) == 0:
            return self._online.update(time, values)
        times = np.asarray(time, dtype=np.float64)
        names = sorted(_variables(self.ast._require()))
        columns = {}
        for name in names:
            column = _column(values, name)
            if column is None:
                raise RTAMTException(f"update() is missing a column for {name}")
            columns[name] = np.asarray(column, dtype=np.float64)
            if len(columns[name]) != len(times):
                raise RTAMTException(f"update(): `{name}` has {len(columns[name])} samples for {len(times)} times")
        return [self._online.update(float(t), [(name, float(columns[name][k])) for name in names]) for k, t in enumerate(times)]


def _column(values: Any, name: str) -> Any:
    """Variable `name`'s samples in a chunk: a dict, a list of (name, array)
    pairs, a DataFrame, or a pyarrow RecordBatch or Table."""
    if isinstance(values, dict):
        return values.get(name)
    if isinstance(values, (list, tuple)):
        return dict(values).get(name)
    if hasattr(values, "column_names") and hasattr(values, "column"):
        # pyarrow: a RecordBatch or a Table.
        return values.column(name).to_numpy() if name in values.column_names else None
    if hasattr(values, "columns") and name in values.columns:
        return values[name].to_numpy()
    return None


class StlDiscreteTimeOfflineSpecification(StlDiscreteTimeSpecification):
    """RTAMT's offline discrete-time specification (the same class here)."""


class StlDiscreteTimeOnlineSpecification(StlDiscreteTimeSpecification):
    """RTAMT's online discrete-time specification (the same class here)."""


# ---------------------------------------------------------------- RTAMT's online operator classes
#
# RTAMT exposes one class per online operator (`AndOperation().update(a, b)`);
# here each is the drop-in's own online evaluator over the operator applied to
# its operands.

class StlComparisonOperator(enum.Enum):
    """RTAMT's comparison operators, for `PredicateOperation`."""

    LESS = 0
    LEQ = 1
    EQUAL = 2
    NEQ = 3
    GREATER = 4
    GEQ = 5


_COMPARISON = {0: "<", 1: "<=", 2: "==", 3: "!==", 4: ">", 5: ">="}


class _Operation:
    """An online operator of RTAMT's: `update(*operands)` returns its value
    for the next step."""

    arity = 1
    shape: Any = None

    def __init__(self, *args):
        self._args = args
        self.reset()

    def _tree(self, operands):
        return self.shape(*operands)

    def reset(self) -> None:
        operands = [("var", f"_{i}") for i in range(self.arity)]
        self._online = _Online(self._tree(operands))

    def update(self, *samples):
        return self._online.update({f"_{i}": s for i, s in enumerate(samples)})


def _operation(name: str, arity: int, shape) -> type:
    return type(name, (_Operation,), {"arity": arity, "shape": staticmethod(shape), "__doc__": f"RTAMT's `{name}`, on the drop-in's online evaluator."})


_OPERATIONS = {
    "NotOperation": (1, lambda a: ("not", a)),
    "AndOperation": (2, lambda a, b: ("and", a, b)),
    "OrOperation": (2, lambda a, b: ("or", a, b)),
    "ImpliesOperation": (2, lambda a, b: ("implies", a, b)),
    "IffOperation": (2, lambda a, b: ("iff", a, b)),
    "XorOperation": (2, lambda a, b: ("xor", a, b)),
    "AbsOperation": (1, lambda a: ("abs", a)),
    "SqrtOperation": (1, lambda a: ("sqrt", a)),
    "ExpOperation": (1, lambda a: ("exp", a)),
    "PowOperation": (2, lambda a, b: ("pow", a, b)),
    "AdditionOperation": (2, lambda a, b: ("+", a, b)),
    "SubtractionOperation": (2, lambda a, b: ("-", a, b)),
    "MultiplicationOperation": (2, lambda a, b: ("*", a, b)),
    "DivisionOperation": (2, lambda a, b: ("/", a, b)),
    "PreviousOperation": (1, lambda a: ("prev", a)),
    "StrongPreviousOperation": (1, lambda a: ("s_prev", a)),
    "RiseOperation": (1, lambda a: ("rise", a)),
    "FallOperation": (1, lambda a: ("fall", a)),
    "OnceOperation": (1, lambda a: ("once", None, a)),
    "HistoricallyOperation": (1, lambda a: ("hist", None, a)),
    "SinceOperation": (2, lambda a, b: ("since", None, a, b)),
    # RTAMT's online always and eventually (over the samples so far).
    "AlwaysOperation": (1, lambda a: ("hist", None, a)),
    "EventuallyOperation": (1, lambda a: ("once", None, a)),
}
for _name, (_arity, _shape) in _OPERATIONS.items():
    globals()[_name] = _operation(_name, _arity, _shape)


class ConstantOperation(_Operation):
    """RTAMT's `ConstantOperation(value)`: the value at every step."""

    arity = 0

    def _tree(self, operands):
        return ("num", float(self._args[0]))


class PredicateOperation(_Operation):
    """RTAMT's `PredicateOperation(StlComparisonOperator.X)`: the comparison's robustness."""

    arity = 2

    def _tree(self, operands):
        return ("cmp", _COMPARISON[self._args[0].value], *operands)


class _TimedOperation(_Operation):
    kind = ""

    def _tree(self, operands):
        return (self.kind, (int(self._args[0]), int(self._args[1])), *operands)


OnceTimedOperation = type("OnceTimedOperation", (_TimedOperation,), {"arity": 1, "kind": "once", "__doc__": "RTAMT's `OnceTimedOperation(begin, end)`."})
HistoricallyTimedOperation = type("HistoricallyTimedOperation", (_TimedOperation,), {"arity": 1, "kind": "hist", "__doc__": "RTAMT's `HistoricallyTimedOperation(begin, end)`."})
SinceTimedOperation = type("SinceTimedOperation", (_TimedOperation,), {"arity": 2, "kind": "since", "__doc__": "RTAMT's `SinceTimedOperation(begin, end)`."})
PrecedesTimedOperation = type("PrecedesTimedOperation", (_TimedOperation,), {"arity": 2, "kind": "prec", "__doc__": "RTAMT's `PrecedesTimedOperation(begin, end)` (until, pastified)."})
