"""How result objects show themselves: an HTML table in Jupyter, a matplotlib Figure from ``.plot()``.

Every result class of flexarm (``RootSet``, ``ClosedLoopPoles``, ``SimulationResult``, ``SweepResult``,
...) derives from :class:`TableDisplay` and declares one method, ``_display_table()``, returning
``(caption, columns, rows)``; :class:`TableDisplay` turns it into ``_repr_html_`` (the table Jupyter
shows for an object at the end of a cell). Every ``.plot()`` returns a ``matplotlib.figure.Figure``:
with ``ax=None`` a new pyplot figure (shown inline in Jupyter, ``plt.show()`` in a script), otherwise
the figure of the given Axes, drawn into (:func:`new_axes`).

A shared module: it imports nothing of flexarm, and matplotlib only inside :func:`new_axes`.
"""

from __future__ import annotations

import html
import math
import numbers

__all__ = ["TableDisplay", "format_value", "html_table", "new_axes"]

MINUS = "\u2212"
#: rows of a table shown in Jupyter (a note says how many more there are)
MAX_ROWS = 30

_STYLE = ("<style>.flexarm-table td{text-align:right;font-variant-numeric:tabular-nums}"
          ".flexarm-table td.text{text-align:left}.flexarm-table caption{caption-side:top;text-align:left;"
          "font-weight:600;padding-bottom:.3em}</style>")


def format_value(v, digits: int = 8) -> str:
    """A value as short text: numbers to ``digits`` significant digits, complex as a + bj, None as a dash."""
    if v is None:
        return "\u2013"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Complex) and not isinstance(v, numbers.Real):
        sign = "+" if v.imag >= 0 else MINUS
        return f"{format_value(v.real, digits)} {sign} {format_value(abs(v.imag), digits)}j"
    if isinstance(v, numbers.Real):
        x = float(v)
        if math.isnan(x):
            return "NaN"
        if math.isinf(x):
            return "\u221e" if x > 0 else "\u2212\u221e"
        text = f"{x:.{digits - 1}e}" if x != 0 and (abs(x) < 1e-3 or abs(x) >= 1e7) else f"{x:.{digits}g}"
        return text.replace("-", "\u2212")
    return str(v)


def html_table(columns, rows, *, caption: str = "", max_rows: int = MAX_ROWS) -> str:
    """An escaped HTML ``<table>`` of ``rows`` (numbers right-aligned), at most ``max_rows`` of them."""
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in columns)
    body = []
    for r in list(rows)[:max_rows]:
        cells = []
        for v in r:
            num = isinstance(v, numbers.Number) and not isinstance(v, bool)
            cells.append(f"<td{'' if num else ' class=text'}>{html.escape(format_value(v))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    more = len(rows) - max_rows
    foot = (f"<tfoot><tr><td class=text colspan={len(columns)}>... {more} more rows</td></tr></tfoot>"
            if more > 0 else "")
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    return (f"{_STYLE}<table class='flexarm-table'>{cap}<thead><tr>{head}</tr></thead><tbody>{''.join(body)}"
            f"</tbody>{foot}</table>")


class TableDisplay:
    """Mixin: ``_repr_html_`` from the class's ``_display_table() -> (caption, columns, rows)``."""

    def _display_table(self):  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def _repr_html_(self) -> str:
        caption, columns, rows = self._display_table()
        return html_table(columns, rows, caption=caption)


def new_axes(ax=None, *, figsize=(7.0, 4.5)):
    """``(figure, axes)`` to draw into: a new pyplot figure when ``ax`` is None, else ``ax`` and its figure."""
    if ax is not None:
        return ax.figure, ax
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    return fig, ax
