"""flexarm's ASCII notation as MathML (the page) and mathtext (the figures): well formed, nothing lost."""

import re
from html import unescape
from html.parser import HTMLParser

import pytest

from flexarm.report.mathml import column_html, to_html, to_mathtext, to_text, typeset

# MathML Core elements the converter may write
_ALLOWED = {"math", "mi", "mn", "mo", "mrow", "msub", "msup", "msubsup", "msqrt"}


class _Check(HTMLParser):
    def __init__(self):
        super().__init__()
        self.stack, self.text, self.tags, self.errors = [], [], set(), []

    def handle_starttag(self, tag, attrs):
        if self.stack == [] and tag != "math":
            self.errors.append(f"<{tag}> outside <math>")
        if tag == "math" and self.stack:
            self.errors.append("nested <math>")
        self.stack.append(tag)
        self.tags.add(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack.pop() != tag:
            self.errors.append(f"unbalanced </{tag}>")

    def handle_data(self, data):
        self.text.append(data)


def _check(html: str) -> _Check:
    c = _Check()
    c.feed(html)
    c.close()
    assert not c.errors and not c.stack, (c.errors, html)
    assert c.tags <= _ALLOWED, c.tags - _ALLOWED
    return c


CASES = {
    "omega_alpha1(k = 0.592) = 3.927^2": "ωα1(k = 0.592) = 3.9272",
    "k_j* - (2 - sqrt 2)": "kj* − (2 − 2)",
    "omega_alpha_n and G_lambda_tau": "ωαn and Gλτ",
    "A_i = (2/l)(1 - k + k(-1)^i)": "Ai = (2/l)(1 − k + k(−1)i)",
    "tau = I_h_hat theta_ddot + u": "τ = Îh θ̈ + u",
    "G_yu(s_hat)/s_hat <= 1/2 for -inf < k": "Gyu(ŝ)/ŝ ≤ 1/2 for −∞ < k",
    "fig5.final.lambda, robust_damping and input-step": "fig5.final.lambda, robust_damping and input-step",
    "a < b & c": "a < b & c",
}


@pytest.mark.parametrize("text", list(CASES))
def test_mathml_is_well_formed_and_keeps_the_text(text):
    c = _check(to_html(text))
    assert unescape("".join(c.text)) == CASES[text]


def test_words_are_not_symbols():
    assert "<math>" not in to_html("the pinned beam, alphabet, betas, pie, docs/simulation.md, max_rel_error")
    assert to_html("lambda") == "<math><mi>λ</mi></math>" and "<math>" not in to_html("fig5.final.lambda")
    assert column_html("paper_beta") == "paper <math><mi>β</mi></math>" and column_html("beta_re").startswith("<math>")
    assert to_text("beta_n^2 <= omega_c, k_1*") == "βₙ² ≤ ω_c, k₁*"  # no subscript c in Unicode


def test_mathtext_parses():
    from matplotlib.mathtext import MathTextParser

    parser = MathTextParser("path")
    for text in CASES:
        parser.parse(to_mathtext(text))
    assert to_mathtext("$x$ stays") == "$x$ stays"


def test_every_text_of_the_report_converts(quick_report):
    """Every statement, caption, summary and column of a real report: MathML well formed, mathtext parses."""
    from matplotlib.mathtext import MathTextParser

    _, _, res = quick_report
    texts = [c[k] for c in res["claims"] for k in ("statement", "equation_or_figure")]
    texts += [str(c["computed_value"]) for c in res["claims"]] + [c["evidence"]["summary"] for c in res["claims"]]
    for s in res["steps"].values():
        texts += [s["title"], s.get("summary", "")] + [f["caption"] for f in s.get("figures", {}).values()]
        texts += [t["caption"] for t in s.get("tables", {}).values()]
        texts += [col for t in s.get("tables", {}).values() for col in t["columns"]]
    assert len(texts) > 500
    converted = 0
    parser = MathTextParser("path")
    for t in texts:
        html = to_html(t)
        _check(html)
        converted += html.count("<math>")
        # the mathtext of short texts (figure labels are short): parses
        if len(t) < 120:
            m = to_mathtext(t)
            if "$" in m:
                parser.parse(m)
    assert converted > 1000


def test_typeset_a_figure():
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="k_j* - (2 - sqrt 2)")
    ax.set_xlabel("Re s_hat")
    ax.set_title("beta_n^2 at k_I = 7.533")
    ax.legend()
    fig.suptitle("$already$ math")
    typeset(fig)
    assert ax.get_xlabel() == r"Re $\hat{s}$"
    assert ax.get_title() == r"${\beta_{n}}^{2}$ at $k_{I}$ = 7.533"
    assert ax.get_legend().get_texts()[0].get_text() == "kⱼ* − (2 − √2)"
    assert fig._suptitle.get_text() == "$already$ math"
    fig.canvas.draw()  # renders
    assert re.search(r"\\hat", ax.get_xlabel())
