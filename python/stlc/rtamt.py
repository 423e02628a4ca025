"""A drop-in for the bounded-future, discrete-time part of RTAMT.

    from stlc.rtamt import StlDiscreteTimeSpecification
    spec = StlDiscreteTimeSpecification()
    spec.declare_var('x', 'float')
    spec.spec = 'always[0:10](x >= 3)'
    spec.parse()
    spec.evaluate({'time': [0, 1, 2], 'x': [4.0, 5.0, 2.0]})   # [[t, robustness], …]

The specification is RTAMT's syntax: predicates over declared variables and
constants with `+ - * /`, `not`/`!`, `and`/`&`, `or`/`|`, `implies`/`->`,
`always`/`G`, `eventually`/`F` and `until`/`U` with an interval `[a:b]` (or
`[a,b]`; in steps, or in time units with `s`, `ms`, `us`, `ns` over the sampling
period), `next`/`X`, and an optional `name = ` before the formula. It is
translated into stlc's language and monitored by stlc, reproducing RTAMT's
semantics:

- offline, windows that reach past the end of the trace are cut there (an empty
  `always` is +inf, an empty `eventually` -inf), as stlc's `tail="truncate"`;
- RTAMT's until does not require its left operand at the step where the right
  one holds, stlc's does: `a until[t1:t2] b` is written as
  `a U[t1-1,t2-1] F[1,1] b` (and `b | …` when t1 = 0), which is RTAMT's until
  in robustness, not only in truth;
- strict and non-strict comparisons have the same robustness (RTAMT's too).

`update(t, [(name, value), …])` is RTAMT's online monitor after `pastify()`,
value for value from the first sample on: the formula rewritten with
past-time operators as RTAMT's pastifier rewrites it (each subformula delayed
to the horizon of the formula around it; windows that reach before the first
sample read ±inf, as RTAMT's buffers start), and evaluated as RTAMT's online
operators evaluate it. Where the rewriting is not the offline robustness
shifted by the horizon (a predicate under a delay is delayed twice by RTAMT's
pastifier; two equal subformulas share one operator's state), `update` gives
what RTAMT gives, not the offline value: it is a drop-in. Once a step is
decided and these effects are absent, it is the robustness at step t − L (L
the formula's horizon); `evaluate` is always the offline robustness.

What RTAMT has and stlc does not is an error naming the construct
(`RTAMTException`, an `stlc.StlError` as well): past-time operators
(`historically`, `once`, `since`, `prev`), unbounded `always`/`eventually`/
`until`, `unless`, `iff`, `xor`, `==`, `!==`, `rise`, `fall`, `abs`, `sqrt`,
`exp`, `pow`, and products of variables.
"""

from __future__ import annotations

import math
import re
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import Spec, StlError, parse

__all__ = ["StlDiscreteTimeSpecification", "StlDiscreteTimeOfflineSpecification", "RTAMTException"]


class RTAMTException(StlError):
    """A specification this drop-in cannot take (or one that does not parse),
    or a call RTAMT refuses; its text reads as RTAMT's exception's does."""

    def __str__(self) -> str:
        return f"RTAMT Exception: {self.args[0]} " if self.args else "RTAMT Exception has been raised"


def _first_future(f) -> Optional[str]:
    """RTAMT's name for the first future-time operator of `f` (outermost
    first, then left to right, as RTAMT's online monitor meets them), or None."""
    kind = f[0]
    if kind in ("always", "eventually", "until"):
        return f"Bounded {kind}"
    if kind == "next":
        return "Next"
    if kind == "cmp":
        return None
    for g in f[1:]:
        if isinstance(g, tuple):
            op = _first_future(g)
            if op:
                return op
    return None


def _unsupported(what: str) -> RTAMTException:
    return RTAMTException(f"stlc.rtamt does not support {what}: stlc covers the bounded-future, discrete-time part of RTAMT")


# ---------------------------------------------------------------- lexer and parser

