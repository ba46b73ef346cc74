r"""Passivity of G_yu(s_hat)/s_hat: residues, interlacing, positive-real test (Sec. 2.3).

G_yu/s_hat is lossless: its poles are s_hat = 0 and ``+-j i^2 pi^2`` (zeros of
S = sin b sinh b, A2; none off the imaginary axis) and, off the poles,
``G_yu(j w)`` is real, so ``Re G_yu(j w)/(j w) = 0``. Its Mittag-Leffler form
(Eq. 26, ``docs/derivation.md`` section 5) is

.. math:: \frac{G_{yu}(\hat s)}{\hat s} = \frac{A_0}{\hat s}
          + \sum_{i \ge 1} \frac{A_i \hat s}{\hat s^2 + i^4\pi^4},\qquad
          A_0 = \frac1l,\quad A_i = \frac2l\,(1 - k + k(-1)^i),

exactly. A lossless function is positive real iff every residue at its
imaginary-axis poles is >= 0, so **G_yu/s_hat is positive real (passive) iff
k <= 1/2**:

* k < 1/2: all ``A_i > 0``; the poles and zeros strictly interlace,
  ``0 < w_a1 < pi^2 < w_a2 < 4 pi^2 < ...`` -- from the signs
  ``N(n pi) = sinh(n pi) [(1 - k)(-1)^n + k]`` (+ at even n, ``2k - 1 < 0`` at
  odd n) there is a root in every ``((n-1) pi, n pi)``, and exactly one by the
  piece count of :mod:`flexarm.model.roots`;
* k = 1/2: the odd residues vanish -- N(n pi) = 0 for odd n, the zeros cancel
  the poles ``+-j n^2 pi^2``; what remains, ``A_0/s + sum_{i even} (2/l) s/(s^2 + i^4 pi^4)``,
  is positive real and interlaces (the paper's ``k < 0.5`` leaves out this
  endpoint, which is still passive);
* 1/2 < k <= 2 - sqrt 2: minimum phase (all zeros on the imaginary axis) but
  **not** passive: ``A_i = (2/l)(1 - 2k) < 0`` for odd i; interlacing fails
  with two zeros between the poles ``(2m-1)^2 pi^2`` and ``(2m)^2 pi^2`` and
  none between ``(2m)^2 pi^2`` and ``(2m+1)^2 pi^2``;
* k > 2 - sqrt 2: neither (zeros in the open right half-plane as well).

The paper's truncated residue, Eq. (27), is evaluated here in the stable
form ``A_i^N = -A_0 prod_n (1 - p_i/z_n) / prod_{n != i} (1 - p_i/p_n)``
(``p_n = n^4 pi^4``, ``z_n = w_an^2``; log-sums, no overflowing products).
Written out it equals the printed formula with the prefactor ``1/p_i``: the
printed ``1/w_ai^2`` is a slip (it scales A_i by ``p_i/z_i``; the sign, and so
the verdict, is unaffected).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..display import TableDisplay, new_axes
from ..model.arm import PAPER_ARM, Arm
from ..model.roots import output_zero_roots
from ..model.special import terms_real
from ..model.transfer import G_yu
from ..validation import check_count, check_k
from .minphase import K_LIMIT, is_minimum_phase

__all__ = [
    "PASSIVE_K_MAX",
    "PassivityResult",
    "interlacing",
    "passivity",
    "positive_real_test",
    "residue_convergence",
    "residues",
    "residues_eq27",
    "residues_numeric",
]

#: G_yu/s_hat is positive real iff k <= PASSIVE_K_MAX (closed).
PASSIVE_K_MAX = 0.5


def residues(k, count: int = 10, arm: Arm = PAPER_ARM) -> tuple[float, np.ndarray]:
    """Exact ``(A_0, [A_1..A_count])`` of G_yu/s_hat (Eq. 26): 1/l and (2/l)(1 - k + k(-1)^i)."""
    m = G_yu(k, arm).modal(check_count("count", count))
    return float(m.A0), np.asarray(m.A, dtype=float)


def residues_numeric(k, count: int = 10, arm: Arm = PAPER_ARM, h: float = 1e-5) -> np.ndarray:
    """A_i from the closed-form G_yu near each pole, independently of the residue formula.

    ``A_i = lim (s^2 + w_i^2) G(s)/s^2`` with ``s = j w_i (1 + d)`` on the
    imaginary axis (where G is real), averaged over ``d = +-h`` (error
    O(h^2) + O(eps/h)).
    """
    k = check_k(k)
    count = check_count("count", count)
    i = np.arange(1, count + 1, dtype=float)
    w = (i * np.pi) ** 2
    out = np.zeros(count)
    for d in (h, -h):
        om = w * (1 + d)
        b = np.sqrt(om)
        t = terms_real(b)
        G = b * ((1 - k) * t.P + k * t.Q) / (2 * arm.length * t.S)
        out += 0.5 * ((1 + d) ** 2 - 1) / (1 + d) ** 2 * G
    return out


def residues_eq27(k, pairs: int, indices=None, arm: Arm = PAPER_ARM, *, printed: bool = False) -> np.ndarray:
    """The truncated residues of Eq. (27) with ``pairs`` pole-zero pairs (exact zeros w_an).

    ``A_i^N = -A_0 prod_{n<=N} (1 - p_i/z_n) / prod_{n<=N, n != i} (1 - p_i/p_n)``,
    evaluated as a sum of complex logarithms (zeros that left the axis come
    in conjugate pairs, so the product is real). ``printed=True`` applies the
    printed prefactor (``1/w_ai^2`` instead of ``1/p_i``), i.e. multiplies by
    ``p_i/z_i``. ``indices`` defaults to 1..min(pairs, 10).
    """
    k = check_k(k)
    pairs = check_count("pairs", pairs, maximum=1_000_000)
    idx = np.arange(1, min(pairs, 10) + 1) if indices is None else np.asarray(indices, dtype=int)
    r = output_zero_roots(pairs, k)
    z = r.complex_beta.astype(complex) ** 4
    if not np.all(np.isfinite(z)):
        raise RuntimeError(f"k = {k:g}: some zeros could not be located; Eq. (27) needs all {pairs}")
    n = np.arange(1, pairs + 1, dtype=float)
    p = (n * np.pi) ** 4
    pi_ = (idx.astype(float) * np.pi) ** 4
    with np.errstate(divide="ignore"):  # a zero on a pole (k = 1/2, odd i) gives log 0 -> A_i = 0
        num = np.sum(np.log((1 - pi_[:, None] / z[None, :]).astype(complex)), axis=1)
    ratio = 1 - pi_[:, None] / p[None, :]
    ratio[np.arange(idx.size), idx - 1] = 1.0
    den = np.sum(np.log(ratio.astype(complex)), axis=1)
    A = -np.exp(num - den).real / arm.length
    if printed:
        A = A * pi_ / z[idx - 1].real
    return A


def residue_convergence(k, pairs=(6, 12, 25, 50, 100, 200, 400), count: int = 6, arm: Arm = PAPER_ARM) -> dict:
    """Max relative error of Eq. (27) (corrected, and as printed) against the exact A_i, i <= count.

    Also the fitted log-log slope of the corrected error against N.
    """
    _, A = residues(k, count, arm)
    rows = []
    for N in pairs:
        if N < count:
            continue
        a = residues_eq27(k, N, np.arange(1, count + 1), arm)
        ap = residues_eq27(k, N, np.arange(1, count + 1), arm, printed=True)
        scale = np.abs(A).max()
        rows.append({"N": int(N), "max_rel_error": float(np.max(np.abs(a - A)) / scale),
                     "max_rel_error_printed": float(np.max(np.abs(ap - A)) / scale)})
    e = np.array([r["max_rel_error"] for r in rows])
    N = np.array([r["N"] for r in rows], dtype=float)
    ok = e > 1e-14
    slope = float(np.polyfit(np.log(N[ok]), np.log(e[ok]), 1)[0]) if ok.sum() >= 2 else float("nan")
    return {"k": float(k), "rows": rows, "slope": slope}


def interlacing(k, count: int = 20) -> dict:
    """Interlacing of the zeros w_an = beta_n^2 with the poles 0, pi^2, 4 pi^2, ... of G_yu/s_hat.

    ``strict``: every zero real and ``(n-1) pi < beta_n < n pi`` for n <= count;
    ``after_cancellation``: poles and zeros alternate after removing zeros
    equal to poles (k = 1/2) with their poles; ``zeros_between_poles``: how
    many (non-cancelled) zeros lie in each ``((i-1)^2 pi^2, i^2 pi^2)``,
    i = 1..count.
    """
    k = check_k(k)
    count = check_count("count", count, maximum=1_000_000)
    r = output_zero_roots(count + 2, k)
    b = r.beta
    real = np.isfinite(b)
    edges = np.arange(0, count + 1) * np.pi
    on_pole = real & (np.abs(b / np.pi - np.rint(b / np.pi)) <= 1e-12 * np.maximum(b, 1.0)) & (b > 0)
    free = real & ~on_pole
    per = [int(np.sum(free & (b > edges[i]) & (b < edges[i + 1]))) for i in range(count)]
    strict = bool(np.all(real[:count]) and all(c == 1 for c in per) and not np.any(on_pole[:count]))
    # after cancelling zeros that sit on poles, the remaining poles and zeros must alternate
    pol = [float(x) for x in edges[1:] if not np.any(on_pole & (np.abs(b - x) < 1e-9 * x))]
    zer = [float(x) for x in b[real & ~on_pole] if x < edges[-1]]
    seq = sorted([(0.0, "p")] + [(x, "p") for x in pol] + [(x, "z") for x in zer])
    alt = bool(np.all(real[:count])) and all(seq[i][1] != seq[i + 1][1] for i in range(len(seq) - 1))
    return {"strict": strict, "after_cancellation": alt, "zeros_between_poles": per,
            "cancelled_poles": [int(round(x / np.pi)) for x in b[on_pole] if x < edges[-1]]}


def positive_real_test(k, arm: Arm = PAPER_ARM, *, modes: int = 8, sigmas=(1e-2, 1e-4), points: int = 4000) -> dict:
    """Direct test of Re[G_yu(s)/s] >= 0 near the boundary of the right half-plane.

    The exact closed-form G_yu is evaluated on ``s = sigma + j w`` for each
    sigma, with w on a uniform grid over ``(0, (modes + 1/2)^2 pi^2)`` plus
    points clustered at every pole (``w_i + sigma {-2..2}``). A negative
    residue A_i shows up as ``Re ~ A_i/(2 sigma)`` at ``w = w_i``. Returns the
    minimum of Re (and where), normalised by the largest |G/s| on the grid;
    ``passes`` if it is >= -1e-9.
    """
    G = G_yu(k, arm)
    wmax = ((modes + 0.5) * np.pi) ** 2
    poles = (np.arange(1, modes + 1) * np.pi) ** 2
    worst = {"min_re": np.inf}
    for sg in sigmas:
        w = np.concatenate([np.linspace(0.0, wmax, points), (poles[:, None] + sg * np.linspace(-2, 2, 9)).ravel()])
        s = sg + 1j * w
        v = G(s) / s
        re = v.real / np.max(np.abs(v))
        i = int(np.argmin(re))
        if re[i] < worst["min_re"]:
            worst = {"min_re": float(re[i]), "at_shat": [float(sg), float(w[i])], "sigma": float(sg)}
    worst["passes"] = bool(worst["min_re"] >= -1e-9)
    return worst


@dataclass(frozen=True)
class PassivityResult(TableDisplay):
    """Passivity verdict of G_yu/s_hat at one k (see the module docstring).

    ``passive`` is the exact verdict (k <= 1/2, from the exact residues);
    ``positive_real_grid`` and ``residues_numeric`` are the independent
    numerical checks on the closed-form function.
    """

    k: float
    minimum_phase: bool
    passive: bool
    interlacing: bool
    interlacing_after_cancellation: bool
    zeros_between_poles: list
    A0: float
    residues: np.ndarray
    residues_numeric: np.ndarray
    residues_eq27: np.ndarray
    positive_real_grid: dict
    reason: str

    def _display_table(self):
        rows = [[0, self.A0, None]] + [[i + 1, float(a), float(b) if i < len(self.residues_eq27) else None]
                                       for i, (a, b) in enumerate(zip(self.residues, list(self.residues_eq27)
                                                                      + [np.nan] * len(self.residues), strict=False))]
        rows = [[r[0], r[1], None if r[2] is None or not np.isfinite(r[2]) else r[2]] for r in rows]
        return (f"G_yu/s_hat at k = {self.k:g}: passive = {self.passive}, minimum phase = {self.minimum_phase}; "
                f"{self.reason}", ["i", "A_i (exact)", "A_i (Eq. 27, 6 pairs)"], rows)

    def to_dict(self) -> dict:
        return {
            "k": self.k, "minimum_phase": self.minimum_phase, "passive": self.passive,
            "interlacing": self.interlacing, "interlacing_after_cancellation": self.interlacing_after_cancellation,
            "zeros_between_poles": self.zeros_between_poles,
            "residues": [self.A0] + [float(a) for a in self.residues],
            "residues_numeric": [float(a) for a in self.residues_numeric],
            "residues_eq27_6pairs": [float(a) for a in self.residues_eq27],
            "positive_real_grid": self.positive_real_grid,
            "passive_k_max": PASSIVE_K_MAX, "paper_passive_k_sup": 0.5, "minimum_phase_k_max": K_LIMIT,
            "reason": self.reason,
        }

    def __str__(self) -> str:
        res = ", ".join(f"{a:.6g}" for a in self.residues[:6])
        return "\n".join([
            f"G_yu/s_hat at k = {self.k:g}: passive = {self.passive}, minimum phase = {self.minimum_phase}, "
            f"interlacing = {self.interlacing}",
            f"residues A_0 = {self.A0:.6g}, A_1.. = {res}, ...",
            f"Re G/s on the grid: min {self.positive_real_grid['min_re']:.3g} "
            f"({'passes' if self.positive_real_grid['passes'] else 'fails'})",
            f"reason: {self.reason}",
        ])

    def plot(self, ax=None):
        """Stem plot of the exact residues A_i (and Eq. 27 with 6 pairs); returns the matplotlib Figure."""
        fig, ax = new_axes(ax)
        i = np.arange(1, len(self.residues) + 1)
        ax.axhline(0, color="k", lw=0.5)
        ax.stem(i, self.residues, label="exact A_i")
        m = min(len(self.residues_eq27), len(i))
        ax.plot(i[:m], self.residues_eq27[:m], "x", label="Eq. 27, 6 pairs")
        ax.set_xlabel("i")
        ax.set_ylabel("A_i")
        ax.set_title(f"Residues of G_yu/s_hat, k = {self.k:g} ({'passive' if self.passive else 'not passive'})")
        ax.legend()
        return fig


def _reason(k: float, mp: bool) -> str:
    if k < 0.5:
        return ("all residues positive (A_0 = 1/l, A_i = (2/l)(1 - k + k(-1)^i) > 0) and poles and zeros strictly "
                "interlace: lossless positive real")
    if k == 0.5:
        return ("odd residues vanish: the zeros at beta = n pi (n odd) cancel the poles; the reduced function has "
                "positive residues and interlaces: positive real (lossless), though not strictly interlacing")
    if mp:
        return (f"minimum phase (all zeros on the imaginary axis) but not passive: the residues at the odd poles are "
                f"(2/l)(1 - 2k) = {2 * (1 - 2 * k):.3g}/l < 0; two zeros lie between the poles (2m-1)^2 pi^2 and "
                "(2m)^2 pi^2, none between (2m)^2 pi^2 and (2m+1)^2 pi^2")
    return ("neither minimum phase (zeros in the open right half-plane, k > 2 - sqrt 2) nor passive (negative "
            "residues at the odd poles)")


def passivity(k, count: int = 10, arm: Arm = PAPER_ARM) -> PassivityResult:
    """Passivity of G_yu/s_hat at ``k``: exact verdict with the numerical checks.

    Examples
    --------
    >>> r = passivity(0.4)
    >>> r.passive, r.interlacing, round(float(r.residues[0]) * 0.85, 6)
    (True, True, 0.4)
    """
    k = check_k(k)
    count = check_count("count", count, maximum=10_000)
    mp = is_minimum_phase(k)
    A0, A = residues(k, count, arm)
    il = interlacing(k, count) if mp else {"strict": False, "after_cancellation": False,
                                           "zeros_between_poles": interlacing(k, count)["zeros_between_poles"]}
    passive = bool(k <= PASSIVE_K_MAX)  # the sign of 1 - 2k, the odd residues (exact in binary)
    eq27 = residues_eq27(k, 6, np.arange(1, 7), arm)
    return PassivityResult(k, mp, passive, il["strict"], il["after_cancellation"], il["zeros_between_poles"], A0, A,
                           residues_numeric(k, count, arm), eq27, positive_real_test(k, arm), _reason(k, mp))
