"""Run the Fig. 5 / Fig. 6 example scripts and check one headline number each."""

import runpy
from pathlib import Path

import matplotlib
import pytest

from flexarm import paper, static_solution

matplotlib.use("Agg")
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_fig5_example():
    g = runpy.run_path(str(EXAMPLES / "fig5_force_regulation.py"))
    s = static_solution(1.0)
    assert g["final_values"]["theta"] == pytest.approx(s.theta, rel=1e-9)
    assert round(g["final_values"]["vxx0"], 3) == pytest.approx(paper.FINAL_VALUES["vxx0"])
    assert g["min_contact_force"] < -0.05  # the contact force dips below zero (Sec. 3 does not mention it)
    assert g["product_vs_modal"][4]["lambda"] < 5e-3  # N = 4 products vs exact, lambda
    fig = g["visualize"]()
    assert len(fig.axes) == 3
    assert len(g["visualize_products"]().axes[0].lines) == 7  # 3 signals x (vs exact, vs N + 1) + the threshold


def test_fig6_example():
    g = runpy.run_path(str(EXAMPLES / "fig6_disturbance_rejection.py"))
    assert g["FIG6_READING"] == "smooth"
    assert g["theta_final"] == pytest.approx(static_solution(1.0).theta, abs=1e-5)
    mins = g["input_step_min_lambda"]
    assert mins[256] < mins[16] < 0  # input-step reading: lambda < 0 and N-dependent
    assert all(conv for _, conv in g["convergence"]["smooth"].values())
    assert len(g["visualize"]().axes) >= 3  # panels (a)-(c)
    assert len(g["visualize_input_step"]().axes[0].lines) == 3  # lambda(t) for N = 16, 64, 256
