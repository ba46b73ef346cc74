"""One writer per study directory (the lock, two real processes) and chunks that carry their spec hash."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from flexarm import InputError
from flexarm.study.runner import run_study
from flexarm.study.spec import make_spec
from flexarm.study.store import LOCK_NAME, StudyLock, chunk_path, chunk_spec_hash, load_result

#: a sweep in its own process whose first points wait for a gate file, so that a second process meets it mid-run
SLOW_SWEEP = """
import os, sys, time
import flexarm.study.runner as runner
real, real_batch = runner.evaluate_point, runner.evaluate_points
def wait():
    t0 = time.time()
    while not os.path.exists(os.environ["GATE"]) and time.time() - t0 < 120:
        time.sleep(0.02)
def gated(point, metrics=(), options=None):
    wait()
    return real(point, metrics, options)
def gated_batch(columns, metrics=(), options=None, **kw):
    wait()
    return real_batch(columns, metrics, options, **kw)
runner.evaluate_point, runner.evaluate_points = gated, gated_batch
from flexarm.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _cli(*args, slow=False, gate=None):
    code = SLOW_SWEEP if slow else "import sys; from flexarm.cli import main; sys.exit(main(sys.argv[1:]))"
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", GATE=str(gate))
    return subprocess.Popen([sys.executable, "-c", code, *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)


def test_two_different_sweeps_into_one_directory(tmp_path):
    out, gate = tmp_path / "cB", tmp_path / "gate"
    a = _cli("sweep", "--k", "0.3:0.45:4", "--ki", "1:10:5", "--serial", "--chunk-size", "4", "--no-figures",
             "--no-progress", "--out", out, slow=True, gate=gate)
    lock = out / LOCK_NAME
    t0 = time.time()
    while not (lock.is_file() and lock.read_text().strip()) and time.time() - t0 < 60:
        time.sleep(0.05)
    holder = lock.read_text().strip()
    assert holder == str(a.pid)
    b = _cli("sweep", "--k", "0.3:0.6:3", "--ki", "1:20:3", "--serial", "--chunk-size", "4", "--no-figures",
             "--no-progress", "--out", out)
    b_out, b_err = b.communicate(timeout=120)
    gate.write_text("go")  # the first study runs on only now
    a_out, a_err = a.communicate(timeout=300)
    assert b.returncode == 2, b_err
    assert b_err.strip() == (f"Error: --out {str(out)!r} is in use by another flexarm sweep (pid {a.pid}); wait for it "
                             "to finish or choose another --out")
    assert a.returncode == 0, a_err
    assert "wrote" in a_out and "results.parquet" in a_out
    res = load_result(out)  # every chunk of the first study, none of the second
    man = json.loads((out / "manifest.json").read_text())
    assert res.complete and len(res) == 20 and res.spec_hash == man["spec_hash"]
    assert {chunk_spec_hash(p) for p in (out / "chunks").glob("*.parquet")} == {man["spec_hash"]}
    assert lock.read_text() == ""  # released
    # the second study, later, is refused as a different study (not mixed in)
    c = _cli("sweep", "--k", "0.3:0.6:3", "--ki", "1:20:3", "--serial", "--no-figures", "--no-progress", "--out", out,
             "--resume")
    _, c_err = c.communicate(timeout=120)
    assert c.returncode == 2 and "different study" in c_err


def test_lock_refuses_a_second_holder(tmp_path):
    """Also in one process (flock is per open file): a second run into a directory being written is refused."""
    first = StudyLock(tmp_path).acquire()
    try:
        with pytest.raises(InputError, match=f"in use by another flexarm sweep \\(pid {os.getpid()}\\)"):
            StudyLock(tmp_path).acquire()
    finally:
        first.release()
    StudyLock(tmp_path).acquire().release()  # free again


def test_foreign_chunks_are_recomputed_on_resume_and_refused_on_assembly(tmp_path):
    a = make_spec(ranges={"k": "0.1:0.4:4", "ki": "3,8"}, chunk_size=2)
    b = make_spec(ranges={"k": "0.1:0.4:4", "ki": "3,9"}, chunk_size=2)
    clean = run_study(a, executor="serial")
    out_a, out_b = tmp_path / "a", tmp_path / "b"
    run_study(a, out_a, executor="serial")
    run_study(b, out_b, executor="serial")
    # a chunk of study b lands in study a's directory (what two concurrent writers used to do)
    chunk_path(out_b, 1).replace(chunk_path(out_a, 1))
    with pytest.raises(InputError, match=r"chunk-000001.parquet' was computed for another study"):
        load_result(out_a)
    with pytest.warns(UserWarning, match="computed for another study"):
        res = run_study(a, out_a, executor="serial", resume=True)
    assert res.info["chunks_resumed"] == 3 and res.complete
    for k in ("k", "ki", "stability_degree"):
        assert np.array_equal(res.table[k], clean.table[k]), k
    assert chunk_spec_hash(chunk_path(out_a, 1)) == a.hash()
    assert len(load_result(out_a)) == 8


def test_a_refused_directory_is_left_as_it_was(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    spec = make_spec(ranges={"k": "0.1,0.2"})
    with pytest.raises(InputError, match="non-empty directory without a study manifest"):
        run_study(spec, mine, executor="serial")
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]  # no lock file left behind
    new = tmp_path / "new" / "deeper"
    run_study(spec, new, executor="serial")
    assert (new / "results.parquet").is_file() and (new / LOCK_NAME).read_text() == ""


def test_lock_file_is_not_part_of_the_study(tmp_path):
    spec = make_spec(ranges={"k": "0.1,0.2"})
    out = tmp_path / "s"
    run_study(spec, out, executor="serial")
    assert (out / LOCK_NAME).exists()
    res = run_study(spec, out, executor="serial", resume=True)
    assert res.info["chunks_resumed"] == spec.n_chunks
    assert Path(out / "manifest.json").is_file()
