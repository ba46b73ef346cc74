"""How a study is cut into tasks and where they run: sized from the measured cost, a local cluster only if it pays."""

from __future__ import annotations

import numpy as np

from flexarm.study import runner
from flexarm.study.runner import MAX_TASK_POINTS, plan_tasks, run_chunks, run_study
from flexarm.study.spec import make_spec


def test_plan_tasks_sizes():
    pts = {c: 10 for c in range(100)}  # 1000 points in chunks of 10
    here = plan_tasks(range(100), pts, 1e-4, 0)  # in this process: as large as allowed
    assert here == [list(range(100))]
    assert plan_tasks(range(100), pts, 1e-4, 2) == [list(range(100))]  # 0.1 s of work: one task (>= 1 s each)
    two = plan_tasks(range(100), pts, 1e-2, 2)  # 10 s of work, 2 workers: >= 4 tasks each, each >= 1 s
    assert len(two) >= 8 and all(10 * len(t) >= 100 for t in two[:-1]) and sum(len(t) for t in two) == 100
    slow = plan_tasks(range(100), pts, 0.05, 2)  # 50 ms a point: >= 1 s (20 points) a task, <= 10 s (200 points)
    assert all(20 <= 10 * len(t) <= 200 for t in slow[:-1])
    assert [c for t in slow for c in t] == list(range(100))  # consecutive chunks, each once
    huge = plan_tasks(range(3000), {c: 10 for c in range(3000)}, 1e-9, 0)
    assert max(10 * len(t) for t in huge) <= MAX_TASK_POINTS
    assert plan_tasks([], pts, 1e-3, 2) == []


def test_a_small_study_does_not_start_a_local_cluster(monkeypatch):
    def no_cluster(*a, **k):
        raise AssertionError("a local cluster was started for a study it cannot pay off")

    monkeypatch.setattr(runner, "_make_client", no_cluster)
    spec = make_spec(ranges={"k": "0.1:0.4:4", "ki": "2:12:6"}, chunk_size=3)
    r = run_study(spec, executor="dask")
    assert r.complete and r.info["executor"] == "serial" and r.info["requested"] == "dask"
    assert r.info["seconds_per_point_measured"] > 0 and r.info["points_computed"] == 24
    assert np.array_equal(r.table["stability_degree"], run_study(spec, executor="serial").table["stability_degree"])


def test_a_chunk_gives_the_same_bits_alone_and_in_a_task():
    spec = make_spec(ranges={"k": "0.2,0.4", "ki": "1:15:6", "delta_inertia": "0,1e-5"}, chunk_size=5)
    cols = spec.points()
    chunks = [(c, 5 * c, {n: v[5 * c:5 * c + 5] for n, v in cols.items()}) for c in range(spec.n_chunks)]
    together = dict(run_chunks(chunks))
    for ch in chunks:
        (_, alone), = run_chunks([ch])
        for name in ("stability_degree", "limited_by", "attained"):
            assert np.array_equal(alone[name], together[ch[0]][name]), name


def test_task_points_option_is_checked(run_cli):
    code, _, err = run_cli("sweep", "--k", "0.2,0.4", "--task-points", "0", "--no-progress")
    assert code == 2 and "--task-points must be an integer >= 1" in err
