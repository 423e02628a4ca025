"""stlc.rtamt against RTAMT 0.4.10 itself: generated formulas in RTAMT's
syntax, generated traces, equal robustness within 1e-9."""

import math
import os
import random
import warnings

import pytest

from stlc import rtamt as drop_in

if os.environ.get("STLC_REQUIRE_RTAMT"):
    import rtamt  # CI installs it: a missing RTAMT is a failure there, not a skip
else:
    rtamt = pytest.importorskip("rtamt")


def formula(rng, depth):
    """A random formula in RTAMT's syntax over a and b."""
    if depth == 0 or rng.random() < 0.25:
        c = rng.choice([-1, 0, 0.5, 1, 2])
        return rng.choice([f"(a >= {c})", f"(b <= {c})", f"(a - b >= {c})", f"(a + 2*b > {c})", f"(b < {c})"])
    i = (rng.randint(0, 2), rng.randint(0, 3))
    interval = f"[{i[0]}:{i[0] + i[1]}]"
    op = rng.choice(["not", "and", "or", "implies", "always", "eventually", "until", "next", "G", "F", "&", "|", "->", "!"])
    sub = lambda: formula(rng, depth - 1)  # noqa: E731
    if op in ("not", "!"):
        return f"{op}({sub()})"
    if op in ("always", "eventually", "G", "F"):
        return f"{op}{interval}({sub()})"
    if op == "next":
        return f"next({sub()})"
    if op == "until":
        return f"(({sub()}) until{interval} ({sub()}))"
    return f"(({sub()}) {op} ({sub()}))"


def spec_of(module, text):
    s = module.StlDiscreteTimeSpecification()
    s.declare_var("a", "float")
    s.declare_var("b", "float")
    s.spec = text
    s.parse()
    return s


def test_offline_robustness_equals_rtamts():
    rng = random.Random(11)
    warnings.filterwarnings("ignore")
    checked = 0
    for _ in range(120):
        text = formula(rng, 3)
        n = rng.randint(1, 14)
        data = {"time": list(range(n)), "a": [rng.choice([-2, -1, 0, 0.5, 1, 1.5, 3]) + rng.random() * 0.1 for _ in range(n)], "b": [rng.uniform(-3, 3) for _ in range(n)]}
        try:
            expected = spec_of(rtamt, text).evaluate(data)
        except Exception:
            continue  # RTAMT's own parser rejects some arithmetic; nothing to compare
        got = spec_of(drop_in, text).evaluate(data)
        assert [t for t, _ in got] == [t for t, _ in expected]
        for (t, x), (_, y) in zip(expected, got):
            assert x == y or abs(x - y) <= 1e-9, (text, t, x, y)
        checked += 1
    assert checked > 80
    # Chains parse as RTAMT parses them: `a -> b -> c` is `(a -> b) -> c`.
    data = {"time": list(range(8)), "a": [rng.uniform(-2, 2) for _ in range(8)], "b": [rng.uniform(-2, 2) for _ in range(8)]}
    for text in ["(a >= 1) -> (b >= 1) -> (eventually[0:2](a >= 0))", "(a >= 1) and (b >= 1) or (b <= 0)"]:
        assert spec_of(drop_in, text).evaluate(data) == spec_of(rtamt, text).evaluate(data), text


