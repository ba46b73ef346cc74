"""Run every benchmark in this folder (``make bench``)."""

import runpy
import sys
from pathlib import Path

here = Path(__file__).parent
sys.path.insert(0, str(here))
names = sys.argv[1:] or sorted(p.stem for p in here.glob("bench_*.py"))
for name in names:
    runpy.run_path(str(here / f"{name}.py"), run_name="__main__")
