"""examples/tutorial.ipynb runs: its code cells, in order, in one namespace, as Jupyter would run them.

No kernel and no extra package: the notebook is JSON (nbformat 4); each code cell is compiled, its
statements executed and its last expression evaluated, as IPython displays it. The objects a cell
ends with must show themselves (``_repr_html_`` of flexarm's results: an HTML table) or be figures.
"""

import ast
import json
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

NOTEBOOK = Path(__file__).resolve().parent.parent / "examples" / "tutorial.ipynb"


def _cells():
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    assert nb["nbformat"] == 4 and nb["metadata"]["kernelspec"]["language"] == "python"
    return nb["cells"]


def test_notebook_is_clean():
    """Stored without outputs (the tests make them), every cell with an id and a list of source lines."""
    cells = _cells()
    ids = [c["id"] for c in cells]
    assert len(ids) == len(set(ids))
    for c in cells:
        assert c["cell_type"] in ("code", "markdown") and isinstance(c["source"], list)
        if c["cell_type"] == "code":
            assert c["outputs"] == [] and c["execution_count"] is None


@pytest.mark.slow
def test_notebook_runs():
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    from flexarm.display import TableDisplay

    namespace = {"__name__": "__main__"}
    shown = []
    for cell in _cells():
        if cell["cell_type"] != "code":
            continue
        source = "".join(cell["source"])
        tree = ast.parse(source, filename=cell["id"])
        last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
        exec(compile(tree, cell["id"], "exec"), namespace)  # noqa: S102 -- the notebook is part of the repository
        if last is not None:
            value = eval(compile(ast.Expression(last.value), cell["id"], "eval"), namespace)  # noqa: S307
            if isinstance(value, TableDisplay):
                html = value._repr_html_()
                assert "<table" in html and "<caption>" in html, cell["id"]
            shown.append(value)
        for name in ("fig",):
            if name in namespace and ".plot()" in source:
                assert isinstance(namespace[name], Figure), cell["id"]
    plt.close("all")
    tables = [v for v in shown if isinstance(v, TableDisplay)]
    assert len(tables) >= 8
    # what the notebook computes (the README's numbers)
    ns = namespace
    assert abs(ns["G"].dcgain() - 1 / 1.2) < 1e-15 and ns["t1"].n_agree == 66
    assert ns["mp"].paper_claim_holds is False and ns["p"].passive is False
    assert ns["cl"].count_check["agree"] and ns["m"].delay_margin == 0.0 and ns["m2"].delay_margin > 0
    assert ns["rep"].summary()["claims"] == 72 + 5
