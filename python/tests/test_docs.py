"""Every Python example in the README and docs/ runs as written: each
```python block is extracted and run from the repository's root, the blocks of
one file in order in one namespace (a later block may use an earlier one's
names, as a reader does). A block that needs a Spark session runs in the Spark
step of CI (`STLC_SPARK=1`), where one can be started."""

import os
import re
import sys

import pytest

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
DOCS = ["README.md"] + sorted(os.path.join("docs", f) for f in os.listdir(os.path.join(ROOT, "docs")) if f.endswith(".md"))


def blocks(path):
    with open(os.path.join(ROOT, path), encoding="utf-8") as f:
        text = f.read()
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_the_docs_have_python_examples():
    assert sum(len(blocks(d)) for d in DOCS) >= 5


@pytest.mark.parametrize("doc", [d for d in DOCS if blocks(d)])
def test_every_python_example_runs_as_written(doc, monkeypatch):
    pytest.importorskip("stlpy")
    monkeypatch.chdir(ROOT)
    namespace = {"__name__": "__docs__"}
    ran = 0
    for i, code in enumerate(blocks(doc)):
        if "stlc.spark" in code:
            if not os.environ.get("STLC_SPARK"):
                continue
            # Spark's Python workers: this interpreter, which has stlc.
            monkeypatch.setenv("PYSPARK_PYTHON", sys.executable)
        try:
            exec(compile(code, f"{doc} block {i + 1}", "exec"), namespace)
        except Exception as e:  # noqa: BLE001 - the block's own error is the report
            pytest.fail(f"{doc}, Python block {i + 1} fails: {type(e).__name__}: {e}\n{code}")
        ran += 1
    assert ran > 0
    spark = namespace.get("spark")
    if spark is not None:
        spark.stop()