def test_online_update_equals_rtamts_from_the_first_sample():
    # RTAMT's pastified monitor value for value: windows before the first
    # sample (±inf), a predicate under a delay delayed twice, equal
    # subformulas sharing one operator, `next` as RTAMT reads it.
    rng = random.Random(5)
    texts = [
        "always[0:3](a >= 1)",
        "(a >= 0) until[2:4] (b >= 1)",
        "(eventually[0:3](always[0:1](a >= b + 1))) implies (b <= 2)",
        "(always[0:2](a >= 1)) and (always[0:2](a >= 1))",
        "(a >= 1) and next(b >= 1)",
        "(a >= 1) -> (b >= 1) -> (eventually[0:2](a >= 0))",
        "(a >= 1) and (b >= 1) and (eventually[0:2](a >= 0))",
    ]
    texts += [formula(rng, 3) for _ in range(150)]
    compared = 0
    for text in texts:
        try:
            theirs = spec_of(rtamt, text)
            theirs.pastify()
        except Exception:
            continue  # RTAMT's own parser rejects some arithmetic; nothing to compare
        ours = spec_of(drop_in, text)
        ours.pastify()
        for t in range(20):
            a, b = rng.choice([-2, -1, 0, 0.5, 1, 1.5, 3]) + rng.random() * 0.1, rng.uniform(-3, 3)
            x = theirs.update(t, [("a", a), ("b", b)])
            y = ours.update(t, [("a", a), ("b", b)])
            assert x == y or abs(x - y) <= 1e-9, (text, t, x, y)
        compared += 1
    assert compared > 120
    # After a step is decided, a formula without those effects is the offline
    # robustness shifted by its horizon.
    ours = spec_of(drop_in, "always[0:3](a >= 1)")
    ours.pastify()
    a = [rng.uniform(-1, 3) for _ in range(12)]
    online = [ours.update(t, [("a", v), ("b", 0.0)]) for t, v in enumerate(a)]
    offline = [r for _, r in spec_of(drop_in, "always[0:3](a >= 1)").evaluate({"time": list(range(12)), "a": a, "b": [0.0] * 12})]
    assert online[3:] == offline[: 12 - 3]


# ---------------------------------------------------------------- the whole language, at three sampling periods

# (period, unit, bounds that are whole steps of it, bounds that are not)
PERIODS = [
    (1, "s", ["0", "1", "2", "3", "1s", "2000ms", "0s"], ["0.5", "1500ms"]),
    (500, "ms", ["0", "0.5", "1", "1.5", "500ms", "1s", "1000ms"], ["0.25", "100ms"]),
    (100, "ms", ["0", "0.1", "0.2", "0.5", "100ms", "300ms", "0.3s"], ["0.05", "250ms"]),
]


def term(rng, depth):
    if depth == 0 or rng.random() < 0.4:
        return rng.choice(["a", "b", "1", "2.5", "-1", "c"])
    op = rng.choice(["+", "-", "*", "/", "abs", "pow", "sqrt", "exp"])
    if op == "abs":
        return f"abs({term(rng, depth - 1)})"
    if op == "sqrt":
        return f"sqrt(abs({term(rng, depth - 1)}))"
    if op == "exp":
        return f"exp({rng.choice(['a', 'b', '1'])} / 4)"
    if op == "pow":
        return f"pow({rng.choice(['2', '1.5'])}, {rng.choice(['a', 'b'])})"
    if op == "/":
        return f"({term(rng, depth - 1)} / {rng.choice(['2', '3', '4'])})"
    return f"({term(rng, depth - 1)} {op} {term(rng, depth - 1)})"


def full_formula(rng, depth, bounds):
    """A random formula over a and b using all of RTAMT's discrete-time STL."""
    if depth == 0 or rng.random() < 0.2:
        if rng.random() < 0.15:
            return term(rng, 1)  # a term is a formula
        op = rng.choice([">=", "<=", ">", "<", "==", "!=="])
        return f"({term(rng, 1)} {op} {term(rng, 1)})"
    lo, hi = sorted([rng.choice(bounds), rng.choice(bounds)], key=lambda v: _seconds(v))
    interval = rng.choice([f"[{lo}:{hi}]", f"[{lo},{hi}]", ""]) if rng.random() < 0.9 else ""
    sub = lambda: full_formula(rng, depth - 1, bounds)  # noqa: E731
    op = rng.choice(["not", "always", "eventually", "once", "historically", "next", "prev", "s_next", "s_prev", "rise", "fall",
                     "and", "or", "implies", "iff", "xor", "until", "since", "unless", "->", "&", "|"])
    if op in ("not", "next", "prev", "s_next", "s_prev"):
        return f"{op}({sub()})"
    if op in ("rise", "fall"):
        return f"{op}({sub()})"
    if op in ("always", "eventually", "once", "historically"):
        return f"{op}{interval}({sub()})"
    if op in ("until", "since"):
        return f"(({sub()}) {op}{interval} ({sub()}))"
    if op == "unless":
        return f"(({sub()}) unless{interval or '[0:1]'} ({sub()}))"
    return f"(({sub()}) {op} ({sub()}))"


