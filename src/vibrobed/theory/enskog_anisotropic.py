"""Enskog's collisions between heights for two component temperatures: what each component gains.

enskog_nonlocal.py gives the collision rate, dissipation and force of disks whose velocities are
Maxwellian at one temperature T(z).  Here the velocities at each height are Gaussian with their own
component temperatures Tx(z), Ty(z) (y, here z, vertical), as in model `hydro-aniso`, and the
question is how much energy each component of a disk at z gains per unit time in its collisions
with partners at z + sigma sin(theta) (the same contact circle, partner density, midpoint contact
value chi_m and grid conventions as enskog_nonlocal.Pairs).

For a pair at contact direction k = (cos th, sin th) the relative normal velocity G = (v1 - v2).k
is Gaussian with variance s^2 = cos^2 th (Tx + Tx') + sin^2 th (Ty + Ty') (primes: the partner's
height).  Disk 1 changes by -(1+e)/2 G k, collides at rate sigma n' chi_m G Theta(G) per unit angle,
and E[v1x | G] = cos th Tx G / s^2, E[G^3 Theta(G)] = sqrt(2/pi) s^3.  So per unit area

    Px(z) = (1+e)/2 sqrt(2/pi) sigma n(z) int dth n' chi_m cos^2 th s [(1+e) s^2/4 - Tx(z)]
    Py(z) = the same with sin^2 th and Ty(z).

Each disk's gain is booked at its own height, so these include the energy handed between heights
(Enskog's collisional transfer of heat): for an isotropic T(z) in a uniform bed the transfer is
d/dz(kappa_c dT/dz) with kappa_c = (sqrt(pi)/4)(1+e) sigma^3 n^2 chi sqrt(T), the Maxwellian
(nu^2 chi) part of Enskog's conductivity in transport.py.  In a uniform bed Px, Py are the local
Gaussian production of hydro_aniso.GaussianProduction (without its Sonine factor), and for e = 1
the column's total gain is zero (tests).  The vertical force per disk is enskog_nonlocal.Pairs.force
with the pair temperature T_12 replaced by s^2/2 (the momentum each collision carries along k).

Used by analysis/exchange.py to check, on a simulated bed's own profile, the component balance that
model `hydro-aniso` rests on.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from .closures import get_closure
from .enskog_nonlocal import _DTH, _TH_HALF, _check_grid, _shifted, contact_value

# Every distribution here is even in cx, so the integrands depend on the angle through sin(theta) and
# cos(theta)^2 alone: the rows are enskog_nonlocal's distinct sines, each standing for theta and pi - theta.
_SIN, _COS2, _SIN2 = np.sin(_TH_HALF)[:, None], (np.cos(_TH_HALF) ** 2)[:, None], (np.sin(_TH_HALF) ** 2)[:, None]


class AnisotropicPairs:
    """Partners of every disk on the contact circle, for Gaussian velocities with Tx(z), Ty(z).

    z: uniform grid from the contact plane (no disk centre below z[0]); n: number density; e: the
    restitution coefficient of the pairs.  Built once per profile.
    """

    def __init__(self, z, n, Tx, Ty, sigma=1.0, closure="paper", e=1.0):
        z, dz, (n, Tx, Ty) = _check_grid(z, n, Tx, Ty)
        if not 0.0 <= e <= 1.0:
            raise ValueError(f"e: must be in [0, 1], got {e}")
        c = get_closure(closure)
        self.z, self.dz, self.n, self.Tx, self.Ty = z, dz, n, Tx, Ty
        self.sigma, self.e = float(sigma), float(e)
        self.transfers_momentum = not c.ideal_gas_eos  # closure `ideal`: no collisional pressure
        chi_z = contact_value(z, n, sigma, c)
        self.shift = shift = sigma * _SIN[:, 0]  # the partner's height above the disk, per row
        self.n2 = _shifted(n, shift, dz, outside=0.0)  # none below the floor or above the grid
        self.chi = _shifted(chi_z, 0.5 * shift, dz)
        self.Tx2, self.Ty2 = _shifted(Tx, shift, dz), _shifted(Ty, shift, dz)  # the partner's temperatures
        # the variance of the relative normal velocity at each angle
        self.s2 = np.maximum(_COS2 * (Tx[None, :] + self.Tx2) + _SIN2 * (Ty[None, :] + self.Ty2), 0.0)

    def production(self) -> tuple[np.ndarray, np.ndarray]:
        """(Px, Py): the collisional gain of n<cx^2>/2 and n<cz^2>/2 per unit area at each height
        (dissipation, exchange between the components and transfer between heights)."""
        e = self.e
        w = self.n2 * self.chi * np.sqrt(self.s2)
        gain = (1.0 + e) * self.s2 / 4.0
        pre = (1.0 + e) * math.sqrt(2.0 / math.pi) * self.sigma * self.n * _DTH  # (each row two angles)
        Px = pre * np.sum(w * _COS2 * (gain - self.Tx[None, :]), axis=0)
        Py = pre * np.sum(w * _SIN2 * (gain - self.Ty[None, :]), axis=0)
        return Px, Py

    def force(self) -> np.ndarray:
        """The mean vertical collisional force on a disk at z (upward positive; elastic momentum
        transfer, as the closures' equation of state; 0 for closure `ideal`)."""
        if not self.transfers_momentum:
            return np.zeros_like(self.z)
        return -self.sigma * _DTH * np.sum(_SIN * self.n2 * self.chi * self.s2, axis=0)  # (2 angles x s2/2)


def grad_coefficients(n, Tx, Ty, qx, qy):
    """(a, b) of Grad's heat-flux distribution f = f_G [1 + a He3(uz) + b (ux^2 - 1) uz] (u = c /
    sqrt(T) per component, He3(u) = u^3 - 3u) whose kinetic fluxes are qx = n<cx^2 cz>/2 and
    qy = n<cz^3>/2: a = qy / (3 n Ty^1.5), b = qx / (n Tx Ty^0.5); zero where there are no disks."""
    n, Tx, Ty, qx, qy = (np.asarray(v, dtype=float) for v in (n, Tx, Ty, qx, qy))
    ok = (n > 0.0) & (Tx > 0.0) & (Ty > 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(ok, qy / (3.0 * n * Ty**1.5), 0.0)
        b = np.where(ok, qx / (n * Tx * np.sqrt(Ty)), 0.0)
    return a, b


# The Grad production is E[G+ Delta (1 + f1)(1 + f2)] over two independent Gaussians (fi: Grad's factor
# of disk i minus 1).  In units of each component's sqrt(T) the four velocity components u are a
# standard Gaussian in 4D and G = s t with t = nhat.u, nhat = sqrt(D) w / s (D the four temperatures,
# w = (c, s, -c, -s)): so u = nhat t + r, r = Q xi, with t and xi independent standard Gaussians (1D, 3D)
# and Q an orthonormal basis of the space normal to nhat (a Householder reflection's, in closed form).
# Delta is a combination of G u1 and G^2, f1 and f2 are cubics in t and in xi, so:
# - in t the integrand is t+ times a polynomial of degree <= 8 (t^2 f1 f2): its coefficients are formed
#   exactly and integrated with the half-line moments M_k = E[t+ t^k] (t ~ N(0, 1)), k <= 8;
# - in xi it is a polynomial of degree <= 7 (r f1 f2): the 27-point rule below is exact to degree 7.
# No sampling: exact to rounding.
_M = np.array([2.0 ** ((k + 1) / 2.0) * math.gamma(k / 2.0 + 1.0) / (2.0 * math.sqrt(math.pi)) for k in range(9)])
# E[t+ t^k f1 f2] = sum_ij f1_i f2_j M_(i+j+k) and E[t+ t^k f] = sum_i f_i M_(i+k) for k = 1, 2 (i, j: powers of t)
_HANKEL = np.stack([_M[np.add.outer(np.arange(4), np.arange(4)) + k] for k in (1, 2)])  # (2, 4, 4)
_LINEAR = np.stack([_M[np.arange(4) + k] for k in (1, 2)])  # (2, 4)


def _gauss_3d_degree7():
    """A fully symmetric rule for the standard Gaussian in 3D exact to degree 7 (27 points, positive
    weights): the origin, (r1,0,0), (r2,r2,0), (r3,r3,r3) and their sign changes and permutations.  The
    odd moments vanish by symmetry; 1, x^2, x^4, x^2y^2, x^6, x^4y^2, x^2y^2z^2 fix the weights and radii,
    1/r2^2 a root of 21 b^2 - 12 b + 1, 1/r3^2 = 1 - 2/r2^2, 1/r1^2 = (1 - 1/r2^2)/5."""
    b = (6.0 - math.sqrt(15.0)) / 21.0
    c, a = 1.0 - 2.0 * b, (1.0 - b) / 5.0
    signs = lambda k: np.array(list(itertools.product((1.0, -1.0), repeat=k)))  # noqa: E731
    axis = np.concatenate([np.eye(3) * sg for sg in (1.0, -1.0)]) / math.sqrt(a)
    edge = np.concatenate([np.insert(signs(2), i, 0.0, axis=1) for i in range(3)]) / math.sqrt(b)
    corner = signs(3) / math.sqrt(c)
    x = np.concatenate([np.zeros((1, 3)), axis, edge, corner])
    w = np.concatenate([[1.0 - 30.0 * a**3 - 6.0 * b**3 - c**3], np.full(6, 5.0 * a**3),
                        np.full(12, b**3 / 2.0), np.full(8, c**3 / 8.0)])
    return x, w


_XI, _XI_W = _gauss_3d_degree7()
_BLOCK = 1024  # points per block of the numpy kernel (its temporaries, (4, block, 27), stay in cache)


def _grad_factor(x, z, p, q, a, b):
    """Grad's factor minus 1, a He3(uz) + b (ux^2 - 1) uz (u in units of each component's sqrt(T)),
    for ux = p t + x, uz = q t + z: its coefficients of t^0 .. t^3."""
    x2m1, z2 = x * x - 1.0, z * z
    return (z * (a * (z2 - 3.0) + b * x2m1),
            3.0 * a * q * (z2 - 1.0) + b * (2.0 * p * x * z + q * x2m1),
            (3.0 * a * q * q + b * p * p) * z + 2.0 * b * p * q * x,
            np.broadcast_to(q * (a * q * q + b * p * p), z.shape))


def grad_kernel(c, s, T1, T2, g1, g2, e, correction_only: bool = False, implementation: str = "c++"):
    """E[G+ d(cx^2/2)], E[G+ d(cz^2/2)] of disk 1 per collision with contact normal k = (c, s) (from
    1 to its partner 2), for independent Grad velocities: disk i Gaussian with (Tx, Tz) = Ti times
    1 + a He3(uz) + b (ux^2 - 1) uz with (a, b) = gi.  All arguments (c and s too) broadcast together.
    correction_only: the Grad minus the Gaussian value (computed as such, no cancellation).
    implementation: "c++" (vibrobed._engine.grad_kernel, cpp/src/theory_grad_kernel.cpp: ~10x faster)
    or "numpy" (_grad_kernel_flat_numpy, the reference): the same integrand, equal to rounding."""
    if implementation not in ("c++", "numpy"):
        raise ValueError(f"implementation: 'c++' or 'numpy', got {implementation!r}")
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (c, s, *T1, *T2, *g1, *g2)))
    shape = arrays[0].shape
    flat = [v.reshape(-1) for v in arrays]  # (views where they can be: the C++ kernel takes any stride)
    if implementation == "c++":
        from vibrobed import _engine

        kx, kz = _engine.grad_kernel(*flat, float(e), bool(correction_only))
        return kx.reshape(shape), kz.reshape(shape)
    kx, kz = np.empty(flat[0].size), np.empty(flat[0].size)
    for i in range(0, flat[0].size, _BLOCK):
        kx[i: i + _BLOCK], kz[i: i + _BLOCK] = _grad_kernel_flat_numpy(*(v[i: i + _BLOCK] for v in flat), e,
                                                                       correction_only)
    return kx.reshape(shape), kz.reshape(shape)


