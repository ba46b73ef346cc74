r"""The product engine: the paper's N-pair truncated products (Eqs. 17, 25, A1-A5).

The paper simulates with the N-pair product of Eq. (25),
``G_yu,N = (1/l) prod_{n<=N} (1 + s^2/omega_an^2)/(1 + s^2/n^4 pi^4)``, and the
analogous products for the other outputs (:meth:`flexarm.ExactTF.product`). Each
is realised here in partial fractions with the **same** poles as the modal model,

.. math:: G_N(\hat s) = G(0) + \sum_{n \le N} A^{N}_n \frac{\hat s^2}{\hat s^2 + p_n},
          \quad A^N_n = -G(0) \Big(1 - \frac{p_n}{z_n}\Big)
          \prod_{m \ne n} \frac{1 - p_n/z_m}{1 - p_n/p_m},

(``p_n = n^4 pi^4``, ``z_n`` the zeros as in :meth:`~flexarm.ExactTF.zero_z`; Eq. (27)
is this formula for y), the products taken as sums of complex logarithms, never by
expanding polynomials. As N grows ``A^N_n`` tends to the exact Mittag-Leffler
residue, so the product and modal engines differ only by how the truncation is
made. The closed loop and its exact propagation are shared with the modal engine
(:mod:`~flexarm.simulate.engine`); the product model has no tail correction and no
deflection v(x, t) (the paper gives no product form for it).
"""

from __future__ import annotations

import numpy as np

from ..model.arm import Arm
from ..model.transfer import transfer_function
from .openloop import OUTPUT_KEYS, OpenLoopModel

__all__ = ["product_plant", "product_residues"]


def product_residues(dc: float, z, N: int):
    """Residues ``A^N_n`` and the value at infinity ``G(0) prod p_n/z_n`` of an N-pair product.

    ``z`` are the N zero values (``1 + s^2/z_n``; complex allowed), poles ``p_n = n^4 pi^4``.
    """
    z = np.asarray(z, dtype=complex)
    n = np.arange(1, N + 1, dtype=float)
    p = (n * np.pi) ** 4
    # log(1 - p_n/z_m) for all n, m and log((m^4 - n^4)/m^4) for m != n
    Lz = np.log(1.0 - p[:, None] / z[None, :])
    n4 = n**4
    ratio = (n4[None, :] - n4[:, None]) / n4[None, :]  # 1 - p_n/p_m  (row n, column m)
    np.fill_diagonal(ratio, 1.0)
    Lp = np.log(ratio.astype(complex))
    logA = np.log(complex(-dc)) + Lz.sum(axis=1) - Lp.sum(axis=1)
    A = np.exp(logA)
    ginf = dc * np.exp(np.sum(np.log(p / z)))
    if np.max(np.abs(A.imag)) > 1e-9 * max(np.max(np.abs(A)), 1e-300):
        raise ValueError("product residues are not real (complex zeros without their conjugates)")
    return A.real, float(np.real(ginf))


def product_plant(arm: Arm, k: float, N: int) -> OpenLoopModel:
    """The N-pair product open loop of every output (the paper's model)."""
    mode = np.arange(1, N + 1)
    dc, res, feed = {}, {}, {}
    for key in OUTPUT_KEYS:
        tf = transfer_function(key, k=k if key == "y" else None, arm=arm)
        dc[key] = float(tf.dcgain())
        res[key], feed[key] = product_residues(dc[key], tf.zero_z(N), N)
    tail = dict.fromkeys(OUTPUT_KEYS, 0.0)
    return OpenLoopModel(arm=arm, k=float(k), mode=mode, dc=dc, residues=res, feedthrough=feed, tail=tail,
                         engine="product")
