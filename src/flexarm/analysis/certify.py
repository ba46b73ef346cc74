r"""Certified enclosures with ball arithmetic (python-flint's arb).

Every number here comes with a rigorous error bound: arb evaluates
``cosh, sin, ...`` on balls ``[m +- r]`` and returns balls guaranteed to
contain the exact result. A root is certified by

1. a **sign change** of f at the ends of a bracket ``[lo, hi]``, both
   evaluated rigorously (existence, by continuity), and
2. a **derivative bound**: the ball ``f'([lo, hi])`` excludes 0, so f is
   strictly monotone on the bracket (uniqueness);

the bracket is then shrunk by the interval Newton operator
``N(X) = m - f(m)/f'(X)``, ``X <- X \cap N(X)`` (which keeps the root), to a
ball of radius ~2^-prec. Used for

* each entry of Table 1: the root of ``N(beta, k) = (1-k)P + kQ`` (Eq. 22)
  with k the binary value of the printed decimal (as the float code uses it);
  at k = 0.592, roots 3..6 are certified **absent** from the real axis by
  showing ``N != 0`` on ``[c_2, c_6]`` (ball evaluation on a subdivision);
* the breakaways ``k_j* = -g(c_j)/(1 - g(c_j))``, g = P/Q, from a certified
  c_j (root of R = cosh c sin c - cos c sinh c, ``R' = 2 sin c sinh c``), and
  the ordering ``k_1* > k_3* > k_5* > 2 - sqrt 2`` and ``k_1* > 0.592``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import paper
from ..model.roots import clamped_pinned_roots, output_zero_roots
from ..validation import check_count

__all__ = ["Enclosure", "certified_breakaways", "certified_summary", "certified_table1", "enclose_root"]

PREC = 212  #: working precision in bits (about 64 digits)


def _flint():
    try:
        import flint
    except ImportError as e:  # pragma: no cover - python-flint is a runtime dependency
        raise RuntimeError("certified results need python-flint (pip install python-flint)") from e
    flint.ctx.prec = PREC
    return flint


@dataclass(frozen=True)
class Enclosure:
    """A rigorous ball ``[mid +- rad]`` containing one exact value."""

    name: str
    text: str  #: arb's own decimal representation of the ball
    mid: float
    rad: float
    unique: bool = True  #: for roots: existence and uniqueness in the starting bracket proved

    @property
    def digits(self) -> int:
        """Correct significant digits implied by the radius."""
        if self.rad == 0:
            return 64
        return int(math.floor(-math.log10(self.rad / max(abs(self.mid), 1e-300))))

    def contains(self, x: float, slack: float = 0.0) -> bool:
        """``|x - mid| <= rad + slack`` (for comparing a float result with its own error bound)."""
        return abs(x - self.mid) <= self.rad + slack

    def to_dict(self) -> dict:
        return {"name": self.name, "enclosure": self.text, "mid": self.mid, "rad": self.rad, "digits": self.digits,
                "unique": self.unique}


def _ball(flint, x):
    return x if isinstance(x, flint.arb) else flint.arb(x)


def _encl(name, x, unique=True) -> Enclosure:
    return Enclosure(name, x.str(30, radius=True), float(x.mid()), float(x.rad()), unique)


def enclose_root(f, df, lo: float, hi: float, *, name: str = "root", maxiter: int = 60):
    """Certify the unique root of f in ``[lo, hi]`` and shrink it by interval Newton.

    ``f`` and ``df`` map arb balls to arb balls. Returns (arb ball, Enclosure).

    Raises
    ------
    ArithmeticError
        If the signs at the ends are not certainly opposite, or ``df`` may
        vanish on the bracket (no certificate: try a smaller bracket).
    """
    flint = _flint()
    a, b = flint.arb(lo), flint.arb(hi)
    fa, fb = f(a), f(b)
    if not ((fa < 0 and fb > 0) or (fa > 0 and fb < 0)):
        raise ArithmeticError(f"{name}: no certified sign change on [{lo!r}, {hi!r}] (f = {fa}, {fb})")
    X = a.union(b)
    if df(X).contains(0):
        raise ArithmeticError(f"{name}: f' may vanish on [{lo!r}, {hi!r}]; uniqueness not certified")
    for _ in range(maxiter):  # interval Newton: the exact root stays in X
        m = flint.arb(X.mid())
        new = X.intersection(m - f(m) / df(X))
        done = not (new.rad() < 0.9 * X.rad())
        X = new
        if done:
            break
    return X, _encl(name, X)


# ---------------------------------------------------------------------------
# the functions, in ball arithmetic
# ---------------------------------------------------------------------------


def _c_of_k(flint, k):
    if k == -math.inf:
        return flint.arb(-1)
    kk = flint.arb(k)
    return kk / (1 - kk)


def _N(b, c):
    """N/(1-k) = cosh b sin b + cos b sinh b + c (sin b + sinh b)."""
    sb, cb, shb, chb = b.sin(), b.cos(), b.sinh(), b.cosh()
    return chb * sb + cb * shb + c * (sb + shb)


def _dN(b, c):
    cb, chb = b.cos(), b.cosh()
    return 2 * chb * cb + c * (cb + chb)


def _R(b):
    return b.cosh() * b.sin() - b.cos() * b.sinh()


def _dR(b):
    return 2 * b.sin() * b.sinh()


def _nonzero_on(flint, f, lo, hi, pieces=64, max_evals=200_000) -> bool:
    """Certify f != 0 on the ball [lo, hi] (arb endpoints) by adaptive subdivision."""
    stack = []
    L = hi - lo
    for i in range(pieces):
        stack.append((lo + L * i / pieces, lo + L * (i + 1) / pieces))
    evals = 0
    while stack:
        a, b = stack.pop()
        evals += 1
        if evals > max_evals:
            return False
        if not f(a.union(b)).contains(0):
            continue
        if float((b - a).mid()) < 1e-12:
            return False
        m = (a + b) / 2
        stack += [(a, m), (m, b)]
    return True


# ---------------------------------------------------------------------------
# certified results
# ---------------------------------------------------------------------------


def certified_breakaways(count: int = 3) -> dict:
    """Certified c_j and k_j* for j = 1, 3, .., 2 count - 1, with the ordering down to 2 - sqrt 2."""
    count = check_count("count", count, maximum=50)
    flint = _flint()
    cf = clamped_pinned_roots(2 * count).beta
    out, ks = [], []
    for i in range(count):
        j = 2 * i + 1
        c0 = float(cf[j - 1])
        cx, ce = enclose_root(_R, _dR, c0 * (1 - 1e-12), c0 * (1 + 1e-12), name=f"c_{j}")
        g = _N(cx, flint.arb(0)) / (cx.sin() + cx.sinh())  # g = P/Q at c_j
        k = -g / (1 - g)
        ks.append(k)
        out.append({"j": j, "c": ce.to_dict(), "shat": _encl(f"c_{j}^2", cx * cx).to_dict(),
                    "k": _encl(f"k_{j}*", k).to_dict()})
    klim = 2 - flint.arb(2).sqrt()
    ordering = all(ks[i] > ks[i + 1] for i in range(len(ks) - 1)) and ks[-1] > klim
    printed = flint.arb(str(paper.MINIMUM_PHASE_K_MAX))
    return {"breakaways": out, "k_limit": _encl("2 - sqrt(2)", klim).to_dict(),
            "decreasing_to_limit": bool(ordering),
            "k1_above_0.592": bool(ks[0] > printed), "k_limit_below_0.592": bool(klim < printed),
            "k3_below_0.592": bool(len(ks) > 1 and ks[1] < printed)}


def certified_table1(delta: float = 1e-9) -> list[dict]:
    """Certified enclosures of every Table 1 root (k as the binary value of the printed decimal).

    Each real root gets the bracket ``beta (1 +- delta)`` around the float
    root; entries with no real root (k = 0.592, n = 3..6) are certified by
    ``N != 0`` on ``[c_2, c_6]``.
    """
    flint = _flint()
    rows = []
    cf = clamped_pinned_roots(6).beta
    for k in paper.TABLE1:
        r = output_zero_roots(6, k)
        c = _c_of_k(flint, k)
        absent = None
        for i in range(6):
            n = i + 1
            entry = {"k": "-inf" if k == -math.inf else k, "n": n, "float_beta": None, "status": str(r.status[i])}
            if r.status[i] == "origin":
                entry.update(float_beta=0.0, enclosure=Enclosure("beta", "0 (exact: P(0) = Q(0) = 0)", 0.0,
                                                                 0.0).to_dict())
            elif r.status[i] in ("simple", "double"):
                b = float(r.beta[i])
                _, e = enclose_root(lambda x, c=c: _N(x, c), lambda x, c=c: _dN(x, c), b * (1 - delta),
                                    b * (1 + delta), name=f"beta_{n}(k={k})")
                err = max(float(r.residual[i]), 4 * np.finfo(float).eps) * b  # the float's own stated error
                entry.update(float_beta=b, float_error=err, enclosure=e.to_dict(), float_inside=e.contains(b, err))
            else:
                if absent is None:
                    lo = float(cf[1]) * (1 - 1e-12)
                    hi = float(cf[5]) * (1 + 1e-12)
                    absent = _nonzero_on(flint, lambda x, c=c: _N(x, c), flint.arb(lo), flint.arb(hi))
                entry.update(enclosure=None, certified_absent=bool(absent),
                             reason="N(beta, k) != 0 on [c_2, c_6] (certified): no real root")
            rows.append(entry)
    return rows


def certified_summary(count: int = 3) -> dict:
    """Everything ``flexarm minphase --certified`` prints: breakaways, k_1*, ordering, Table 1."""
    br = certified_breakaways(count)
    return {"precision_bits": PREC, **br, "k1": br["breakaways"][0]["k"], "table1": certified_table1()}