def _grad_kernel_flat_numpy(c, s, Tx1, Tz1, Tx2, Tz2, a1, b1, a2, b2, e, correction_only):
    """grad_kernel on 1D arrays (m,), in numpy: the reference of the C++ kernel (which forms the same
    integrand point by point, summing the rule's points xi and -xi as one: its even and odd parts)."""
    rT = np.sqrt(np.stack([Tx1, Tz1, Tx2, Tz2]))
    s2 = np.maximum(c * c * (Tx1 + Tx2) + s * s * (Tz1 + Tz2), 1e-300)
    sd = np.sqrt(s2)
    nhat = rT * np.stack([c, s, -c, -s]) / sd  # (4, m), unit
    # Householder: v = nhat + sign(n0) e0 maps e0 to -sign(n0) nhat; its columns 1-3, e_j - v v_j / (1 + |n0|),
    # are Q (|v|^2 = 2 (1 + |n0|) >= 2: no cancellation).  r = Q xi at the rule's points: (4, m, 27)
    v = nhat.copy()
    v[0] += np.where(nhat[0] >= 0.0, 1.0, -1.0)
    proj = (v[1:].T @ _XI.T) / (1.0 + np.abs(nhat[0]))[:, None]
    r = np.concatenate([np.zeros((1, 1, _XI.shape[0])), _XI.T[:, None, :]]) - v[:, :, None] * proj
    # Grad's factors minus 1 as cubics in t: (4 coefficients, m, 27)
    col = lambda x: x[:, None]  # noqa: E731
    f1 = np.stack(_grad_factor(r[0], r[1], col(nhat[0]), col(nhat[1]), col(a1), col(b1)))
    f2 = np.stack(_grad_factor(r[2], r[3], col(nhat[2]), col(nhat[3]), col(a2), col(b2)))
    # E_k = E_t[t+ t^k (1 + f1)(1 + f2)] (k = 1, 2) at each xi: E[t+ t^k f1 f2] + E[t+ t^k (f1 + f2)] + M_k;
    # the correction drops the M_k (the Gaussian's), so it is computed as such.  (einsum: numpy's matmul
    # is slow for these shapes.)
    E = (np.einsum("kin,in->kn", np.einsum("kij,jn->kin", _HANKEL, f2.reshape(4, -1)), f1.reshape(4, -1))
         + np.einsum("ki,in->kn", _LINEAR, (f1 + f2).reshape(4, -1)))
    if not correction_only:
        E += _M[1:3, None]
    E1, E2 = E.reshape(2, *r.shape[1:])
    # over xi: E[t+ t^2 phi], and E[t+ t u phi] = E[r E_1] + nhat E[t+ t^2 phi] for disk 1's two components
    S2 = E2 @ _XI_W
    Sx = (r[0] * E1) @ _XI_W + nhat[0] * S2
    Sz = (r[1] * E1) @ _XI_W + nhat[1] * S2
    h = 0.5 * (1.0 + e)  # disk 1's velocity changes by -h G k; G+ G^j = s^(j+1) t+ t^j
    return (s2 * (-h * c * rT[0] * Sx + 0.5 * h * h * sd * c * c * S2),
            s2 * (-h * s * rT[1] * Sz + 0.5 * h * h * sd * s * s * S2))