def _seconds(bound):
    for unit, scale in (("ms", 1e-3), ("s", 1.0)):
        if bound.endswith(unit):
            return float(bound[: -len(unit)]) * scale
    return float(bound)


def spec_at(module, text, period, unit):
    s = module.StlDiscreteTimeSpecification()
    s.declare_var("a", "float")
    s.declare_var("b", "float")
    s.declare_const("c", "float", 0.5)
    s.set_sampling_period(period, unit)
    s.spec = text
    return s


def outcome(action):
    """What an action gives: ("value", v), or ("raises", the exception's class name)."""
    try:
        return ("value", action())
    except Exception as e:  # noqa: BLE001 - the exception is what is compared
        return ("raises", type(e).__name__)


def same(x, y) -> bool:
    if x is None or y is None:
        return x is y
    if isinstance(x, list):
        return len(x) == len(y) and all(same(p, q) for p, q in zip(x, y))
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    return x == y or abs(x - y) <= 1e-9 * max(1.0, abs(x))


FORMULAS = int(os.environ.get("STLC_RTAMT_FORMULAS", "150"))


@pytest.mark.parametrize("period, unit, whole, broken", PERIODS)
def test_every_construct_at_every_period_equals_rtamt(period, unit, whole, broken):
    """Offline and online, RTAMT and the drop-in give the same values (or both
    raise) on generated formulas using every operator, bounds with and without
    units, whole steps of the period and not; sampled at the period."""
    warnings.filterwarnings("ignore")
    rng = random.Random(period)
    compared = {"offline": 0, "online": 0, "raises": 0}
    for k in range(FORMULAS):
        text = full_formula(rng, 3, whole + (broken if k % 10 == 0 else []))
        # (RTAMT's offline monitor fails on one sample, an UnboundLocalError: not compared.)
        n = rng.randint(2, 12)
        dt = period * {"s": 1.0, "ms": 1e-3}[unit]
        data = {"time": [i * dt for i in range(n)], "a": [rng.choice([-2, -1, 0, 0.5, 1, 2]) + rng.random() * 0.1 for _ in range(n)],
                "b": [rng.uniform(-3, 3) for _ in range(n)]}
        theirs, ours = spec_at(rtamt, text, period, unit), spec_at(drop_in, text, period, unit)
        parsed = outcome(theirs.parse)
        if parsed[0] == "raises":
            continue  # RTAMT's own parser refuses it (e.g. a term where it wants a formula): nothing to compare
        ours.parse()
        expected, got = outcome(lambda: theirs.evaluate(data)), outcome(lambda: ours.evaluate(data))
        assert expected[0] == got[0] and (got[0] == "raises" or same(expected[1], got[1])), (text, data, expected, got)
        compared["offline" if got[0] == "value" else "raises"] += 1
        # Online: past-time formulas directly, future-time ones after pastify().
        online = []
        for module in (rtamt, drop_in):
            probe = spec_at(module, text, period, unit)
            probe.parse()
            future = outcome(lambda: probe.update(0, [("a", 0.0), ("b", 0.0)]))[0] == "raises"
            s = spec_at(module, text, period, unit)
            s.parse()
            steps = [outcome(s.pastify)] if future else []
            online.append(steps + [outcome(lambda t=t: s.update(t * dt, [("a", data["a"][t]), ("b", data["b"][t])])) for t in range(n)])
        for x, y in zip(*online):
            assert x[0] == y[0] and (x[0] == "raises" or same(x[1], y[1])), (text, online)
        compared["online"] += 1
    assert compared["offline"] > FORMULAS // 3 and compared["online"] > FORMULAS // 3, compared