_TOKEN = re.compile(
    r"\s*(?:(?P<num>\d+\.\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|\d+(?:[eE][-+]?\d+)?)"
    r"|(?P<id>[A-Za-z_][A-Za-z0-9_.]*)|(?P<op><->|->|>=|<=|!==|==|[-+*/()\[\]:,<>=!&|]))"
)

_UNSUPPORTED_WORDS = {
    "historically": "the past-time operator `historically`",
    "H": "the past-time operator `historically` (H)",
    "once": "the past-time operator `once`",
    "O": "the past-time operator `once` (O)",
    "since": "the past-time operator `since`",
    "S": "the past-time operator `since` (S)",
    "prev": "the past-time operator `prev`",
    "P": "the past-time operator `prev` (P)",
    "unless": "`unless`",
    "iff": "`iff`",
    "xor": "`xor`",
    "rise": "`rise`",
    "fall": "`fall`",
    "abs": "`abs` (stlc's predicates are affine)",
    "sqrt": "`sqrt` (stlc's predicates are affine)",
    "exp": "`exp` (stlc's predicates are affine)",
    "pow": "`pow` (stlc's predicates are affine)",
}

_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9, "ps": 1e-12}


class _Parser:
    """Recursive descent over RTAMT's precedence (loosest first): `->`, `or`,
    `and`, `until`, then the prefix operators; comparisons; `+ -`; `* /`
    (right-associative, as RTAMT parses `a / 2 * 4`)."""

    def __init__(self, text: str, variables: Sequence[str], constants: Dict[str, float], period: float):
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
        self.period = period

    def peek(self, k: int = 0) -> Tuple[str, str]:
        return self.tokens[self.i + k] if self.i + k < len(self.tokens) else ("end", "")

    def take(self, value: Optional[str] = None) -> Tuple[str, str]:
        tok = self.peek()
        if value is not None and tok[1] != value:
            raise RTAMTException(f"expected `{value}`, found `{tok[1] or 'the end'}`")
        self.i += 1
        return tok

    def at(self, *values: str) -> bool:
        return self.peek()[1] in values

    def spec(self):
        # An optional `name = ` before the formula.
        if self.peek()[0] == "id" and self.peek(1)[1] == "=":
            self.i += 2
        f = self.implies()
        if self.peek()[0] != "end":
            raise RTAMTException(f"unexpected `{self.peek()[1]}` after the formula")
        return f

    def implies(self):
        # Left-associative, as RTAMT parses `a -> b -> c`: `(a -> b) -> c`.
        left = self.disjunction()
        while self.at("->", "implies"):
            self.take()
            left = ("implies", left, self.disjunction())
        if self.at("<->", "iff"):
            raise _unsupported("`iff`")
        if self.at("xor"):
            raise _unsupported("`xor`")
        return left

    def disjunction(self):
        args = [self.conjunction()]
        while self.at("or", "|"):
            self.take()
            args.append(self.conjunction())
        return args[0] if len(args) == 1 else ("or", *args)

    def conjunction(self):
        args = [self.until()]
        while self.at("and", "&"):
            self.take()
            args.append(self.until())
        return args[0] if len(args) == 1 else ("and", *args)

    def until(self):
        left = self.prefix()
        if self.at("until", "U"):
            self.take()
            if not self.at("["):
                raise _unsupported("unbounded `until`")
            a, b = self.interval()
            return ("until", a, b, left, self.prefix())
        if self.at("unless", "since", "S"):
            raise _unsupported(_UNSUPPORTED_WORDS[self.peek()[1]])
        return left

    def prefix(self):
        word = self.peek()[1]
        if word in ("not", "!"):
            self.take()
            return ("not", self.prefix())
        if word in ("always", "G", "eventually", "F"):
            self.take()
            if not self.at("["):
                raise _unsupported(f"unbounded `{word}`")
            a, b = self.interval()
            return ("always" if word in ("always", "G") else "eventually", a, b, self.prefix())
        if word in ("next", "X"):
            self.take()
            return ("next", self.prefix())
        if word in _UNSUPPORTED_WORDS and self.peek()[0] == "id" and (self.peek(1)[1] in ("(", "[") or word in ("historically", "once", "prev", "rise", "fall")):
            raise _unsupported(_UNSUPPORTED_WORDS[word])
        if word == "(" and self._parenthesised_formula():
            self.take("(")
            f = self.implies()
            self.take(")")
            return f
        return self.comparison()

    def _parenthesised_formula(self) -> bool:
        """A `(` opens a formula (not an arithmetic term) when what it closes is
        followed by no comparison operator."""
        depth = 0
        for k in range(self.i, len(self.tokens)):
            v = self.tokens[k][1]
            if v == "(":
                depth += 1
            elif v == ")":
                depth -= 1
                if depth == 0:
                    nxt = self.tokens[k + 1][1] if k + 1 < len(self.tokens) else ""
                    return nxt not in (">=", "<=", ">", "<", "==", "!==", "+", "-", "*", "/")
        return True

    def interval(self) -> Tuple[int, int]:
        self.take("[")
        a = self.bound()
        if not self.at(":", ","):
            raise RTAMTException(f"expected `:` in the interval, found `{self.peek()[1]}`")
        self.take()
        b = self.bound()
        self.take("]")
        if b < a:
            raise RTAMTException(f"the interval [{a}:{b}] is empty")
        return a, b

    def bound(self) -> int:
        kind, value = self.take()
        if kind != "num":
            raise RTAMTException(f"expected a number in the interval, found `{value}`")
        v = float(value)
        if self.peek()[0] == "id" and self.peek()[1] in _UNITS:
            v = v * _UNITS[self.take()[1]] / self.period
        steps = round(v)
        if abs(steps - v) > 1e-9 * max(1.0, abs(v)) or steps < 0:
            raise RTAMTException(f"the bound {value} is not a whole number of sampling periods")
        return int(steps)

    def comparison(self):
        left = self.additive()
        op = self.peek()[1]
        if op in ("==", "!=="):
            raise _unsupported(f"`{op}`")
        if op not in (">=", "<=", ">", "<"):
            raise RTAMTException(f"expected a comparison, found `{op or 'the end'}`")
        self.take()
        return ("cmp", ">=" if op in (">=", ">") else "<=", left, self.additive())

    def additive(self):
        left = self.multiplicative()
        while self.at("+", "-"):
            op = self.take()[1]
            left = (op, left, self.multiplicative())
        return left

    def multiplicative(self):
        left = self.unary()
        if self.at("*", "/"):
            op = self.take()[1]
            return (op, left, self.multiplicative())
        return left

    def unary(self):
        if self.at("-"):
            self.take()
            return ("neg", self.unary())
        kind, value = self.take()
        if kind == "num":
            return ("num", float(value))
        if value == "(":
            e = self.additive()
            self.take(")")
            return e
        if kind == "id":
            if value in _UNSUPPORTED_WORDS:
                raise _unsupported(_UNSUPPORTED_WORDS[value])
            if value in self.constants:
                return ("num", self.constants[value])
            if value in self.variables:
                return ("var", value)
            raise RTAMTException(f"the variable `{value}` is not declared (declare_var)")
        raise RTAMTException(f"unexpected `{value or 'the end'}`")