def grad_production(pairs: AnisotropicPairs, qx, qy, *, correction_only: bool = False,
                    implementation: str = "c++") -> tuple[np.ndarray, np.ndarray]:
    """(Px, Py) of `pairs` for Grad's heat-flux velocity distribution at each height instead of the
    Gaussian (qx, qy: the kinetic fluxes n<cx^2 cz>/2, n<cz^3>/2 on the pairs' grid; molecular chaos,
    both partners' factors and their product kept).  With qx = qy = 0 it is pairs.production().
    In a uniform bed the terms linear in the fluxes cancel between partners above and below (the
    exchange moves by their square only); across a gradient of density they do not.
    correction_only: Grad minus Gaussian (computed as such).  implementation: "c++" (the rows' weighted
    sums in C++, vibrobed._engine.grad_production_rows) or "numpy" (grad_kernel's numpy reference on the
    gathered points); the same sums in the same order."""
    a1, b1 = grad_coefficients(pairs.n, pairs.Tx, pairs.Ty, qx, qy)
    a2, b2 = _shifted(a1, pairs.shift, pairs.dz), _shifted(b1, pairs.shift, pairs.dz)  # the partner's
    # all the pairs' rows at once (each two angles: Grad's factors are even in cx too), where there are partners
    weight = pairs.n2 * pairs.chi * (pairs.n != 0.0)[None, :]
    if implementation == "c++":
        from vibrobed import _engine

        C = np.ascontiguousarray
        Px, Py = _engine.grad_production_rows(C(np.cos(_TH_HALF)), C(_SIN[:, 0]), C(pairs.Tx), C(pairs.Ty), C(a1), C(b1),
                                              C(pairs.Tx2), C(pairs.Ty2), C(a2), C(b2), C(weight), float(pairs.e),
                                              bool(correction_only))
    elif implementation == "numpy":
        on = np.flatnonzero(weight != 0.0)  # (flat indices, row by row: each column's sum runs down the rows)
        rows, cols = np.divmod(on, weight.shape[1])
        at = lambda x: x.reshape(-1)[on]  # noqa: E731  (a field on the rows' grid)
        kx, ky = grad_kernel(np.cos(_TH_HALF)[rows], _SIN[:, 0][rows], (pairs.Tx[cols], pairs.Ty[cols]),
                             (at(pairs.Tx2), at(pairs.Ty2)), (a1[cols], b1[cols]), (at(a2), at(b2)), pairs.e,
                             correction_only, implementation)
        w = at(weight)
        Px = np.bincount(cols, weights=w * kx, minlength=weight.shape[1])
        Py = np.bincount(cols, weights=w * ky, minlength=weight.shape[1])
    else:
        raise ValueError(f"implementation: 'c++' or 'numpy', got {implementation!r}")
    pre = 2.0 * pairs.sigma * pairs.n * _DTH
    return pre * Px, pre * Py
