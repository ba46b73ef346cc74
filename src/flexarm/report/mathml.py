r"""The ASCII mathematics of flexarm's texts as MathML, for the report page (no TeX engine, no script).

flexarm writes its statements, summaries and captions in plain text with a small, fixed notation:
``s_hat``, ``beta_n``, ``omega_alpha1``, ``k_I``, ``G_yu(s_hat)``, ``I_h_hat``, ``theta_ddot``,
``k_j*``, ``3.927^2``, ``(-1)^i``, ``sqrt 2``, ``+-``, ``<=``, ``-inf``. :func:`to_html` escapes a
text and turns each such token into an inline ``<math>`` element (MathML Core, rendered natively by
Chromium and Firefox), and the operators between them into their symbols (``<=`` as ≤, ``+-`` as
±, ``-inf`` as −∞). Everything else stays text: words are never taken for symbols unless they are
a Greek letter's name standing alone (``lambda``, ``tau``; not ``fig5.final.lambda``), and an
identifier is a symbol only if its base is one letter or a Greek name (``k_I``, ``theta_ss``; not
``robust_damping``).

>>> to_html("k_I <= 2")
'<math><msub><mi>k</mi><mi>I</mi></msub></math> ≤ 2'
>>> to_html("s_hat = +-15.449j")
'<math><mi>ŝ</mi></math> = ±15.449j'
>>> to_html("a < b & c")
'a &lt; b &amp; c'
"""

from __future__ import annotations

import functools
import html
import re
import unicodedata

__all__ = ["GREEK", "column_html", "identifier", "to_html", "to_mathtext", "to_text", "typeset"]

#: Greek letters by their names in flexarm's texts
GREEK = {
    "alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "epsilon": "ε", "eps": "ε", "zeta": "ζ", "eta": "η",
    "theta": "θ", "kappa": "κ", "lambda": "λ", "mu": "μ", "nu": "ν", "xi": "ξ", "pi": "π", "rho": "ρ",
    "sigma": "σ", "tau": "τ", "phi": "φ", "chi": "χ", "psi": "ψ", "omega": "ω",
    "Gamma": "Γ", "Delta": "Δ", "Theta": "Θ", "Lambda": "Λ", "Phi": "Φ", "Psi": "Ψ", "Omega": "Ω",
}
#: accents as combining characters (NFC makes s + hat the single letter ŝ, rendered in italic)
_ACCENTS = {"hat": "\u0302", "dot": "\u0307", "ddot": "\u0308", "bar": "\u0304", "tilde": "\u0303"}
_GREEK_ALT = "|".join(sorted(GREEK, key=len, reverse=True))

# an identifier: a one-letter or Greek base, then _parts (letters/digits/Greek names, an accent), maybe a star
_PART = r"[A-Za-z0-9]+\*?"
_IDENT = rf"(?:{_GREEK_ALT}|[A-Za-z])(?:_{_PART})+|(?:{_GREEK_ALT})(?![A-Za-z0-9_])"
_NUMBER = r"\d+(?:\.\d+)?"
_EXP = rf"-?\d+|-?[A-Za-z]|\((?:[^()]{{1,12}})\)|(?:{_GREEK_ALT})"
_TOKEN = re.compile(
    rf"""(?P<signpow>\((?P<sb>-?\d+)\)\^(?P<se>[A-Za-z0-9]+))               # (-1)^i
      | (?P<sqrt>\bsqrt\s*(?P<sa>\d+|[A-Za-z]\b))                           # sqrt 2, sqrt(2) stays text
      | (?P<pow>(?<![\w.])(?P<pb>{_IDENT}|{_NUMBER}|[A-Za-z])\^(?P<pe>{_EXP}))  # x^2, 3.927^2, beta_n^4
      | (?P<postpow>(?<=\))\^(?P<qe>-?\d+|[A-Za-z]\b))                      # beta_n(k)^2
      | (?P<ident>(?<![\w.])(?<![A-Za-z]-)(?:{_IDENT})(?![\w(]*\.\w))       # k_I, s_hat, lambda
      | (?P<minf>(?<![\w.])-inf\b) | (?P<inf>(?<![\w.])inf\b)
      | (?P<op><=|>=|!=|\+-|->|\bsqrt\(|(?<=\s)--(?=\s)|(?<=\s)-(?=\s)          # operators, dashes, minus signs
             |(?:(?<=[\s(=,\[])|^)-(?=\d)|(?<=[(=])-(?=[A-Za-z(]))
    """,
    re.VERBOSE,
)
_OPS = {"<=": "≤", ">=": "≥", "!=": "≠", "+-": "±", "->": "→", "sqrt(": "√(", "--": "—", "-": "−"}