# ---------------------------------------------------------------- translation and the start of a trace


def _term(e) -> str:
    kind = e[0]
    if kind == "num":
        return repr(e[1]) if e[1] >= 0 else f"({e[1]!r})"
    if kind == "var":
        return e[1]
    if kind == "neg":
        return f"(-{_term(e[1])})"
    return f"({_term(e[1])} {kind} {_term(e[2])})"


def _stl(f) -> str:
    """stlc text of the RTAMT formula `f`, fully parenthesised."""
    kind = f[0]
    if kind == "cmp":
        return f"({_term(f[2])} {f[1]} {_term(f[3])})"
    if kind == "not":
        return f"(!{_stl(f[1])})"
    if kind in ("and", "or"):
        op = " & " if kind == "and" else " | "
        return "(" + op.join(_stl(g) for g in f[1:]) + ")"
    if kind == "implies":
        return f"({_stl(f[1])} -> {_stl(f[2])})"
    if kind in ("always", "eventually"):
        return f"({'G' if kind == 'always' else 'F'}[{f[1]},{f[2]}] {_stl(f[3])})"
    if kind == "next":
        return f"(G[1,1] {_stl(f[1])})"
    if kind == "until":
        a, b, left, right = f[1], f[2], _stl(f[3]), _stl(f[4])
        # RTAMT: max over t' in [t+a, t+b] of min(right(t'), left on [t, t')).
        if b == 0:
            return right
        shifted = f"({left} U[{max(a, 1) - 1},{b - 1}] (F[1,1] {right}))"
        return f"({right} | {shifted})" if a == 0 else shifted
    raise AssertionError(kind)


