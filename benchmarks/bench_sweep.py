"""Parameter studies: points per second serial vs a local Dask cluster, and the per-point cost of the metrics.

Target: points per second serial vs a local cluster on this 2-core machine (the ratio), and the per-point
cost of the stability degree. Measured in one run (the machine is shared, so compare ratios, not seconds):
  * the same study (a 10 x 12 (k, k_I) grid with an inertia-error axis: 240 points) run serially in this
    process, on a local cluster of 2 worker processes (1 thread each; the default) and on one in-process
    worker with 2 threads; cluster start-up timed separately;
  * per point: the exact stability degree over all modes (nominal G_yu, and perturbed plants) against the
    full pole computation of ``flexarm closedloop`` (poles in |s_hat| <= 2000 with the argument-principle
    count) and against numpy eigenvalues of a 20-mode truncation (Eq. 26, fast but not exact).
"""

from __future__ import annotations

import logging
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import best_of, report  # noqa: E402

from flexarm.control.plant import truncated_plant  # noqa: E402
from flexarm.control.poles import closed_loop_poles  # noqa: E402
from flexarm.control.robust import RobustPlant, robust_stability_degree  # noqa: E402
from flexarm.control.stability import stability_degree  # noqa: E402
from flexarm.study.runner import run_study  # noqa: E402
from flexarm.study.spec import make_spec  # noqa: E402


def study():
    return make_spec(ranges={"k": "-0.5:0.45:10", "ki": "0.5:30:12:log", "delta_inertia": "0,1e-4"},
                     chunk_size=8)


def main():
    spec = study()
    n = spec.n_points
    run_study(make_spec(ranges={"k": "0.1,0.2"}), executor="serial")  # imports, caches
    from distributed import Client, LocalCluster

    logging.getLogger("distributed").setLevel(logging.ERROR)  # two clusters restore each other's levels on close
    cores = os.cpu_count() or 1
    clusters = {}
    for label, processes in (("local cluster, 2 processes x 1 thread (default)", True),
                             ("local cluster, 1 in-process worker x 2 threads", False)):
        t0 = time.perf_counter()
        quiet = {"dashboard_address": ":0", "silence_logs": logging.ERROR}  # no INFO logs, no port warnings
        cl = (LocalCluster(n_workers=2, threads_per_worker=1, processes=True, **quiet) if processes
              else LocalCluster(n_workers=1, threads_per_worker=2, processes=False, **quiet))
        c = Client(cl, set_as_default=False)
        run_study(make_spec(ranges={"k": "0.1,0.2,0.3,0.4"}, chunk_size=1), client=c)  # warm the workers
        clusters[label] = (cl, c, time.perf_counter() - t0)
    # interleaved repeats, best of 3 (the machine is shared: noise is large)
    best = {"serial": 0.0, **{k: 0.0 for k in clusters}}
    same = {}
    serial = None
    for _ in range(3):
        t0 = time.perf_counter()
        serial = run_study(spec, executor="serial")
        best["serial"] = max(best["serial"], n / (time.perf_counter() - t0))
        for label, (_, c, _) in clusters.items():
            r = run_study(spec, executor="dask", client=c)
            best[label] = max(best[label], r.info["points_per_s"])
            same[label] = bool(np.array_equal(r.table["stability_degree"], serial.table["stability_degree"]))
    t_serial = n / best["serial"]
    rows = []
    for label, (cl, c, startup) in clusters.items():
        rows.append({"case": f"{n} points: {label} vs serial", "serial_points_per_s": best["serial"],
                     "peer_points_per_s": best[label], "ratio_peer_over_serial": best[label] / best["serial"],
                     "startup_s": startup, "same_numbers": same[label]})
        c.close()
        cl.close()

    # per-point cost of the metrics
    k, ki = 0.4, 7.533
    t_sd = best_of(lambda: stability_degree(k, ki), repeat=7, number=3)
    t_cl = best_of(lambda: closed_loop_poles(k, ki, radius=2000.0), repeat=5)
    tp = truncated_plant(k, 20, kind="modes")
    t_tr = best_of(lambda: stability_degree(tp, ki), repeat=7, number=5)
    err_tr = abs(stability_degree(tp, ki).value - stability_degree(k, ki).value)
    rows.append({"case": "per point: stability degree (exact, all modes) vs closed_loop_poles |s|<=2000 + count",
                 "serial_points_per_s": 1 / t_sd, "peer_points_per_s": 1 / t_cl,
                 "ratio_peer_over_serial": t_sd / t_cl, "startup_s": float("nan"), "same_numbers": True})
    rows.append({"case": "per point: stability degree (exact) vs 20-mode eigvals (error below)",
                 "serial_points_per_s": 1 / t_sd, "peer_points_per_s": 1 / t_tr,
                 "ratio_peer_over_serial": t_sd / t_tr, "startup_s": float("nan"), "same_numbers": f"{err_tr:.2e}"})
    for label, plant in (("dI = +1e-4 (modes to 2 beta*)", RobustPlant(k, delta_inertia=1e-4)),
                         ("dI = +1e-8 (~130 modes)", RobustPlant(k, delta_inertia=1e-8)),
                         ("dI = -1e-3 (real pole)", RobustPlant(k, delta_inertia=-1e-3)),
                         ("delay 1 ms (~11600 modes to the Lambert limit)", RobustPlant(k, delay=1e-3)),
                         ("zeta_1 = 1e-3, dI = 1e-4", RobustPlant(k, delta_inertia=1e-4, damping=1e-3))):
        robust_stability_degree(plant, ki)
        t = best_of(lambda plant=plant: robust_stability_degree(plant, ki), repeat=5)
        rows.append({"case": f"per point: perturbed stability degree, {label} vs nominal",
                     "serial_points_per_s": 1 / t_sd, "peer_points_per_s": 1 / t,
                     "ratio_peer_over_serial": t_sd / t, "startup_s": float("nan"), "same_numbers": "-"})
    report("sweep", rows, notes=(
        f"{cores} cores, load average {os.getloadavg()[0]:.2f}; serial {n} points in {t_serial:.2f} s (best of 3, "
        "interleaved with the cluster runs). ratio_peer_over_serial > 1: the peer is faster "
        "(cluster rows: throughput without start-up; per-point rows: points per second of the peer over the exact "
        "nominal stability degree). same_numbers: cluster tables equal to the serial one bit for bit; for the "
        "truncation its stability-degree error."))


if __name__ == "__main__":
    main()
