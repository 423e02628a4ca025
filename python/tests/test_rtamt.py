"""stlc.rtamt against RTAMT 0.4.10 itself: generated formulas in RTAMT's
syntax, generated traces, equal robustness within 1e-9."""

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


@pytest.mark.parametrize(
    "text, construct",
    [
        ("historically[0:2](a >= 1)", "historically"),
        ("once[0:2](a >= 1)", "once"),
        ("(a >= 1) since[0:2] (b >= 1)", "since"),
        ("always(a >= 1)", "unbounded `always`"),
        ("eventually(a >= 1)", "unbounded `eventually`"),
        ("(a >= 1) until (b >= 1)", "unbounded `until`"),
        ("(a >= 1) iff (b >= 1)", "iff"),
        ("(a >= 1) xor (b >= 1)", "xor"),
        ("a == 1", "=="),
        ("abs(a) >= 1", "abs"),
        ("rise(a >= 1)", "rise"),
        ("a * b >= 1", "no stlc translation"),
    ],
)
def test_what_stlc_does_not_cover_is_named(text, construct):
    with pytest.raises(drop_in.RTAMTException) as info:
        spec_of(drop_in, text)
    assert construct in str(info.value)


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