def _horizon(f) -> int:
    kind = f[0]
    if kind == "cmp":
        return 0
    if kind == "not":
        return _horizon(f[1])
    if kind in ("and", "or", "implies"):
        return max(_horizon(g) for g in f[1:])
    if kind in ("always", "eventually"):
        return f[2] + _horizon(f[3])
    if kind == "next":
        return 1 + _horizon(f[1])
    if kind == "until":
        return f[2] + max(_horizon(f[3]), _horizon(f[4]))
    raise AssertionError(kind)


# ---------------------------------------------------------------- the specification classes


class StlDiscreteTimeSpecification:
    """RTAMT's `StlDiscreteTimeSpecification`, offline and online, on stlc."""

    def __init__(self, semantics: Any = None, language: Any = None):
        self.spec: str = ""
        self.name = "rtamt"
        self._vars: List[str] = []
        self._types: Dict[str, str] = {}
        self._consts: Dict[str, float] = {}
        self._period = 1.0
        self._formula = None
        self._stl: Optional[Spec] = None
        self._online = None
        self._pastified = False

    def declare_var(self, name: str, type: str = "float") -> None:
        """A variable of the specification (`float`, `real`, `int` or `long`)."""
        if type not in ("float", "real", "int", "long", "double"):
            raise _unsupported(f"variables of type `{type}`")
        if name not in self._vars:
            self._vars.append(name)
        self._types[name] = type

    def declare_const(self, name: str, type: str, value: Any) -> None:
        """A constant, substituted into the formula."""
        self._consts[name] = float(value)

    def set_sampling_period(self, period: float, unit: str = "s", tolerance: float = 0.1) -> None:
        """The period of the samples: bounds with a time unit become steps of it."""
        if unit not in _UNITS:
            raise RTAMTException(f"unknown time unit `{unit}`")
        if not 0 <= tolerance <= 1:
            # RTAMT raises a plain Exception here, with these words.
            raise Exception("Tolerance must be in [0,1]")
        self._period = float(period) * _UNITS[unit]

    def parse(self) -> None:
        """Parse `self.spec` and translate it into an stlc spec."""
        self._formula = _Parser(self.spec, self._vars, self._consts, self._period).spec()
        self._pastified = False
        used = sorted(_variables(self._formula), key=self._vars.index)
        states = used or self._vars[:1]
        if not states:
            raise RTAMTException("the specification has no variables (declare_var)")
        text = f"model signals {{\n    state {', '.join(states)};\n}}\n\nspec rtamt for signals = {_stl(self._formula)};\n"
        try:
            self._stl = parse(text, name="<rtamt spec>").spec("rtamt")
        except StlError as e:
            raise RTAMTException(f"the specification `{self.spec}` has no stlc translation: {e.message}") from None
        self._states = states
        self.reset()

    def _require(self) -> None:
        if self._stl is None:
            raise RTAMTException("call parse() first")

    def evaluate(self, dataset: Dict[str, Sequence[float]]) -> List[List[float]]:
        """Offline robustness at every sample: `[[time, robustness], …]`.

        `dataset` maps 'time' and every variable to a sequence of samples;
        sample k is step k."""
        self._require()
        if not isinstance(dataset, dict):
            raise TypeError("evaluate() takes a dict: {'time': [...], 'x': [...], ...} (RTAMT's discrete-time form)")
        if "time" not in dataset:
            raise RTAMTException("the dataset has no 'time'")
        times = list(dataset["time"])
        data = {}
        for v in self._states:
            if v not in dataset:
                raise RTAMTException(f"the dataset has no variable `{v}`")
            data[v] = np.asarray(dataset[v], dtype=np.float64)
        if not times:
            return []
        result = self._stl.monitor(data, tail="truncate")
        return [[t, float(r)] for t, r in zip(times, result.robustness)]

    def pastify(self) -> None:
        """Rewrite the formula with past-time operators for `update`, as RTAMT does."""
        self._require()
        self._online = _Pastified(self._formula)
        self._pastified = True

    def reset(self) -> None:
        """Forget the samples `update` has seen."""
        self._online = _Pastified(self._formula) if self._formula is not None else None

    def update(self, time: Any, values: Sequence[Tuple[str, float]]) -> float:
        """The next sample (`[('x', 1.0), …]`); returns what RTAMT's pastified
        monitor returns for it, from the first sample on: windows reaching
        before the first sample read ±inf, and RTAMT's rewriting is kept as it
        is (a predicate under a delay is delayed twice, equal subformulas share
        one operator). Where neither applies, after the first L samples, it is
        the robustness at step t − L."""
        self._require()
        future = None if self._pastified else _first_future(self._formula)
        if future:
            # As RTAMT: a future-time formula is monitored online after pastify().
            raise RTAMTException(f"{future} operator not implemented in STL online monitor.")
        row = dict(values)
        missing = [v for v in self._states if v not in row]
        if missing:
            raise RTAMTException(f"update() is missing a value for {', '.join(missing)}")
        return self._online.update({v: float(row[v]) for v in self._states})


