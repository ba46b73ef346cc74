"""``flexarm sweep --scheduler ADDRESS`` on a real ``dask scheduler`` + ``dask worker`` pair (separate processes).

Both listen on the loopback address only; the test starts them, kills the worker in the middle of a study,
and resumes the study on a new worker: no point is lost or computed twice.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from flexarm.study.runner import run_study
from flexarm.study.spec import make_spec
from flexarm.study.store import load_result

pytestmark = pytest.mark.slow

#: 12 points of the response metric (a simulation each, ~0.1 s): one chunk and one task per point
ARGS = ["--k", "0.25:0.45:3", "--ki", "4:10:4", "--metric", "response", "--chunk-size", "1", "--task-points", "1"]


def _dask_cli():
    exe = Path(sys.executable).with_name("dask")
    return str(exe) if exe.exists() else shutil.which("dask")


def _flexarm():
    exe = Path(sys.executable).with_name("flexarm")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "flexarm"]


def _wait(cond, timeout, what):
    t = time.monotonic()
    while not cond():
        if time.monotonic() - t > timeout:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.1)


@pytest.fixture
def dask_pair(tmp_path):
    """A scheduler on 127.0.0.1 (port chosen by the OS, read from the scheduler file) and a way to add workers."""
    dask = _dask_cli()
    if dask is None:
        pytest.skip("the dask command line (distributed) is not installed")
    procs = []
    sched_file = tmp_path / "scheduler.json"
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}

    def start(args):
        p = subprocess.Popen([dask, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                             cwd=tmp_path, start_new_session=True)
        procs.append(p)
        return p

    start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(sched_file)])
    _wait(lambda: sched_file.exists() and sched_file.stat().st_size > 0, 60, "the scheduler file")
    _wait(lambda: "address" in json.loads(sched_file.read_text() or "{}"), 60, "the scheduler address")
    address = json.loads(sched_file.read_text())["address"]
    assert address.startswith("tcp://127.0.0.1:")

    from distributed import Client

    client = Client(address, set_as_default=False, timeout=60)

    def add_worker(name):
        before = len(client.scheduler_info()["workers"])
        p = start(["worker", "--scheduler-file", str(sched_file), "--host", "127.0.0.1", "--nthreads", "1",
                   "--no-nanny", "--no-dashboard", "--name", name])
        _wait(lambda: len(client.scheduler_info()["workers"]) > before, 90, f"worker {name}")
        return p

    yield address, add_worker
    client.close()
    for p in procs:  # the processes this test started, each by its own id
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=20)


def test_scheduler_study_resumes_after_a_killed_worker(dask_pair, tmp_path):
    address, add_worker = dask_pair
    out = tmp_path / "study"
    cmd = [*_flexarm(), "sweep", *ARGS, "--scheduler", address, "--out", str(out), "--no-progress", "--no-figures",
           "--json"]
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    worker = add_worker("first")
    driver = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, start_new_session=True)
    chunks = out / "chunks"
    _wait(lambda: len(list(chunks.glob("*.parquet"))) >= 3 if chunks.exists() else False, 180, "three chunks")
    worker.kill()  # the worker dies in the middle of the study
    worker.wait(timeout=20)
    time.sleep(1.0)
    assert driver.poll() is None  # the study waits for a worker
    driver.send_signal(signal.SIGINT)  # the user gives up on this run
    try:
        driver.wait(timeout=30)
    except subprocess.TimeoutExpired:
        driver.kill()
        driver.wait(timeout=20)
    assert driver.returncode != 0
    done = {p.name: p.stat().st_mtime_ns for p in chunks.glob("*.parquet")}
    assert 3 <= len(done) < 12 and not (out / "results.parquet").exists()

    add_worker("second")
    r = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    info = json.loads(r.stdout)["info"]
    assert info["scheduler"] == address and info["executor"] == "dask"
    assert info["chunks_resumed"] == len(done) and info["points_computed"] == 12 - len(done)
    # the chunks written before the crash were not computed again, and every point is there once
    assert {p.name: p.stat().st_mtime_ns for p in chunks.glob("*.parquet") if p.name in done} == done
    res = load_result(out)
    assert res.complete and sorted(res.table["point"].tolist()) == list(range(12))
    spec = make_spec(ranges={"k": "0.25:0.45:3", "ki": "4:10:4"}, metrics=("response",), chunk_size=1)
    serial = run_study(spec, executor="serial")
    for name in ("stability_degree", "limited_by"):  # the exact metrics: the same bits in any process
        assert np.array_equal(np.asarray(res.table[name]), np.asarray(serial.table[name])), name
    for name in ("overshoot", "settling_time", "peak_torque"):  # simulations: BLAS threads may reorder sums
        assert np.allclose(res.table[name], serial.table[name], rtol=1e-10, atol=0), name
