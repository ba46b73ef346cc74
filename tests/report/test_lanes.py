"""The report's two lanes give the report of one lane: statuses, errors, numbers, figures, cross-lane checks."""

from __future__ import annotations

from flexarm.report.claims import qualitative_claim
from flexarm.report.runner import _units, run_steps
from flexarm.report.step import Context, Plot, StepList, StepResult, Table


def _in(module, fn):
    fn.__module__ = module  # steps of different modules run in different units (and lanes)
    return fn


def _figure(ctx):
    fig, ax = ctx.figure()
    ax.plot([0, 1], [1, 0])
    return StepResult(numbers={"x": 1.0}, figures={"line": Plot(fig, "a line")},
                      claims=[qualitative_claim("c", "s", "w", "p", "q", True)])


def _steps():
    s = StepList()
    s.add("a", "a figure and claim c")(_in("m1", _figure))
    s.add("b", "claim c again, in another unit")(_in("m2", lambda ctx: StepResult(
        claims=[qualitative_claim("c", "s", "w", "p", "q", True)])))
    s.add("b2", "needs b", needs=("b",))(_in("m2b", lambda ctx: StepResult(numbers={"y": 2})))
    s.add("d", "names a's figure")(_in("m3", lambda ctx: StepResult(
        claims=[qualitative_claim("d", "s", "w", "p", "q", True, evidence={"figure": "a/line"})])))
    s.add("e", "names a figure nobody has")(_in("m4", lambda ctx: StepResult(
        claims=[qualitative_claim("e", "s", "w", "p", "q", True, evidence={"figure": "a/nope"})])))
    s.add("f", "raises")(_in("m5", lambda ctx: 1 / 0))
    s.add("g", "ok")(_in("m6", lambda ctx: StepResult(numbers={"z": 3}, tables={"t": Table(
        ["x", "y"], [[0.1, None], [1 / 3, "text, with a comma"]])})))
    return s


def _summary(records):
    return [(r.name, r.status, r.error, r.result.numbers if r.result else None, sorted(r.images)) for r in records]


def test_two_lanes_give_the_report_of_one():
    one = run_steps(Context(), _steps(), progress=False, lanes=1)
    two = run_steps(Context(), _steps(), progress=False, lanes=2)
    assert _summary(one) == _summary(two)
    by = {r.name: r for r in two}
    assert by["a"].status == "ok" and set(by["a"].images["line"]) >= {"png", "svg"}
    assert by["b"].status == "failed" and "claim id 'c' is already used by step 'a'" in by["b"].error
    assert by["b2"].status == "failed" and "needs the result of step 'b', which is failed" in by["b2"].error
    assert by["d"].status == "ok" and by["d"].result.claims[0].evidence["figure"] == "a/line"
    assert by["e"].status == "failed" and "refers to figure 'a/nope'" in by["e"].error
    assert by["f"].status == "failed" and "ZeroDivisionError" in by["f"].error
    assert by["g"].status == "ok"
    assert by["a"].images["line"]["png"] == one[0].images["line"]["png"]  # the same figure, drawn in either lane
    # the lanes also make the tables' CSV text (the report writes it as it is): the table's own
    assert by["g"].csv == {"t": by["g"].result.tables["t"].to_csv()}
    assert by["g"].csv["t"] == 'x,y\n0.1,\n0.3333333333333333,"text, with a comma"\n'


def test_units_keep_a_module_and_what_it_needs_together():
    steps = list(_steps())
    names = [[steps[i].name for i in u] for u in _units(steps)]
    assert names == [["a"], ["b", "b2"], ["d"], ["e"], ["f"], ["g"]]


def test_the_lanes_take_the_longest_units_first():
    from flexarm.report.runner import _longest_first

    s = StepList()
    for name, mod, sec, extra in (("p", "m1", 1.0, {}), ("q", "m2", 3.0, {}), ("r", "m2", 0.5, {}),
                                  ("s", "m3", 2.0, {}), ("t", "m4", 9.0, {"robustness": True})):
        s.add(name, name, **extra)(_in(mod, lambda ctx: StepResult()))
        s[-1].seconds = sec
    steps = list(s)
    order = [[steps[i].name for i in u] for u in _longest_first(Context(), steps, _units(steps))]
    assert order == [["q", "r"], ["s"], ["p"], ["t"]]   # a step that does not run counts nothing
    order = [[steps[i].name for i in u] for u in _longest_first(Context(robustness=True), steps, _units(steps))]
    assert order[0] == ["t"]
