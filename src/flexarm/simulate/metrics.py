"""Performance metrics of a simulated response: rise time, 2% settling time, overshoot, peak torque, contact.

All are computed from the sampled signals (no interpolation beyond linear between
samples), so they are exact to the output step ``dt``.

* **rise time**: time from 10% to 90% of the change ``final - initial`` (first crossings);
  ``None`` when the change is negligible (a disturbance-rejection case).
* **2% settling time**: the last time the signal is outside ``final +- 2%`` of the
  reference amplitude (``|final - initial|``, or the largest deviation from ``final``
  when the change is negligible); ``None`` if it is still outside at the last sample.
* **overshoot**: largest excursion beyond ``final`` in the direction of the change,
  in percent of ``|final - initial|``.
* **contact**: the model assumes the tip never leaves the surface; ``lambda(t) < 0``
  means a real arm would lose contact (first time, minimum, time below zero).
"""

from __future__ import annotations

import numpy as np

__all__ = ["contact_check", "peak", "step_metrics"]


def _crossing(t, s, level, rising):
    """First time the signal reaches ``level`` (linear interpolation between samples)."""
    hit = np.nonzero(s >= level)[0] if rising else np.nonzero(s <= level)[0]
    if hit.size == 0:
        return None
    j = int(hit[0])
    if j == 0:
        return float(t[0])
    s0, s1 = s[j - 1], s[j]
    frac = 0.0 if s1 == s0 else (level - s0) / (s1 - s0)
    return float(t[j - 1] + frac * (t[j] - t[j - 1]))


def step_metrics(t, s, final: float, initial: float | None = None, band: float = 0.02) -> dict:
    """Rise time, settling time, overshoot and peak of a signal approaching ``final``."""
    t = np.asarray(t, dtype=float)
    s = np.asarray(s, dtype=float)
    initial = float(s[0]) if initial is None else float(initial)
    change = final - initial
    dev = np.abs(s - final)
    amp = abs(change)
    stepped = amp > 1e-9 * max(float(dev.max()), 1e-300) and amp > 0
    ref_amp = amp if stepped else float(dev.max())
    out = {"final": float(final), "initial": initial, "reference_amplitude": ref_amp}
    if stepped:
        rising = change > 0
        t10 = _crossing(t, s, initial + 0.1 * change, rising)
        t90 = _crossing(t, s, initial + 0.9 * change, rising)
        out["rise_time"] = None if t10 is None or t90 is None else t90 - t10
        over = (s - final) * np.sign(change)
        out["overshoot_percent"] = max(0.0, float(over.max()) / amp * 100.0)
    else:
        out["rise_time"] = None
        out["overshoot_percent"] = None
    outside = np.nonzero(dev > band * ref_amp)[0] if ref_amp > 0 else np.array([], dtype=int)
    if outside.size == 0:
        out["settling_time"] = float(t[0])
    elif outside[-1] == t.size - 1:
        out["settling_time"] = None
    else:
        out["settling_time"] = float(t[outside[-1] + 1])
    out["settling_band"] = band
    return out


def peak(t, s) -> dict:
    """Largest magnitude of a signal and when it occurs."""
    s = np.asarray(s, dtype=float)
    j = int(np.argmax(np.abs(s)))
    return {"value": float(s[j]), "abs": float(abs(s[j])), "time": float(np.asarray(t)[j])}


def contact_check(t, lam, tol: float = 1e-9) -> dict:
    """Whether the contact force goes negative (loss of contact on a real arm).

    Values above ``-tol * max|lambda|`` count as zero (rounding at a start from rest).
    """
    t = np.asarray(t, dtype=float)
    lam = np.asarray(lam, dtype=float)
    neg = lam < -tol * max(float(np.max(np.abs(lam))), 1e-300)
    j = int(np.argmin(lam))
    out = {"lost": bool(np.any(neg)), "min_lambda": float(lam[j]), "min_time": float(t[j]),
           "first_time": float(t[np.argmax(neg)]) if np.any(neg) else None}
    if t.size > 1:
        dt = np.diff(t)
        out["time_negative"] = float(np.sum(dt * (neg[:-1] | neg[1:]) * 1.0))
    else:
        out["time_negative"] = 0.0
    return out