def column_html(name) -> str:
    """A table column name as :func:`to_html`, with the underscores of a snake_case key as spaces
    (``paper_beta`` -> "paper β"; ``s_hat/j`` and ``k_I`` stay symbols)."""
    words = []
    for w in str(name).split(" "):
        if re.fullmatch(r"[a-z]{2,}(?:_[a-z0-9]+)+", w) and w.split("_")[0] not in GREEK:
            w = " ".join(w.split("_"))
        words.append(w)
    return to_html(" ".join(words))


def _e(text: str) -> str:
    return html.escape(text, quote=False)


def _mrow(items: list) -> str:
    return items[0] if len(items) == 1 else "<mrow>" + "".join(items) + "</mrow>"


def _atoms(text: str) -> list:
    """A subscript or exponent: Greek names become letters, digits numbers, runs of 1-3 letters italic letters."""
    out = []
    for m in re.finditer(rf"({_GREEK_ALT})|(\d+)|([A-Za-z]+)|(\*)|(-)|(.)", text):
        greek, digits, letters, star, minus, other = m.groups()
        if greek and (m.end() == len(text) or not text[m.end()].isalpha() or text[m.end()].isdigit()):
            out.append(f"<mi>{GREEK[greek]}</mi>")
        elif digits:
            out.append(f"<mn>{digits}</mn>")
        elif greek or letters:
            word = m.group(0)
            out.extend(f"<mi>{_e(c)}</mi>" for c in word) if len(word) <= 3 else out.append(f"<mi>{_e(word)}</mi>")
        elif star:
            out.append("<mo>*</mo>")
        elif minus:
            out.append("<mo>−</mo>")
        else:
            out.append(f"<mo>{_e(other)}</mo>")
    return out


def _parts(name: str) -> tuple:
    """``omega_alpha1`` -> base, accents, subscripts, star: ``("omega", [], ["alpha1"], False)``."""
    parts = name.split("_")
    base, rest = parts[0], parts[1:]
    accents = [a for a in rest if a in _ACCENTS]
    subs = [a for a in rest if a not in _ACCENTS]
    star = bool(subs) and subs[-1].endswith("*")
    if star:
        subs[-1] = subs[-1][:-1]
    return base, accents, subs, star


def identifier(name: str) -> str:
    """The MathML (inner, without ``<math>``) of one identifier: ``omega_alpha1``, ``I_h_hat``, ``k_j*``."""
    base, accents, subs, star = _parts(name)
    letter = GREEK.get(base, base) + "".join(_ACCENTS[a] for a in accents)
    core = f"<mi>{_e(unicodedata.normalize('NFC', letter))}</mi>"
    sub = _mrow(sum((_atoms(s) for s in subs if s), [])) if any(subs) else ""
    if sub and star:
        return f"<msubsup>{core}{sub}<mo>*</mo></msubsup>"
    if sub:
        return f"<msub>{core}{sub}</msub>"
    if star:
        return f"<msup>{core}<mo>*</mo></msup>"
    return core


def _base(text: str) -> str:
    if re.fullmatch(_NUMBER, text):
        return f"<mn>{text}</mn>"
    return identifier(text)


