"""Parameter studies: the exact stability degree of 10^4 points against the 20-mode truncated model, Dask scaling.

Targets, each a ratio against the named peer measured in the same run (the machine is shared: rounds are
interleaved and the best of each is kept):

* ``flexarm sweep`` of a 100 x 100 (k, k_I) grid -- the whole command as a user runs it (start-up,
  computation, Parquet, figure) -- within 2x of the peer's time for the same 10^4 points;
* the README's Monte Carlo (10,000 samples, inertia error ratio ~ N(0, 0.01), damping zeta_1 = 2e-3) with
  ``flexarm sweep`` within 5x of the peer for the same 10^4 samples;
* per point, in one batch: the exact stability degree at least as fast as the peer; perturbed plants
  (inertia mismatch, damping, sensor gains, a delay) within 5x of the nominal point, each in a batch of
  2000 plants;
* Dask: a pre-started local cluster of 1 and 2 worker processes against this process (throughput of a
  larger study, start-up timed apart); the runner never starts a local cluster that would not pay;
* peak memory (RSS) of the two commands, under 1 GB.

The peer ("20-mode eigenvalues") is numpy ``eigvals`` of the 41 x 41 closed-loop matrix of the 20-mode
truncation (Eq. 26, :meth:`flexarm.control.plant.TruncatedPlant.closed_loop_matrix`) and its rightmost
eigenvalue, per point, built once per k; for the Monte Carlo its modes carry the sample's Kelvin-Voigt
damping (the truncation has no hub-inertia error: the same size of work, a weaker model).
"""

from __future__ import annotations

import json
import logging
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import best_of, report  # noqa: E402

from flexarm.control.plant import truncated_plant  # noqa: E402
from flexarm.control.robust import RobustPlant  # noqa: E402
from flexarm.control.robustbatch import robust_stability_degrees  # noqa: E402
from flexarm.control.stability import stability_degree, stability_degrees  # noqa: E402
from flexarm.model.arm import PAPER_ARM  # noqa: E402
from flexarm.study.runner import run_study  # noqa: E402
from flexarm.study.spec import make_spec  # noqa: E402

GRID = ("--k", "0.3:0.6:100", "--ki", "1:20:100")  # the README's ranges, 100 x 100
MC = ("--dist", "inertia_error_ratio=normal:0:0.01", "--damping", "2e-3", "--samples", "10000", "--seed", "1")
ROUNDS = 3


def flexarm_cmd():
    exe = Path(sys.executable).with_name("flexarm")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "flexarm"]


def run_command(args, out):
    """Wall time and peak RSS (kB) of ``flexarm sweep ARGS --out OUT``; the study's summary."""
    shutil.rmtree(out, ignore_errors=True)
    cmd = flexarm_cmd() + ["sweep", *args, "--out", str(out), "--no-progress"]
    timer = shutil.which("time") or ("/usr/bin/time" if Path("/usr/bin/time").exists() else None)
    t = time.perf_counter()
    if timer:
        p = subprocess.run([timer, "-f", "MAXRSS %M", *cmd], capture_output=True, text=True)
        wall = time.perf_counter() - t
        rss = [int(line.split()[1]) for line in p.stderr.splitlines() if line.startswith("MAXRSS")]
        rss = rss[-1] if rss else float("nan")
    else:
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t
        rss = float("nan")
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {p.stderr[-2000:]}")
    return wall, rss, json.loads((Path(out) / "summary.json").read_text())


def peer_grid(ks, kis):
    """The 20-mode stability degree of every (k, k_I) point: eigvals of the 41 x 41 closed-loop matrix."""
    out = np.empty((len(ks), len(kis)))
    for i, k in enumerate(ks):
        tp = truncated_plant(k, 20, kind="modes")
        for j, ki in enumerate(kis):
            out[i, j] = stability_degree(tp, ki).value
    return out


def peer_montecarlo(damping, ki=7.533, k=0.4):
    """The 20-mode model with the samples' Kelvin-Voigt damping (zeta_n = zeta_1 w_n / pi^2): rightmost eigenvalue."""
    tp = truncated_plant(k, 20, kind="modes")
    base = tp.closed_loop_matrix(ki)
    idx = 2 * np.arange(tp.size) + 1
    out = np.empty(len(damping))
    for s, z1 in enumerate(damping):
        M = base.copy()
        M[idx, idx] = -2.0 * (z1 * tp.omega / math.pi**2) * tp.omega
        out[s] = -np.max(np.linalg.eigvals(M).real)
    return out


