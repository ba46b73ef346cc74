"""Closed-loop poles and stability-degree grids: flexarm (exact) vs numpy eigenvalues and mpmath.findroot.

Targets: all closed-loop poles in |s_hat| <= 2000 in at most 10 ms; a 50 x 50 (k, k_I) grid of exact
stability degrees (``stability_degree_grid``: all points at once) faster than the 20-pair eigenvalue grid.
Peers, timed in the same run:
  * numpy.linalg.eigvals of the equivalent N-mode state-space model (Eq. 26 truncation; 2N+1 states)
    -- same number of poles in the region (N = 14) and a large model (N = 400), with its error;
  * mpmath.findroot (double precision) polishing the same poles of the exact equation from flexarm's
    first-order guesses.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import mpmath as mp
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import best_of, report  # noqa: E402

from flexarm import PAPER_ARM  # noqa: E402
from flexarm.control.plant import truncated_plant  # noqa: E402
from flexarm.control.poles import closed_loop_poles  # noqa: E402
from flexarm.control.stability import stability_degree, stability_degree_grid  # noqa: E402


def mp_poles(k, ki, starts):
    mp.mp.dps = 17
    l = PAPER_ARM.length

    def chi(s):
        b = mp.sqrt(-1j * s)
        N = (1 - k) * (mp.cosh(b) * mp.sin(b) + mp.sinh(b) * mp.cos(b)) + k * (mp.sin(b) + mp.sinh(b))
        return (2 * l * s * mp.sin(b) * mp.sinh(b) / b**2 + ki * l * N / b) * mp.exp(-abs(b.real) - abs(b.imag))

    return np.array([complex(mp.findroot(chi, mp.mpc(z))) for z in starts])


def main():
    k, ki, R = 0.4, 7.533, 2000.0
    closed_loop_poles(k, ki, radius=R)
    t_flex = best_of(lambda: closed_loop_poles(k, ki, radius=R), repeat=7)
    t_flex_nocheck = best_of(lambda: closed_loop_poles(k, ki, radius=R, count_check=False), repeat=7)
    cl = closed_loop_poles(k, ki, radius=R)
    exact = cl.s_hat
    rows = []
    for N in (14, 400):
        tp = truncated_plant(k, N, kind="modes")
        t_eig = best_of(lambda tp=tp: tp.closed_loop_poles(ki), repeat=7)
        ev = tp.closed_loop_poles(ki)
        ev = ev[(ev.imag >= 0) & (np.abs(ev) <= R)]
        err = max(float(np.min(np.abs(ev - p))) for p in exact)
        rows.append({"case": f"poles |s|<={R:g}: numpy eigvals, {N}-mode model", "flexarm_s": t_flex,
                     "peer_s": t_eig, "ratio_peer_over_flexarm": t_eig / t_flex, "peer_max_error": err})
    starts = np.array(exact) * (1 + 1e-6)
    t0 = time.perf_counter()
    mpv = mp_poles(k, ki, starts)
    t_mp = time.perf_counter() - t0
    rows.append({"case": f"poles |s|<={R:g}: mpmath.findroot ({len(exact)} roots)", "flexarm_s": t_flex,
                 "peer_s": t_mp, "ratio_peer_over_flexarm": t_mp / t_flex,
                 "peer_max_error": float(np.max(np.abs(mpv - exact)))})
    rows.append({"case": "same, flexarm without the argument-principle count", "flexarm_s": t_flex_nocheck,
                 "peer_s": float("nan"), "ratio_peer_over_flexarm": float("nan"), "peer_max_error": float("nan")})

    # 50 x 50 grid of exact stability degrees
    ks = np.linspace(-1.0, 0.45, 50)
    kis = np.geomspace(0.5, 30.0, 50)
    t0 = time.perf_counter()
    grid = stability_degree_grid(ks, kis)
    t_grid = time.perf_counter() - t0
    # spot check against the point-by-point function
    idx = [(0, 49), (25, 25), (49, 0), (10, 40)]
    spot = max(abs(stability_degree(ks[i], kis[j]).value - grid[i, j]) for i, j in idx)
    t0 = time.perf_counter()
    grid_tr = np.array([[stability_degree(truncated_plant(kk, 20), x).value for x in kis] for kk in ks])
    t_grid_tr = time.perf_counter() - t0
    rows.append({"case": "50x50 (k, k_I) stability degrees: exact vs 20-pair eigvals", "flexarm_s": t_grid,
                 "peer_s": t_grid_tr, "ratio_peer_over_flexarm": t_grid_tr / t_grid,
                 "peer_max_error": float(np.max(np.abs(grid_tr - grid)))})
    report("closedloop", rows, notes=(
        f"targets: poles in |s_hat| <= 2000 <= 10 ms (measured {t_flex * 1e3:.2f} ms, {len(exact)} upper-half poles, "
        f"count {cl.count_check['winding_number']}); 50x50 grid faster than the 20-pair peer (measured {t_grid:.2f} s, "
        f"k in [-1, 0.45], k_I in [0.5, 30]; grid vs point-by-point max diff {spot:.1e}); "
        "peer_max_error = distance of the peer's poles / stability "
        "degrees from the exact ones"))


if __name__ == "__main__":
    main()
