"""Every ```python block of README.md and docs/user-guide.md runs as printed, and its comments name real attributes.

A block runs in a fresh namespace, in a temporary working directory (blocks that write files write there). A
comment of the form ``name = ...  # .attr, .other, ...`` promises that ``name`` has those attributes: checked.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", ROOT / "docs" / "user-guide.md"]
_FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)
_ATTR_COMMENT = re.compile(r"^(\w+)\s*=.*#\s*(\.\w+(?:\s*,\s*(?:\.\w+|\.\.\.))*)")


def _blocks():
    out = []
    for doc in DOCS:
        for i, m in enumerate(_FENCE.finditer(doc.read_text(encoding="utf-8"))):
            line = doc.read_text(encoding="utf-8")[: m.start()].count("\n") + 1
            out.append(pytest.param(doc, m.group(1), id=f"{doc.name}:{line}", marks=pytest.mark.slow if i == 0 and
                                    doc.name == "user-guide.md" else ()))
    return out


def test_the_docs_have_python_blocks():
    assert len(_blocks()) >= 3


@pytest.mark.parametrize("doc, code", _blocks())
def test_python_block_runs_as_printed(doc, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    ns = {"__name__": "__main__"}
    exec(compile(code, f"{doc.name} block", "exec"), ns)
    for line in code.splitlines():
        m = _ATTR_COMMENT.match(line)
        if not m:
            continue
        obj = ns[m.group(1)]
        for attr in re.findall(r"\.(\w+)", m.group(2)):
            assert hasattr(obj, attr), f"{doc.name}: the comment of {line.strip()!r} names .{attr}, which " \
                                       f"{type(obj).__name__} does not have"
    assert not any(p.name.startswith(".") and p.suffix == ".tmp" for p in Path(os.getcwd()).rglob("*"))