class StlDiscreteTimeOfflineSpecification(StlDiscreteTimeSpecification):
    """RTAMT's offline discrete-time specification (the same class here)."""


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


# ---------------------------------------------------------------- RTAMT's online monitor
#
# RTAMT 0.4.10 monitors online by rewriting the formula with past-time
# operators (rtamt/pastifier/stl/pastifier.py) and evaluating the result with
# stateful operators (rtamt/semantics/stl/discrete_time/online/). The rules
# below restate both, for the constructs the drop-in takes, so that `update`
# returns RTAMT's values from the first sample on.


def _binary(f):
    """RTAMT's parse tree: `a and b and c` is `(a and b) and c`."""
    if not isinstance(f, tuple):
        return f
    if f[0] in ("and", "or") and len(f) > 3:
        return _binary((f[0], (f[0], *f[1:-1]), f[-1]))
    return tuple(_binary(x) for x in f)


def _rtamt_horizon(f) -> int:
    """RTAMT's horizon of a (binary) formula: how far into the future it reads."""
    kind = f[0]
    if kind == "cmp":
        return 0
    if kind in ("not", "next"):
        # (RTAMT counts no step for `next`.)
        return _rtamt_horizon(f[1])
    if kind in ("and", "or", "implies"):
        return max(_rtamt_horizon(f[1]), _rtamt_horizon(f[2]))
    if kind in ("always", "eventually"):
        return _rtamt_horizon(f[3]) + f[2]
    if kind == "until":
        return max(_rtamt_horizon(f[3]), _rtamt_horizon(f[4])) + f[2]
    raise AssertionError(kind)


def _delay_term(e, h: int):
    """A term visited with remaining horizon h: variables and arithmetic are
    read h steps late (`once[h,h]`), constants are not."""
    kind = e[0]
    if kind == "num" or (kind == "neg" and e[1][0] == "num"):
        # (RTAMT reads `-1` as one literal.)
        return e
    if kind == "var":
        return ("once", h, h, e) if h > 0 else e
    # Arithmetic: its operands at their own (zero) horizon, the result delayed.
    inner = (kind, *(_delay_term(x, 0) for x in e[1:]))
    return ("once", h, h, inner) if h > 0 else inner