def test_undeclared_variables_and_missing_data():
    s = drop_in.StlDiscreteTimeSpecification()
    s.declare_var("a", "float")
    s.spec = "always[0:1](c >= 1)"
    with pytest.raises(drop_in.RTAMTException, match="`c` is not declared"):
        s.parse()
    s.spec = "always[0:1](a >= 1)"
    s.parse()
    with pytest.raises(drop_in.RTAMTException, match="no variable `a`"):
        s.evaluate({"time": [0, 1]})


def test_update_before_pastify_and_a_bad_tolerance_are_refused_as_rtamt_refuses_them():
    """RTAMT's online monitor takes a future-time formula only after
    pastify(): update() before it raises, naming the first future operator it
    meets; a formula without one is monitored. A sampling tolerance outside
    [0, 1] is refused. The drop-in raises where RTAMT does, with its words."""
    texts = ["always[0:2](a >= 3)", "eventually[0:2](a >= 3)", "(a >= 3) until[0:2] (b >= 1)", "next(a >= 3)", "not(always[1:2](a >= 3))",
             "always[0:1](eventually[0:1](a >= 3))", "eventually[0:1](always[0:1](a >= 3))", "(eventually[0:1](a >= 3)) or (always[0:1](b >= 3))",
             "(a >= 3) and (b <= 1)", "a + b >= 2"]
    for text in texts:
        theirs, ours = spec_of(rtamt, text), spec_of(drop_in, text)
        outcome = []
        for s in (theirs, ours):
            try:
                outcome.append(("value", s.update(0, [("a", 4.0), ("b", 0.5)])))
            except Exception as e:  # noqa: BLE001 - the exception is what is compared
                outcome.append(("raises", str(e)))
        assert outcome[0] == outcome[1], text
        ours.pastify()
        ours.update(0, [("a", 4.0), ("b", 0.5)])
    for tolerance in [1.5, -0.1, 0.0, 0.5, 1.0]:
        outcome = []
        for module in (rtamt, drop_in):
            try:
                module.StlDiscreteTimeSpecification().set_sampling_period(1, "s", tolerance)
                outcome.append("ok")
            except Exception as e:  # noqa: BLE001
                outcome.append(str(e))
        assert outcome[0] == outcome[1], tolerance


def test_update_takes_chunks_as_one_update_per_sample():
    """A batch of samples (arrays, a DataFrame, a RecordBatch) gives the values
    of one update per sample, past-time and pastified future-time alike."""
    pd = pytest.importorskip("pandas")
    pa = pytest.importorskip("pyarrow")
    rng = random.Random(3)
    n = 50
    a, b = [rng.uniform(-2, 2) for _ in range(n)], [rng.uniform(-2, 2) for _ in range(n)]
    for text in ["once[0:3](a >= b) and historically(b <= 1.5)", "always[0:2](a >= 0) or ((a >= 1) since[1:3] (b <= 0))"]:
        one = spec_of(drop_in, text)
        one.pastify()
        expected = [one.update(t, [("a", a[t]), ("b", b[t])]) for t in range(n)]
        for chunk in ({"a": a, "b": b}, pd.DataFrame({"a": a, "b": b}), pa.record_batch({"a": a, "b": b}), pa.table({"a": a, "b": b})):
            s = spec_of(drop_in, text)
            s.pastify()
            got = s.update(list(range(20)), _head(chunk, 20))
            got += s.update(list(range(20, n)), _tail(chunk, 20))
            assert got == expected, (text, type(chunk))


def _head(chunk, k):
    return {name: v[:k] for name, v in chunk.items()} if isinstance(chunk, dict) else chunk.iloc[:k] if hasattr(chunk, "iloc") else chunk.slice(0, k)


def _tail(chunk, k):
    return {name: v[k:] for name, v in chunk.items()} if isinstance(chunk, dict) else chunk.iloc[k:] if hasattr(chunk, "iloc") else chunk.slice(k)