def _exponent(text: str) -> str:
    if text.startswith("(") and text.endswith(")"):
        text = text[1:-1]
    return _mrow(_atoms(text))


def _math(inner: str) -> str:
    return f"<math>{inner}</math>"


def to_html(text) -> str:
    """``text`` escaped for HTML, with its mathematics as MathML (see the module docstring)."""
    return _to_html("" if text is None else str(text))


@functools.lru_cache(maxsize=4096)
def _to_html(text: str) -> str:  # a page converts each of its ~400 distinct strings about 3 times
    out, pos = [], 0
    for m in _TOKEN.finditer(text):
        out.append(_e(text[pos:m.start()]))
        pos = m.end()
        if m.group("signpow"):
            base = m.group("sb").replace("-", "−")
            out.append(_math(f"<msup><mrow><mo>(</mo><mn>{base}</mn><mo>)</mo></mrow>"
                             f"{_exponent(m.group('se'))}</msup>"))
        elif m.group("sqrt"):
            out.append(_math(f"<msqrt>{_mrow(_atoms(m.group('sa')))}</msqrt>"))
        elif m.group("pow"):
            out.append(_math(f"<msup>{_base(m.group('pb'))}{_exponent(m.group('pe'))}</msup>"))
        elif m.group("postpow"):
            out.append(_math(f"<msup><mrow></mrow>{_exponent(m.group('qe'))}</msup>"))
        elif m.group("ident"):
            out.append(_math(identifier(m.group("ident"))))
        elif m.group("minf"):
            out.append("−∞")
        elif m.group("inf"):
            out.append("∞")
        else:
            out.append(_OPS[m.group("op")])
    out.append(_e(text[pos:]))
    return "".join(out)


_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
_SUBSCRIPT = dict(zip("0123456789aehijklmnoprstuvx", "₀₁₂₃₄₅₆₇₈₉ₐₑₕᵢⱼₖₗₘₙₒₚᵣₛₜᵤᵥₓ", strict=True))
_TEXT_TOKEN = re.compile(rf"(?<![\w./-])({_GREEK_ALT})(?![A-Za-z])|_hat\b|\^(-?\d+)\b|<=|>=|!=|\+-|->"
                         r"|(?<![\w.])-inf\b|(?<=[A-Za-z\u0370-\u03ff])_([0-9aehijklmnoprstuvx])(?![A-Za-z0-9_])"
                         r"|\bsqrt ?(?=\d)|(?<=\s)-(?=\s)")


def to_text(text) -> str:
    """Plain text with the same notation in Unicode (Greek letters, ŝ, superscript digits, ≤): for tooltips.

    >>> to_text("omega_alpha1(k = 0.592) = 3.927^2, s_hat <= 2")
    'ω_α1(k = 0.592) = 3.927², ŝ ≤ 2'
    """
    text = "" if text is None else str(text)
    text = re.sub(rf"(?<=_)({_GREEK_ALT})(?=\d|\b|_)", lambda m: GREEK[m.group(1)], text)

    def sub(m):
        t = m.group(0)
        if m.group(1):
            return GREEK[m.group(1)]
        if t == "_hat":
            return "\u0302"
        if m.group(2):
            return m.group(2).translate(_SUPERSCRIPT)
        if m.group(3):
            return _SUBSCRIPT[m.group(3)]
        if t.startswith("sqrt"):
            return "√"
        if t == "-":
            return "−"
        return {"<=": "≤", ">=": "≥", "!=": "≠", "+-": "±", "->": "→"}.get(t, "−∞")

    return unicodedata.normalize("NFC", _TEXT_TOKEN.sub(sub, text))


_TEX_GREEK = {"eps": "epsilon"}
_TEX_ACCENTS = {"hat": r"\hat", "dot": r"\dot", "ddot": r"\ddot", "bar": r"\bar", "tilde": r"\tilde"}


