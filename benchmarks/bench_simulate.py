"""Simulation engines: flexarm vs python-control forced_response and mpmath.invertlaplace, same cases.

Targets:
* modal engine, N = 200 modes, Fig. 5 case, 0..2 s at 10 kHz output: under 0.5 s;
* python-control ``forced_response`` on the same N-pair product model built the ordinary way
  (zpk -> ss -> feedback): the largest N it handles before overflow/NaN, and its time at N = 4
  against the product engine;
* ``mpmath.invertlaplace`` (Talbot) of the exact closed loop at 10 time points: accuracy and time.
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import best_of, report  # noqa: E402

from flexarm import PAPER_ARM, paper, transfer_function  # noqa: E402
from flexarm.simulate import samples, simulate  # noqa: E402
from flexarm.simulate.scenarios import fig5  # noqa: E402

K, KI = paper.K_SIM, paper.K_I
ARM = PAPER_ARM
T_OUT = np.linspace(0.0, 2.0, 20001)  # 10 kHz


def modal_fig5(N, estimate=False, t=T_OUT):
    return simulate(**fig5(), modes=N, t=t, estimate_error=estimate)


def control_model(N):
    """The N-pair product closed loop lambda/y_d the ordinary way: zpk -> ss -> feedback (physical s)."""
    import control

    T, l = ARM.T, ARM.length

    def zpk(tf):
        z, p = tf.zero_z(N), (np.arange(1, N + 1) * np.pi) ** 4
        zeros = np.concatenate([1j * np.sqrt(z + 0j), -1j * np.sqrt(z + 0j)]) / T
        poles = np.concatenate([1j * np.sqrt(p), -1j * np.sqrt(p)]) / T
        return control.zpk(zeros, poles, tf.dcgain() * float(np.prod(p / z).real))

    gy = zpk(transfer_function("y", k=K, arm=ARM))
    gl = zpk(transfer_function("lambda", arm=ARM))
    C = control.tf([KI * l / T], [1, 0])
    return control.ss(gl) * control.feedback(control.ss(C), control.ss(gy))


def control_run(N, t=T_OUT):
    import control

    H = control_model(N)
    yd = 1 - np.exp(-10 * t)
    return control.forced_response(H, t, yd).outputs


def bench_modal():
    modal_fig5(200)  # warm-up
    t200 = best_of(lambda: modal_fig5(200), repeat=3)
    t200e = best_of(lambda: modal_fig5(200, estimate=True), repeat=1)
    t1000 = best_of(lambda: modal_fig5(1000), repeat=1)
    ref = modal_fig5(400)
    err = float(np.max(np.abs(modal_fig5(200).lam - ref.lam)))
    return [
        {"case": "modal N=200, Fig. 5, 0..2 s @ 10 kHz", "seconds": t200, "target_s": 0.5,
         "ratio_to_target": t200 / 0.5, "lambda_change_N_to_2N": err},
        {"case": "  same, with error estimate (N/2, N, 2N)", "seconds": t200e, "target_s": float("nan"),
         "ratio_to_target": float("nan"), "lambda_change_N_to_2N": float("nan")},
        {"case": "modal N=1000, same case", "seconds": t1000, "target_s": float("nan"),
         "ratio_to_target": float("nan"), "lambda_change_N_to_2N": float("nan")},
    ]


def bench_control():
    rows = []
    largest_finite = largest_accurate = 0
    for N in range(1, 13):
        mine = simulate(K, KI, method="product", modes=N, t=T_OUT, reference=samples(T_OUT, 1 - np.exp(-10 * T_OUT)),
                        estimate_error=False)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            try:
                out = control_run(N)
                status = "ok"
            except Exception as e:  # noqa: BLE001 - we report what the peer does
                out, status = None, f"{type(e).__name__}"
            elapsed = time.perf_counter() - t0
        finite = out is not None and bool(np.all(np.isfinite(out)))
        err = float(np.max(np.abs(out - mine.lam))) if finite else float("nan")
        if finite:
            largest_finite = N
        if finite and err < 1e-3:
            largest_accurate = N
        if not finite and status == "ok":
            status = "NaN/inf"
        rows.append({"N": N, "control_status": status, "control_s": elapsed, "max_abs_diff_lambda_vs_flexarm": err})
    # timing at N = 4
    t_ctrl = best_of(lambda: control_run(4), repeat=3)
    ref4 = samples(T_OUT, 1 - np.exp(-10 * T_OUT))
    t_mine = best_of(lambda: simulate(K, KI, method="product", modes=4, t=T_OUT, reference=ref4,
                                      estimate_error=False), repeat=3)
    return rows, largest_finite, largest_accurate, t_ctrl, t_mine


def bench_mpmath(dps_list=(15, 30)):
    import mpmath as mp

    T, l = ARM.T, ARM.length
    a = 10 * T

    def lam(s):
        b = mp.sqrt(-1j * s)
        P = mp.cosh(b) * mp.sin(b) + mp.cos(b) * mp.sinh(b)
        Q = mp.sin(b) + mp.sinh(b)
        S = mp.sin(b) * mp.sinh(b)
        gy = b / (2 * l) * ((1 - K) * P + K * Q) / S
        gl = b / (2 * l) * Q / S
        return gl * KI * l / (s + KI * l * gy) * (1 / s - 1 / (s + a))

    tp = np.linspace(0.2, 2.0, 10)
    grid = np.concatenate([[0.0], tp])
    mine = modal_fig5(256, t=grid)
    t_mine = best_of(lambda: modal_fig5(256, t=grid), repeat=3)
    err_mine = float(np.max(np.abs(mine.lam[1:] - modal_fig5(512, t=grid).lam[1:])))
    rows = []
    for dps in dps_list:
        mp.mp.dps = dps
        t0 = time.perf_counter()
        vals = np.array([float(mp.invertlaplace(lam, x / T, method="talbot")) for x in tp])
        elapsed = time.perf_counter() - t0
        rows.append({"method": f"mpmath.invertlaplace talbot (dps {dps}), 10 points", "seconds": elapsed,
                     "max_abs_error_lambda": float(np.max(np.abs(vals - mine.lam[1:])))})
    mp.mp.dps = 15
    rows.append({"method": "flexarm modal N=256, same 10 points", "seconds": t_mine, "max_abs_error_lambda": err_mine})
    return rows


def main():
    rows = bench_modal()
    report("simulate_modal", rows, notes=f"target: N = 200 at 10 kHz under 0.5 s (measured {rows[0]['seconds']:.3f} s)")
    crow, nf, na, t_ctrl, t_mine = bench_control()
    report("simulate_vs_python_control", crow,
           notes=(f"python-control (zpk -> ss -> feedback -> forced_response): largest N with finite output {nf}, "
                  f"largest N within 1e-3 N of the product engine {na}; at N = 4: python-control {t_ctrl:.4f} s, "
                  f"flexarm product engine {t_mine:.4f} s, ratio {t_ctrl / t_mine:.1f}x"))
    rows = bench_mpmath()
    ratios = ", ".join(f"{r['seconds'] / rows[-1]['seconds']:.0f}x" for r in rows[:-1])
    report("simulate_vs_mpmath", rows,
           notes=(f"time ratios mpmath/flexarm: {ratios}; mpmath error measured against the modal engine, whose own "
                  "error is its change from N = 256 to 512 (and which agrees with an independent Bromwich integral "
                  "to 2e-6, tests/simulate/test_simulate_modal.py)"))


if __name__ == "__main__":
    main()
