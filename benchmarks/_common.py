"""Small helpers for the benchmarks: best-of timing and a results table.

Benchmarks are not tests: they print side-by-side ratios against a named peer
measured in the same run (machines here are noisy) and write
``benchmarks/results/<name>.json``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path


def best_of(fn, repeat=5, number=1):
    """Best wall time of ``repeat`` runs of ``number`` calls (seconds per call)."""
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t) / number)
    return best


def report(name: str, rows: list[dict], notes: str = "") -> None:
    keys = list(rows[0])
    widths = [max(len(k), *(len(_fmt(r[k])) for r in rows)) for k in keys]
    print(f"\n== {name} ==")
    print("  ".join(k.ljust(w) for k, w in zip(keys, widths, strict=True)))
    for r in rows:
        print("  ".join(_fmt(r[k]).ljust(w) for k, w in zip(keys, widths, strict=True)))
    if notes:
        print(notes)
    out = Path(__file__).parent / "results"
    out.mkdir(exist_ok=True)
    (out / f"{name}.json").write_text(json.dumps({"rows": rows, "notes": notes}, indent=2))


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)