def _tex_atoms(text: str) -> str:
    out = []
    for m in re.finditer(rf"({_GREEK_ALT})|(\d+)|([A-Za-z]+)|(\*)|(.)", text):
        greek, digits, letters, star, other = m.groups()
        if greek and (m.end() == len(text) or not text[m.end()].isalpha()):
            out.append("\\" + _TEX_GREEK.get(greek, greek) + " ")
        elif digits:
            out.append(digits)
        elif greek or letters:
            word = m.group(0)
            out.append(word if len(word) <= 3 else rf"\mathrm{{{word}}}")
        elif star:
            out.append("*")
        else:
            out.append("-" if other == "-" else "\\" + other if other in "{}_^$%#&" else other)
    return "".join(out).strip()


def _tex_identifier(name: str) -> str:
    base, accents, subs, star = _parts(name)
    core = "\\" + _TEX_GREEK.get(base, base) if base in GREEK else base
    for a in accents:
        core = f"{_TEX_ACCENTS[a]}{{{core}}}"
    sub = " ".join(_tex_atoms(s) for s in subs if s)
    return core + (f"_{{{sub}}}" if sub else "") + ("^*" if star else "")


def to_mathtext(text) -> str:
    """``text`` for a matplotlib label: each symbol of the notation as ``$...$`` mathtext, operators in Unicode.

    >>> to_mathtext("beta_n  (zeros at s_hat = +-j beta_n^2)")
    '$\\\\beta_{n}$  (zeros at $\\\\hat{s}$ = ±j ${\\\\beta_{n}}^{2}$)'
    """
    text = "" if text is None else str(text)
    if "$" in text:
        return text  # already mathtext
    out, pos = [], 0
    for m in _TOKEN.finditer(text):
        out.append(text[pos:m.start()])
        pos = m.end()
        if m.group("signpow"):
            out.append(f"$({m.group('sb')})^{{{_tex_atoms(m.group('se'))}}}$")
        elif m.group("sqrt"):
            out.append(rf"$\sqrt{{{_tex_atoms(m.group('sa'))}}}$")
        elif m.group("postpow"):
            out.append(f"$^{{{_tex_atoms(m.group('qe'))}}}$")
        elif m.group("pow"):
            b, e = m.group("pb"), m.group("pe")
            base = b if re.fullmatch(_NUMBER, b) else _tex_identifier(b)
            e = e[1:-1] if e.startswith("(") and e.endswith(")") else e
            out.append(f"${{{base}}}^{{{_tex_atoms(e)}}}$")
        elif m.group("ident"):
            out.append(f"${_tex_identifier(m.group('ident'))}$")
        elif m.group("minf"):
            out.append(r"$-\infty$")
        elif m.group("inf"):
            out.append(r"$\infty$")
        else:
            out.append(_OPS[m.group("op")])
    out.append(text[pos:])
    return "".join(out)


def typeset(fig):
    """Write flexarm's ASCII notation in ``fig``'s texts as matplotlib mathtext (titles, axis labels, notes)
    and as Unicode in its legends (faster to draw): ``s_hat`` as $\\hat{s}$, ``beta_n^2`` as $\\beta_n^2$.

    Texts that already hold ``$`` are left alone; returns ``fig``.
    """
    texts = ([fig._suptitle] if getattr(fig, "_suptitle", None) is not None else []) + list(getattr(fig, "texts", []))
    axes = list(fig.axes)
    axes += [c for ax in fig.axes for c in getattr(ax, "child_axes", [])]
    for ax in axes:
        texts += [ax.title, getattr(ax, "_left_title", None), getattr(ax, "_right_title", None), ax.xaxis.label,
                  ax.yaxis.label, *ax.texts]
        leg = ax.get_legend()
        if leg is not None:
            for t in leg.get_texts():
                t.set_text(to_text(t.get_text()))
    for t in texts:
        if t is not None and t.get_text():
            t.set_text(to_mathtext(t.get_text()))
    return fig