def _pastify(f, h: int):
    """The past-time form of `f` read with remaining horizon `h` (negative
    after a `next` at the top: then nothing is delayed)."""
    kind = f[0]
    if kind == "cmp":
        # RTAMT visits the operands with the remaining horizon and delays the
        # predicate by it as well.
        pred = ("cmp", f[1], _delay_term(f[2], h), _delay_term(f[3], h))
        return ("once", h, h, pred) if h > 0 else pred
    if kind in ("not", "and", "or", "implies"):
        own = _rtamt_horizon(f)
        node = (kind, *(_pastify(g, own) for g in f[1:]))
        return ("once", h - own, h - own, node) if h > own else node
    if kind == "next":
        # RTAMT reads `next φ` as φ one step less late.
        return _pastify(f[1], h - 1)
    if kind in ("always", "eventually"):
        a, b = f[1], f[2]
        node = _pastify(f[3], h - b)
        if b - a > 0:
            node = ("hist" if kind == "always" else "once", 0, b - a, node)
        return node
    if kind == "until":
        a, b = f[1], f[2]
        return ("prec", a, b, _pastify(f[3], h - b), _pastify(f[4], h - b))
    raise AssertionError(kind)


class _Pastified:
    """The pastified formula with RTAMT's online operators. Operators are kept
    per subformula, as RTAMT keeps them per node name: equal subformulas share
    one (and RTAMT updates it once for each)."""

    def __init__(self, formula):
        f = _binary(formula)
        self.tree = _pastify(f, _rtamt_horizon(f))
        self.state: Dict[Any, Any] = {}

    def update(self, sample: Dict[str, float]) -> float:
        return self._eval(self.tree, sample)

    def _buffer(self, node, size: int, fill: float):
        import collections

        if node not in self.state:
            self.state[node] = collections.deque([fill] * size, maxlen=size)
        return self.state[node]

    def _eval(self, e, x: Dict[str, float]) -> float:
        kind = e[0]
        if kind == "num":
            return e[1]
        if kind == "var":
            return x[e[1]]
        if kind == "neg":
            return -self._eval(e[1], x)
        if kind in ("+", "-", "*", "/"):
            left, right = self._eval(e[1], x), self._eval(e[2], x)
            return left + right if kind == "+" else left - right if kind == "-" else left * right if kind == "*" else left / right
        if kind == "cmp":
            left, right = self._eval(e[2], x), self._eval(e[3], x)
            return left - right if e[1] == ">=" else right - left
        if kind == "not":
            return -self._eval(e[1], x)
        if kind in ("and", "or", "implies"):
            left, right = self._eval(e[1], x), self._eval(e[2], x)
            return min(left, right) if kind == "and" else max(left, right) if kind == "or" else max(-left, right)
        if kind in ("once", "hist"):
            a, b = e[1], e[2]
            sample = self._eval(e[3], x)
            buf = self._buffer(e, b + 1, -math.inf if kind == "once" else math.inf)
            buf.append(sample)
            out = -math.inf if kind == "once" else math.inf
            for i in range(b - a + 1):
                out = max(out, buf[i]) if kind == "once" else min(out, buf[i])
            return out
        if kind == "prec":
            a, b = e[1], e[2]
            left, right = self._eval(e[3], x), self._eval(e[4], x)
            lefts = self._buffer(("prec-left", e), b + 1, math.inf)
            rights = self._buffer(("prec-right", e), b + 1, -math.inf)
            lefts.append(left)
            rights.append(right)
            out = -math.inf
            for i in range(a, b + 1):
                held = math.inf
                for j in range(i):
                    held = min(held, lefts[j])
                out = max(out, min(held, rights[i]))
            return out
        raise AssertionError(kind)
