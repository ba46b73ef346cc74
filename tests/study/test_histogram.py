"""The Monte-Carlo overview figure stays readable when a few samples are extreme; the summary says why not passive."""

from types import SimpleNamespace

import numpy as np
import pytest

from flexarm.study import make_spec, run_study
from flexarm.study.figures import histogram_figure, histogram_limits
from flexarm.study.result import wilson_interval


class _MC:
    """The parts of a SweepResult that histogram_figure reads."""

    def __init__(self, sd):
        self.table = {"stability_degree": sd, "stable": sd > 0}
        self.spec = SimpleNamespace(describe=lambda: f"Monte Carlo, {sd.size} samples")

    def failure_probability(self):
        f = int(np.sum(self.table["stability_degree"] <= 0))
        n = self.table["stability_degree"].size
        p, lo, hi = wilson_interval(f, n)
        return {"n": n, "failures": f, "probability": p, "ci_low": lo, "ci_high": hi, "confidence": 0.95}


def _samples():
    rng = np.random.default_rng(1)
    stable = rng.uniform(0.1, 1.0, 4600)
    unstable = -(10.0 ** rng.uniform(-1, 4.4, 5399))
    return np.concatenate([stable, unstable, [-4.7e6]])  # one outlier, as a real study gave


def test_limits_ignore_an_outlier_and_span_decades_on_a_symlog_axis():
    sd = _samples()
    edges, thr, below, above = histogram_limits(sd)
    assert edges[0] > -1e5 and edges[-1] < 1.01  # not stretched to -4.7e6
    assert below == 50 and above == 50  # 0.5 % at each end, drawn in the end bars and counted in a note
    assert thr is not None and 0 < thr < 1  # symmetric log: the samples span six decades
    counts, _ = np.histogram(np.clip(sd, edges[0], edges[-1]), bins=edges)
    assert np.count_nonzero(counts) >= 30 and counts.max() < 0.2 * sd.size  # spread out, not one bar
    # one sign only, few decades: linear bins over the central 99 %
    e2, thr2, _, _ = histogram_limits(np.linspace(0.2, 1.0, 1000))
    assert thr2 is None and np.allclose(np.diff(e2), np.diff(e2)[0])


def test_histogram_shows_the_unstable_share():
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.subplots()
    histogram_figure(_MC(_samples()), ax=ax)
    assert ax.get_xscale() == "symlog" and ax.get_xlim()[0] > -1e6
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(lab.startswith("not stable (5400, 54.0 %)") for lab in labels), labels
    assert "50 below" in ax.texts[0].get_text()
    red = [p for p in ax.patches if p.get_facecolor()[0] > 0.7 and p.get_height() > 0]
    assert len(red) >= 20  # the unstable samples are visible in many bars


@pytest.mark.slow
def test_summary_says_why_points_are_not_passive():
    spec = make_spec(kind="montecarlo", samples=12, seed=3, fixed={"damping": 2e-3},
                     distributions={"inertia_error_ratio": "uniform:-0.01:0.01"})
    r = run_study(spec, executor="serial")
    m = r.summary()["metrics"]
    assert m["passive_fraction"] == 0.0
    assert m["not_passive"] == {"points": 12, "inertia_error": 12, "delay": 0, "k_eff_above_half": 0}
    text = str(r)
    assert "passive 0.0 %" in text and "not passive: 12 points (12 with a hub-inertia error)" in text
    nominal = run_study(make_spec(ranges={"k": "0.3,0.6"}), executor="serial")
    assert nominal.summary()["metrics"]["not_passive"]["k_eff_above_half"] == 1 and "with k' > 1/2" in str(nominal)
