"""Run RTAMT's own test suite against stlc.rtamt.

    python python/tools/rtamt_suite.py RTAMT_CHECKOUT [--markdown]

RTAMT_CHECKOUT is a checkout of nickovic/rtamt at the code PyPI ships as
rtamt 0.4.10 (branch `175-pype-release`, commit c16d3ac); its files stay there.
The tests `import rtamt` and RTAMT's module paths; here every one of them is
stlc.rtamt, so each test runs against the drop-in, unmodified. The tests in
scope are those of RTAMT's discrete-time STL specifications and interpreters;
the others are listed with the reason they are not, and counted.

Prints one row per file (in scope, passed, out of scope and why) and the
failures; exits 1 when an in-scope test fails.
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

import pytest

# Files outside the scope of a discrete-time STL drop-in, and why.
OUT_OF_SCOPE = {
    "api/test_iastl_dense_time_online_specification.py": "IA-STL (interface-aware STL), RTAMT's own semantics",
    "api/test_iastl_discrete_time_offline_specification.py": "IA-STL (interface-aware STL), RTAMT's own semantics",
    "api/test_iastl_discrete_time_online_specification.py": "IA-STL (interface-aware STL), RTAMT's own semantics",
    "api/test_ltl_discrete_time_online_specification.py": "RTAMT's LTL front end (`LtlDiscreteTimeSpecification`)",
    "api/test_stl_dense_time_offline_specification.py": "dense time",
    "api/test_stl_dense_time_online_specification.py": "dense time",
    "api/test_stl_pastification.py": "the text of RTAMT's pastified formula (its printer's output)",
    "api/test_object_vars.py": "dense time, and ROS message objects as variables",
    "api/test_spec.py": "dense time, and RTAMT's specification class hierarchy",
    "explanation/test_explanation.py": "RTAMT's explanation of dense-time verdicts",
    "general/test_enums.py": "RTAMT's internal enumerations",
    "issues/test_issue_156_until_key_error_problem.py": "dense time",
    "issues/test_issue_170_dense_time.py": "dense time",
    "issues/test_issue_foceta.py": "dense time",
    "issues/test_issue_173_constant.py": "dense time",
    "issues/test_issue_84_pastification_offline.py": "dense time (and no test function)",
    "issues/test_issue_boolean_dense.py": "dense time",
    "oper/test_intersection_offline_dense_time.py": "dense time",
    "oper/test_stl_ct_boolean_and_temporal_online.py": "continuous (dense) time",
    "semantics/test_stl_dense_time_offline_evaluation.py": "dense time",
    "semantics/test_stl_dense_time_online_update.py": "dense time",
}

# RTAMT's module paths the in-scope tests import.
MODULES = [
    "rtamt",
    "rtamt.spec", "rtamt.spec.stl", "rtamt.spec.stl.discrete_time", "rtamt.spec.stl.discrete_time.specification",
    "rtamt.syntax", "rtamt.syntax.ast", "rtamt.syntax.ast.parser", "rtamt.syntax.ast.parser.stl",
    "rtamt.syntax.ast.parser.stl.specification_parser",
    "rtamt.semantics", "rtamt.semantics.stl", "rtamt.semantics.stl.discrete_time",
    "rtamt.semantics.stl.discrete_time.offline", "rtamt.semantics.stl.discrete_time.offline.interpreter",
    "rtamt.semantics.stl.discrete_time.online", "rtamt.semantics.stl.discrete_time.online.interpreter",
    "rtamt.semantics.enumerations", "rtamt.semantics.enumerations.comp_op",
    "rtamt.semantics.arithmetic", "rtamt.semantics.arithmetic.discrete_time", "rtamt.semantics.arithmetic.discrete_time.online",
    *(f"rtamt.semantics.arithmetic.discrete_time.online.{op}_operation" for op in ("abs", "addition", "division", "exp", "multiplication", "pow", "sqrt", "subtraction")),
    *(f"rtamt.semantics.stl.discrete_time.online.{op}_operation" for op in (
        "always", "and", "constant", "eventually", "fall", "historically", "historically_timed", "iff", "implies", "not", "once", "once_timed",
        "or", "precedes_timed", "predicate", "previous", "rise", "since", "since_timed", "strong_previous", "xor")),
    "rtamt.exception", "rtamt.exception.exception",
]


def test_count(path: Path) -> int:
    """Test functions of a file, counted without importing it (an
    out-of-scope file imports modules the drop-in does not have)."""
    tree = ast.parse(path.read_text())
    return sum(isinstance(n, ast.FunctionDef) and n.name.startswith("test") for n in ast.walk(tree))


class Collector:
    def __init__(self):
        self.results: dict = {}

    def pytest_runtest_logreport(self, report):
        if report.when == "call" or (report.when == "setup" and report.outcome != "passed"):
            rel = report.nodeid.split("::")[0]
            self.results[report.nodeid] = (rel, report.outcome, str(report.longrepr).splitlines()[-1] if report.failed else "")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkout", type=Path, help="a checkout of nickovic/rtamt at c16d3ac")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    parser.add_argument("--reference", action="store_true", help="run the same tests on the installed RTAMT instead (the baseline)")
    args = parser.parse_args()
    root = (args.checkout / "tests" / "python").resolve()
    if not root.is_dir():
        print(f"{args.checkout}: no tests/python here (a checkout of nickovic/rtamt?)", file=sys.stderr)
        return 2
    if not args.reference:
        from stlc import rtamt as facade

        for name in MODULES:
            sys.modules[name] = facade
    files = sorted(p.relative_to(root).as_posix() for p in root.rglob("test_*.py"))
    in_scope_files = [f for f in files if f not in OUT_OF_SCOPE]
    collector = Collector()
    pytest.main([str(root / f) for f in in_scope_files] + ["-q", "-p", "no:cacheprovider", "--rootdir", str(root)], plugins=[collector])
    rows: dict = {}
    for rel, outcome, _ in collector.results.values():
        row = rows.setdefault(rel, [0, 0])
        row[0] += 1
        row[1] += outcome == "passed"
    in_scope = sum(r[0] for r in rows.values())
    passed = sum(r[1] for r in rows.values())
    reasons: dict = {}
    for rel in files:
        if rel in OUT_OF_SCOPE:
            reasons[OUT_OF_SCOPE[rel]] = reasons.get(OUT_OF_SCOPE[rel], 0) + test_count(root / rel)
    out = sum(reasons.values())
    bar = "|" if args.markdown else " "
    print()
    print(f"{bar} file {bar} in scope {bar} passed {bar}" if args.markdown else "file  in-scope  passed")
    if args.markdown:
        print("|---|---:|---:|")
    for rel in sorted(rows):
        print(f"{bar} {rel} {bar} {rows[rel][0]} {bar} {rows[rel][1]} {bar}" if args.markdown else f"{rel}  {rows[rel][0]}  {rows[rel][1]}")
    print(f"{bar} **all** {bar} {in_scope} {bar} {passed} {bar}" if args.markdown else f"all  {in_scope}  {passed}")
    print()
    print(f"out of scope: {out} tests")
    for w, k in sorted(reasons.items(), key=lambda x: -x[1]):
        print(f"- {k}: {w}")
    failures = [(nodeid, msg) for nodeid, (_, outcome, msg) in collector.results.items() if outcome != "passed"]
    if failures:
        print("\nfailing:")
        for nodeid, msg in failures:
            print(f"- {nodeid}: {msg}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
