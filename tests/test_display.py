"""Every result object shows itself in Jupyter (an HTML table) and every ``.plot()`` returns a Figure."""

from html.parser import HTMLParser

import numpy as np
import pytest
from matplotlib.figure import Figure

from flexarm.display import TableDisplay, format_value, html_table


class _Table(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.cells, self.caption, self._in = [], [], "", None

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self._in = tag

    def handle_data(self, data):
        if self._in in ("td", "th"):
            self.cells.append(data)
        if self._in == "caption":
            self.caption += data


def _parse(html: str) -> _Table:
    p = _Table()
    p.feed(html)
    return p


def test_html_table_escapes_formats_and_cuts():
    html = html_table(["a<b", "x"], [["<script>", 1.5e-9], [None, float("inf")], *[[i, i] for i in range(40)]],
                      caption="A & B", max_rows=5)
    p = _parse(html)
    assert "script" not in p.tags and "&lt;script&gt;" in html and p.caption == "A & B"
    assert "1.5000000e\u221209" in p.cells and "\u221e" in p.cells and "\u2013" in p.cells
    assert p.tags.count("tr") == 1 + 5 + 1 and "37 more rows" in html  # head, 5 rows, the note
    assert format_value(2 + 3j) == "2 + 3j" and format_value(True) == "yes"


@pytest.fixture(scope="module")
def results():
    """One of each result class, cheaply."""
    from flexarm import PAPER_ARM, minimum_phase_analysis, output_zero_roots, passivity, static_solution, table1
    from flexarm.control import baseline_study, closed_loop_poles, design_ki, gain_root_locus, high_mode_study
    from flexarm.control.margins import loop_margins
    from flexarm.control.robust import inertia_mismatch_study
    from flexarm.report.runner import run_report
    from flexarm.report.step import StepList, StepResult
    from flexarm.simulate import simulate
    from flexarm.study import make_spec, run_study

    cl = closed_loop_poles(0.4, 7.533, radius=100)
    steps = StepList()
    steps.add("one", "one")(lambda ctx: StepResult(numbers={"x": 1}))
    return {
        "Arm": PAPER_ARM, "RootSet": output_zero_roots(4, k=0.4), "Table1": table1(),
        "StaticSolution": static_solution(1.0), "PassivityResult": passivity(0.4, 4),
        "MinimumPhaseResult": minimum_phase_analysis(3), "ClosedLoopPoles": cl,
        "StabilityDegree": cl.stability_degree, "HighModeStudy": high_mode_study(0.4, 7.533, 30),
        "GainRootLocus": gain_root_locus(0.4, [1.0, 7.533], pairs=(2,), radius=100),
        "GainDesign": design_ki(0.4, pairs=(2,)), "BaselineStudy": baseline_study([1.0], radius=100),
        "InertiaStudy": inertia_mismatch_study(0.4, 7.533, [-1e-4, 1e-4]),
        "LoopMargins": loop_margins(0.4, 7.533, poles=3),
        "SimulationResult": simulate(0.4, 7.533, 0.1, modes=8, estimate_error=False),
        "SweepResult": run_study(make_spec(ranges={"k": "0.3:0.4:2"}), executor="serial"),
        "Report": run_report(steps=steps, progress=False),
    }


def test_every_result_has_an_html_table(results):
    for name, obj in results.items():
        assert type(obj).__name__ == name and isinstance(obj, TableDisplay), name
        html = obj._repr_html_()
        p = _parse(html)
        assert p.tags.count("table") == 1 and "td" in p.tags and p.caption.strip(), name
        assert "script" not in p.tags, name


def test_every_plot_returns_a_figure(results):
    import matplotlib.pyplot as plt

    plotted = []
    for name, obj in results.items():
        if not hasattr(obj, "plot"):
            continue
        fig = obj.plot()
        assert isinstance(fig, Figure), (name, type(fig))
        assert fig.axes, name
        # drawn into given axes, the same Figure comes back
        other, ax = plt.subplots()
        if name != "SimulationResult":  # draws its three panels into a Figure: .plot(fig)
            assert obj.plot(ax=ax) is other, name
        plotted.append(name)
        plt.close("all")
    assert len(plotted) >= 12, plotted
    assert set(plotted) >= {"RootSet", "PassivityResult", "ClosedLoopPoles", "GainRootLocus", "GainDesign",
                            "BaselineStudy", "InertiaStudy", "SimulationResult", "SweepResult", "LoopMargins",
                            "MinimumPhaseResult", "HighModeStudy"}


def test_margins_table_is_the_crossovers(results):
    m = results["LoopMargins"]
    cols, rows = m.table()
    assert len(rows) == len(m.crossover) == 6 and [r[3] for r in rows] == [-90.0, 90.0] * 3
    assert np.allclose([r[1] for r in rows], m.crossover)
