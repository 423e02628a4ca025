#!/usr/bin/env python3
"""The API reference of docs/python.md, from the package's signatures and
docstrings: `python python/tools/api_doc.py` rewrites the part between the
`<!-- api:begin -->` and `<!-- api:end -->` markers; `--check` fails when it is
out of date (the tests run it)."""

import inspect
import os
import sys
import textwrap

DOC = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "python.md")
BEGIN, END = "<!-- api:begin -->", "<!-- api:end -->"


def entry(name, obj, level):
    out = []
    sig = ""
    if callable(obj) and not inspect.isclass(obj):
        try:
            params = inspect.signature(obj).parameters.values()
        except (TypeError, ValueError):
            params = []
        shown = [p.name if p.default is inspect.Parameter.empty else f"{p.name}={p.default!r}" for p in params if p.name != "self"]
        shown = [f"**{p.name}" if p.kind is inspect.Parameter.VAR_KEYWORD else s for p, s in zip([p for p in params if p.name != "self"], shown)]
        sig = f"({', '.join(shown)})"
    out.append(f"{'#' * level} `{name}{sig}`\n")
    doc = inspect.getdoc(obj)
    if doc:
        out.append(textwrap.dedent(doc).strip() + "\n")
    return out


def reference():
    import stlc

    lines = []
    for name in stlc.__all__:
        obj = getattr(stlc, name)
        if name == "__version__":
            continue
        if inspect.isclass(obj):
            lines += entry(name, obj, 3)
            for member, value in vars(obj).items():
                if member.startswith("_") or not (callable(value) or isinstance(value, property)):
                    continue
                lines += entry(f"{name}.{member}", value, 4)
        else:
            lines += entry(name, obj, 3)
    import stlc.rtamt
    import stlc.spark

    for module in (stlc.rtamt, stlc.spark):
        lines.append(f"### `{module.__name__}`\n")
        for name in module.__all__:
            obj = getattr(module, name)
            if isinstance(obj, str):
                lines.append(f"#### `{module.__name__}.{name}`\n\n`{obj}`\n")
                continue
            lines += entry(f"{module.__name__}.{name}", obj, 4)
            if inspect.isclass(obj):
                for member, value in vars(obj).items():
                    if not member.startswith("_") and callable(value):
                        lines += entry(f"{name}.{member}", value, 5)
    return "\n".join(lines).rstrip() + "\n"


def main():
    with open(DOC, encoding="utf-8") as f:
        text = f.read()
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    new = f"{head}{BEGIN}\n\n{reference()}\n{END}{tail}"
    if "--check" in sys.argv:
        if new != text:
            print("docs/python.md is out of date: run python python/tools/api_doc.py", file=sys.stderr)
            return 1
        return 0
    with open(DOC, "w", encoding="utf-8") as f:
        f.write(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
