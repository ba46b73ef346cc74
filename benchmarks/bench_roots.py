"""Root finding: flexarm vs mpmath.findroot on the same roots at the same tolerance.

Target: 10,000 roots of N(beta, 0.4) in at most 10 ms, at least 100x
faster than mpmath per root.
"""

from __future__ import annotations

import sys
from pathlib import Path

import mpmath as mp
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import best_of, report  # noqa: E402

from flexarm import clamped_pinned_roots, force_pole_roots, output_zero_roots  # noqa: E402


def mpmath_roots(k, idx, starts, tol=1e-12):
    """mpmath.findroot (secant) on the scaled N, double precision, same 1e-12 relative tolerance."""
    mp.mp.dps = 17
    c = mp.mpf(k) / (1 - mp.mpf(k))

    def f(b):
        return (mp.cosh(b) * mp.sin(b) + mp.cos(b) * mp.sinh(b) + c * (mp.sin(b) + mp.sinh(b))) * mp.exp(-b)

    out = []
    for x0 in starts[idx]:
        out.append(float(mp.findroot(f, mp.mpf(x0) * (1 + 1e-6), tol=(tol * x0) ** 2)))
    return np.array(out)


def main():
    k = 0.4
    count = 10_000
    output_zero_roots(count, k)  # warm-up
    t_flex = best_of(lambda: output_zero_roots(count, k), repeat=7)
    r = output_zero_roots(count, k)
    rng = np.random.default_rng(0)
    idx = np.sort(rng.choice(count, 200, replace=False))
    mp_vals = None

    def run_mp():
        nonlocal mp_vals
        mp_vals = mpmath_roots(k, idx, r.beta)

    t_mp = best_of(run_mp, repeat=1)
    per_flex = t_flex / count
    per_mp = t_mp / idx.size
    agree = float(np.max(np.abs(mp_vals - r.beta[idx]) / r.beta[idx]))
    rows = [
        {"case": "N(beta,0.4)=0, n=1..10000", "flexarm_s": t_flex, "flexarm_per_root_s": per_flex,
         "mpmath_per_root_s": per_mp, "ratio_per_root": per_mp / per_flex, "max_rel_diff": agree},
    ]
    for name, fn in [("tan c = tanh c, 10000", lambda: clamped_pinned_roots(count)),
                     ("force poles eps=0.053, 10000", lambda: force_pole_roots(count, 0.0529568))]:
        fn()
        rows.append({"case": name, "flexarm_s": best_of(fn, repeat=7), "flexarm_per_root_s": best_of(fn, 3) / count,
                     "mpmath_per_root_s": float("nan"), "ratio_per_root": float("nan"), "max_rel_diff": float("nan")})
    report("roots", rows, notes=f"target: 10000 roots <= 10 ms (measured {t_flex * 1e3:.2f} ms); "
           f">= 100x faster per root than mpmath (measured {per_mp / per_flex:.0f}x)")


if __name__ == "__main__":
    main()
