"""The density profile nu(z) as an explicit quadrature, and its inverse.

With p = (4/(pi sigma^2)) T0 f(nu), f = nu Z, the balance dp/dz = -rho g reads dz = -(T0/g) f'(nu)/nu dnu:
    z(nu) = (T0/g) int_nu^nu0 f'(s)/s ds = (T0/g) [ ln(nu0/nu) + R(nu) ],
    R(nu) = int_nu^nu0 (Z(s)-1)/s ds + Z(nu0) - Z(nu)       (regular: (Z-1)/s = 2 g0),
i.e. the ideal-gas part 1/s, which carries the logarithmic tail, is integrated analytically.
R decreases from R0 = R(0) to R(nu0) = 0, so high up nu -> nu0 e^{R0} e^{-g z/T0}: the exponential
tail of the paper with both of its constants known.  nu(z) solves u + R(nu0 e^{-u}) = g z / T0 for
u = ln(nu0/nu), bracketed in [g z/T0 - R0, g z/T0], by Newton's method (d/du = f'(nu) >= 1 here).
"""

from __future__ import annotations

import numpy as np

from . import quadrature
from .closures import Closure


def excess_integral(closure: Closure, nu, nu0, order: int = quadrature.DEFAULT_ORDER):
    """int_nu^nu0 (Z(s) - 1)/s ds (vectorised; 0 for the ideal gas)."""
    if closure.ideal_gas_eos:
        return np.zeros(np.broadcast(np.asarray(nu), np.asarray(nu0)).shape)
    return quadrature.integrate(lambda s: 2.0 * closure.g0(s), nu, nu0, log_map=True, order=order)


def tail_offset(closure: Closure, nu0, order: int = quadrature.DEFAULT_ORDER):
    """R0 = R(0): nu(z) -> nu0 exp(R0 - g z / T0) far above the floor."""
    return excess_integral(closure, 0.0, nu0, order) + closure.Z(nu0) - 1.0


def height(closure: Closure, nu, nu0, decay_length, order: int = quadrature.DEFAULT_ORDER):
    """z(nu) for 0 < nu <= nu0 (decay_length = T0/g); vectorised over nu."""
    nu = np.asarray(nu, dtype=float)
    R = excess_integral(closure, nu, nu0, order) + closure.Z(nu0) - closure.Z(nu)
    return decay_length * (np.log(nu0 / nu) + R)


def area_fraction(closure: Closure, z, nu0, decay_length, R0, *, order: int = quadrature.DEFAULT_ORDER,
                  tol: float = 1e-14, maxiter: int = 60):
    """nu(z), vectorised over z; 0 below the floor (z < 0)."""
    z = np.asarray(z, dtype=float)
    zeta = np.maximum(z, 0.0) / decay_length
    if closure.ideal_gas_eos:
        nu = nu0 * np.exp(-zeta)
        return np.where(z < 0, 0.0, nu)
    Z0 = closure.Z(nu0)
    lo = np.maximum(zeta - R0, 0.0)
    hi = zeta.copy()
    u = lo.copy()  # exact far up, where R ~ R0
    for _ in range(maxiter):
        nu = nu0 * np.exp(-u)
        F = u + excess_integral(closure, nu, nu0, order) + Z0 - closure.Z(nu) - zeta
        dF = closure.df(nu)
        lo = np.where(F < 0, u, lo)
        hi = np.where(F > 0, u, hi)
        u_new = u - F / dF
        bad = ~((u_new >= lo) & (u_new <= hi))
        u_new = np.where(bad, 0.5 * (lo + hi), u_new)
        done = np.abs(u_new - u) <= tol * np.maximum(1.0, u)
        u = u_new
        if done.all():
            break
    else:
        raise RuntimeError("profile inversion did not converge (report this as a bug)")
    return np.where(z < 0, 0.0, nu0 * np.exp(-u))
