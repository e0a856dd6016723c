"""Fixed Gauss-Legendre quadrature over the area fraction, vectorised across many solutions.

Every integral of the theory (mass, dissipation, centre of mass, profile) is an integral over the
area fraction s in [a, b] of a rational function of s whose only singularity is the pole of the
closure at s = 1.  For those closures we integrate in w = -ln(1 - s): the pole moves to w = +inf,
the integrand becomes a polynomial in exp(+-w) (an entire function), and a fixed rule of moderate
order converges to round-off for every admissible density (s up to close packing, 0.907).  For the
ideal closure (no pole; s may exceed 1 in the low-density theory) the map is linear.

Arrays of limits broadcast: nodes have shape limits.shape + (order,), so one call integrates a
whole parameter scan at once.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

#: Default order.  Convergence is verified in tests/unit/test_theory_quadrature.py: doubling the
#: order changes the results by less than 1e-13 relative over the whole admissible range.
DEFAULT_ORDER = 48


@lru_cache(maxsize=16)
def _gauss_legendre01(order: int) -> tuple[np.ndarray, np.ndarray]:
    t, w = np.polynomial.legendre.leggauss(order)
    return 0.5 * (t + 1.0), 0.5 * w


def nodes(a, b, *, log_map: bool, order: int = DEFAULT_ORDER) -> tuple[np.ndarray, np.ndarray]:
    """Nodes s and weights ds of a rule for integrals over s from a to b (arrays broadcast).

    Returns (s, ds) with shape broadcast(a, b).shape + (order,); sum(ds * f(s), -1) ~ int_a^b f.
    """
    t, wt = _gauss_legendre01(order)
    if type(b) is float and type(a) in (float, int) and a == 0 and log_map:
        # one solve's integrals over [0, nu0]: scalar fast path (exp(-w) = 1 - s)
        wb = -math.log1p(-b)
        s = -np.expm1(-wb * t)
        return s, (wb * wt) * (1.0 - s)
    a = np.asarray(a, dtype=float)[..., None]
    b = np.asarray(b, dtype=float)[..., None]
    if log_map:
        wa = -np.log1p(-a)
        wb = -np.log1p(-b)
        w = wa + (wb - wa) * t
        s = -np.expm1(-w)
        ds = (wb - wa) * wt * np.exp(-w)  # ds = (1 - s) dw
    else:
        s = a + (b - a) * t
        ds = (b - a) * wt * np.ones_like(s)
    return s, ds


def integrate(fun, a, b, *, log_map: bool, order: int = DEFAULT_ORDER) -> np.ndarray:
    """int_a^b fun(s) ds for broadcast arrays of limits (fun must be vectorised)."""
    s, ds = nodes(a, b, log_map=log_map, order=order)
    return (fun(s) * ds).sum(axis=-1)