def grid_points(n=100):
    ks = np.linspace(0.3, 0.6, n)
    kis = np.linspace(1.0, 20.0, n)
    K, KI = np.meshgrid(ks, kis, indexing="ij")
    return ks, kis, K.ravel(), KI.ravel()


def main():
    rows = []
    tmp = Path(tempfile.mkdtemp(prefix="flexarm-bench-"))
    ks, kis, kk, kki = grid_points()
    mc_spec = make_spec(kind="montecarlo", samples=10_000, seed=1, fixed={"damping": 2e-3},
                        distributions={"inertia_error_ratio": "normal:0:0.01"})
    damping = mc_spec.points()["damping"]
    best = {}

    def keep(name, value):
        best[name] = min(best.get(name, math.inf), value)

    # -- the commands against the peer, interleaved rounds ----------------------------------------
    for _ in range(ROUNDS):
        t = time.perf_counter()
        peer_grid(ks, kis)
        keep("peer_grid", time.perf_counter() - t)
        w, rss_grid, summ_grid = run_command(GRID, tmp / "grid")
        keep("cmd_grid", w)
        w, _, _ = run_command((*GRID, "--no-figures"), tmp / "grid-nofig")
        keep("cmd_grid_nofig", w)
        t = time.perf_counter()
        peer_montecarlo(damping)
        keep("peer_mc", time.perf_counter() - t)
        w, rss_mc, summ_mc = run_command(MC, tmp / "mc")
        keep("cmd_mc", w)
    rows.append({"case": "flexarm sweep 100x100 grid (command, figure) vs 20-mode peer, 10^4 points",
                 "flexarm_s": best["cmd_grid"], "peer_s": best["peer_grid"],
                 "ratio_flexarm_over_peer": best["cmd_grid"] / best["peer_grid"], "target": "<= 2",
                 "peak_rss_MB": rss_grid / 1024, "note": summ_grid["info"].get("plan", summ_grid["info"]["executor"])})
    rows.append({"case": "same, --no-figures", "flexarm_s": best["cmd_grid_nofig"], "peer_s": best["peer_grid"],
                 "ratio_flexarm_over_peer": best["cmd_grid_nofig"] / best["peer_grid"], "target": "<= 2",
                 "peak_rss_MB": float("nan"), "note": ""})
    rows.append({"case": "flexarm sweep README Monte Carlo 10^4 (command, figure) vs 20-mode peer",
                 "flexarm_s": best["cmd_mc"], "peer_s": best["peer_mc"],
                 "ratio_flexarm_over_peer": best["cmd_mc"] / best["peer_mc"], "target": "<= 5",
                 "peak_rss_MB": rss_mc / 1024, "note": summ_mc["info"].get("plan", summ_mc["info"]["executor"])})

    # -- per point, in one batch ----------------------------------------------------------------------
    stability_degrees(kk[:10], kki[:10])
    for _ in range(ROUNDS):
        t = time.perf_counter()
        sd = stability_degrees(kk, kki, certify=False)
        keep("batch", time.perf_counter() - t)
        t = time.perf_counter()
        cert = stability_degrees(kk, kki)
        keep("batch_cert", time.perf_counter() - t)
        t = time.perf_counter()
        pg = peer_grid(ks, kis)
        keep("peer_grid_b", time.perf_counter() - t)
    n = kk.size
    err = float(np.max(np.abs(pg.ravel() - sd.value)))
    ok = cert.certificate["certified"]
    half = kk <= 0.5
    rows.append({"case": "per point, 10^4 grid in one batch: exact stability degree vs 20-mode peer",
                 "flexarm_s": best["batch"] / n, "peer_s": best["peer_grid_b"] / n,
                 "ratio_flexarm_over_peer": best["batch"] / best["peer_grid_b"], "target": "<= 1",
                 "peak_rss_MB": float("nan"), "note": f"peer's max error {err:.1e}"})
    rows.append({"case": "same with the certificate (lens count, proven tail bound)",
                 "flexarm_s": best["batch_cert"] / n, "peer_s": best["peer_grid_b"] / n,
                 "ratio_flexarm_over_peer": best["batch_cert"] / best["peer_grid_b"],
                 "target": "<= 1", "peak_rss_MB": float("nan"),
                 "note": f"certified {int(ok[half].sum())} of {int(half.sum())} points k <= 1/2, "
                         f"{int(ok[~half].sum())} of {int((~half).sum())} k > 1/2 (a limit: bracketed)"})
    # the nominal point in a batch of the perturbed study's size, then the perturbed plants
    K = 7.533
    rng = np.random.default_rng(1)
    nominal = stability_degrees(np.full(2000, 0.4), np.full(2000, K), certify=False)  # warm
    t_nom = best_of(lambda: stability_degrees(np.full(2000, 0.4) + 1e-9 * np.arange(2000), np.full(2000, K),
                                              certify=False), repeat=ROUNDS) / 2000
    del nominal
    cases = {
        "inertia error N(0, 0.01 I_h), damping 2e-3": lambda: [RobustPlant(0.4, PAPER_ARM, x * PAPER_ARM.hub_inertia,
                                                                        damping=2e-3)
                                                            for x in rng.normal(0, 0.01, 2000)],
        "inertia error +-1e-4 kg m^2, undamped": lambda: [RobustPlant(0.4, PAPER_ARM, x)
                                                       for x in rng.uniform(-1e-4, 1e-4, 2000)],
        "damping zeta_1 in [1e-4, 1e-2]": lambda: [RobustPlant(0.4, PAPER_ARM, damping=z)
                                                   for z in rng.uniform(1e-4, 1e-2, 2000)],
        "sensor gains lognormal(1, 0.02)": lambda: [RobustPlant(0.4, PAPER_ARM, 0.0, a, b)
                                                    for a, b in rng.lognormal(0, 0.02, (2000, 2))],
        "delay 0.1..1 ms, undamped": lambda: [RobustPlant(0.4, PAPER_ARM, delay=d)
                                              for d in rng.uniform(1e-4, 1e-3, 2000)],
    }
    for label, make in cases.items():
        plants = make()
        robust_stability_degrees(plants[:5], K)
        t = best_of(lambda plants=plants: robust_stability_degrees(plants, K), repeat=2) / len(plants)
        rows.append({"case": f"per point, perturbed plants in one batch: {label} vs nominal", "flexarm_s": t,
                     "peer_s": t_nom, "ratio_flexarm_over_peer": t / t_nom, "target": "<= 5",
                     "peak_rss_MB": float("nan"), "note": f"{len(plants)} plants"})

    # -- Dask: throughput of 1 and 2 worker processes against this process -----------------------------------
    from distributed import Client, LocalCluster

    spec = make_spec(kind="montecarlo", samples=20_000, seed=2, fixed={"damping": 2e-3},
                     distributions={"inertia_error_ratio": "normal:0:0.01"})
    logging.getLogger("distributed").setLevel(logging.ERROR)  # two clusters restore each other's levels on close
    clusters = {}
    for nw in (1, 2):
        t = time.perf_counter()
        cl = LocalCluster(n_workers=nw, threads_per_worker=1, processes=True, dashboard_address=":0",
                          silence_logs=logging.ERROR)  # no INFO logs, no port warnings
        c = Client(cl, set_as_default=False)
        run_study(make_spec(kind="montecarlo", samples=8, seed=0, chunk_size=1, fixed={"damping": 2e-3},
                            distributions={"inertia_error_ratio": "normal:0:0.01"}), client=c)  # import in workers
        clusters[nw] = (cl, c, time.perf_counter() - t)
    rate = {}
    for _ in range(2):
        t = time.perf_counter()
        serial = run_study(spec, executor="serial")
        rate["serial"] = max(rate.get("serial", 0.0), spec.n_points / (time.perf_counter() - t))
        for nw, (_, c, _) in clusters.items():
            r = run_study(spec, client=c)
            rate[nw] = max(rate.get(nw, 0.0), r.info["points_per_s"])
            assert np.array_equal(r.table["stability_degree"], serial.table["stability_degree"])
    for nw, (cl, c, startup) in clusters.items():
        rows.append({"case": f"Dask: {spec.n_points}-sample Monte Carlo, local cluster of {nw} process(es) vs serial",
                     "flexarm_s": spec.n_points / rate[nw], "peer_s": spec.n_points / rate["serial"],
                     "ratio_flexarm_over_peer": rate["serial"] / rate[nw], "target": "< 1 (2 processes)",
                     "peak_rss_MB": float("nan"),
                     "note": f"start-up {startup:.2f} s (not included); the same bits as serial"})
        c.close()
        cl.close()
    shutil.rmtree(tmp, ignore_errors=True)
    report("sweep", rows, notes=(
        f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; best of {ROUNDS} interleaved rounds. "
        "ratio_flexarm_over_peer < 1: flexarm is faster. Commands: wall clock of the whole `flexarm sweep` process "
        "(start-up, computation, Parquet, figure); the peer's time is its computation alone."))


if __name__ == "__main__":
    main()
