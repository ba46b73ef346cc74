"""The sampled-data loop: flexarm's exact discrete poles and time stepper against python-control, in one run.

Case: k = 0.4, k_I = 7.533, 1 kHz, point sampler (the value just before the update), backward Euler, no delay,
Kelvin-Voigt damping zeta_1 = 1e-3. Peer: python-control with the N-mode model built the ordinary way -- a
continuous StateSpace (controllable canonical form per mode), ``control.sample_system(..., "zoh")``, the input
delayed by one sample for the left-limit sample, the discrete integrator, ``control.feedback``, then ``poles()``
and ``forced_response``. Reported: times, the ratio, and the peer's error against the exact spectral radius
(every mode, certified) and against flexarm's response at the sample instants.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import best_of, report  # noqa: E402

from flexarm import PAPER_ARM  # noqa: E402
from flexarm.control.sampled import sampled_poles  # noqa: E402
from flexarm.model.sampling import SampleHold  # noqa: E402
from flexarm.simulate import SampledController, simulate  # noqa: E402

K, KI, RATE, ZETA = 0.4, 7.533, 1000.0, 1e-3


def peer_loop(N):
    """The N-mode digital loop in python-control (physical time, SI)."""
    import control

    arm = PAPER_ARM
    l, T = arm.length, arm.T
    m = np.arange(1, N + 1)
    w = (m * np.pi) ** 2 / T                     # rad/s
    A_m = (2 / l) * (1 - K + K * (-1.0) ** m)
    c_hat = 2 * ZETA / np.pi**2 * T              # s
    a, b = c_hat * w**2, w**2
    n = 2 * N
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    C = np.zeros((1, n))
    for i in range(N):
        A[2 * i, 2 * i + 1] = 1
        A[2 * i + 1, 2 * i] = -b[i]
        A[2 * i + 1, 2 * i + 1] = -a[i]
        B[2 * i + 1, 0] = 1
        C[0, 2 * i] = -A_m[i] * b[i]
        C[0, 2 * i + 1] = -A_m[i] * a[i]
    D = np.array([[1 / l + A_m.sum()]])
    h = 1 / RATE
    plant = control.sample_system(control.ss(A, B, C, D), h, method="zoh")
    # the sample just before the update: y_k = C x_k + D u_{k-1} (one-sample input delay on the feedthrough)
    Ad, Bd, Cd, Dd = (np.asarray(x) for x in (plant.A, plant.B, plant.C, plant.D))
    Ap = np.block([[Ad, np.zeros((n, 1))], [np.zeros((1, n)), np.zeros((1, 1))]])   # state (x_k, u_{k-1})
    Bp = np.vstack([Bd, np.ones((1, 1))])
    Cp = np.hstack([Cd, Dd])
    left = control.ss(Ap, Bp, Cp, np.zeros((1, 1)), h)
    kappa = KI * l / T * h
    integ = control.tf([kappa, 0], [1, -1], h)   # backward Euler
    return control.feedback(integ * left, 1)


def main():
    import control

    hold = SampleHold(RATE, "point")
    exact = sampled_poles(K, KI, hold, damping=ZETA)
    assert exact.certified
    t_cert = best_of(lambda: sampled_poles(K, KI, hold, damping=ZETA), repeat=5)
    t_fast = best_of(lambda: sampled_poles(K, KI, hold, damping=ZETA, certify=False), repeat=5)
    rows = []
    for N in (8, 16, 64):
        t_peer = best_of(lambda N=N: np.max(np.abs(peer_loop(N).poles())), repeat=3)
        rho = float(np.max(np.abs(peer_loop(N).poles())))
        rows.append({"case": f"spectral radius: python-control c2d + feedback + poles, {N} modes",
                     "flexarm_s": t_cert, "peer_s": t_peer, "ratio_peer_over_flexarm": t_peer / t_cert,
                     "peer_error": abs(rho - exact.spectral_radius)})
    rows.append({"case": "spectral radius: flexarm without the certificate", "flexarm_s": t_fast, "peer_s": t_cert,
                 "ratio_peer_over_flexarm": t_cert / t_fast, "peer_error": 0.0})
    # time response at the sample instants, 0..2 s
    t = np.arange(0, 2001) / RATE
    ctrl = SampledController(RATE, "point")
    yd = 1 - np.exp(-10 * t)
    for N in (16, 64):
        def ours(N=N):
            return simulate(K, KI, 2.0, controller=ctrl, damping=ZETA, modes=N, t=t, estimate_error=False)

        t_ours = best_of(ours, repeat=3)
        r = ours()
        cl = peer_loop(N)

        def theirs(cl=cl):
            return control.forced_response(cl, T=t, U=yd)

        with np.errstate(all="ignore"):
            t_theirs = best_of(theirs, repeat=3)
            y_peer = np.asarray(theirs().outputs).ravel()
        rows.append({"case": f"Fig. 5 at 1 kHz, {N} modes, y at the samples: python-control forced_response",
                     "flexarm_s": t_ours, "peer_s": t_theirs, "ratio_peer_over_flexarm": t_theirs / t_ours,
                     # y_sample at t is the last sample read before t (left limit): the sample of t_k at t_{k+1}
                     "peer_error": float(np.max(np.abs(y_peer[:-1] - r["y_sample"][1:])))})
    report("bench_sampled", rows, notes=(f"exact spectral radius {exact.spectral_radius:.12f} (certified; "
                                         f"{exact.modes_summed} modes summed); the time responses compare y as the "
                                         "controller samples it"))


if __name__ == "__main__":
    main()
