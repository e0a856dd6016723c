"""Enskog's collisions between disks at different heights: the nonlocal collision terms of a bed.

A local theory evaluates collisions at one height: a disk at z meets partners at the same density,
rate 2 sigma n chi(nu) sqrt(pi T).  In Enskog's theory the partner's centre is at z + sigma sin(theta),
a diameter away: near the floor half of the partners would be below the contact plane (there are
none), and where the density changes within a diameter (the dense bottom layers) the local rate is
wrong.  Our simulations of the dense beds show it: the pair collision rate of Fig. 2 is 0.87 of the
local Enskog value computed from the bed's own measured n(z), T(z), and 0.98 of the nonlocal one
(docs/validation.md, "Collisions between heights").

Everything here works on a uniform grid z_i = z_0 + i dz (z: height above the contact plane, no disk
centre below z = 0, so n = 0 there), with the number density n(z) and temperature T(z):

    omega(z)  = sigma int_0^{2pi} dth n(z + sigma sin th) chi_m sqrt(T_12/pi)      collisions per disk
    W(z)      = (1/2pi) int dth n(z + sigma sin th) chi_m T_12^(3/2)               dissipation weight
    F(z)      = -sigma int dth sin th n(z + sigma sin th) chi_m T_12               collisional force per disk
    P_c(z)    = int_z^inf n F dz'                                                  collisional pressure

with T_12 the pair's mean temperature and chi_m = g0 of the density at the pair's midpoint, the
centre density averaged over a disk of diameter sigma (a smoothed density keeps chi finite at the
sharp contact peak; for a uniform bed every form is the local one exactly).  The hydrostatic balance
d(n T_kin)/dz = -n g + n F (Born-Green-Yvon with Enskog's contact closure, elastic momentum transfer
as the closures' p = n T (1 + 2 nu g0)) gives the layered density profile, and P_c(0) = 0 makes the
contact theorem n(0) T_kin(0) = N g exact.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from .closures import get_closure

#: Angles of the contact circle (midpoint rule): enough for 1e-4 in the uniform limit.
N_THETA = 128
_TH = (np.arange(N_THETA) + 0.5) * 2.0 * math.pi / N_THETA
_SIN = np.sin(_TH)
_DTH = 2.0 * math.pi / N_THETA
#: Every integrand depends on the angle through sin(theta) alone, and the midpoint angles come in pairs
#: theta, pi - theta of one sine: the sums run over these N_THETA/2 sines, each counted twice.
_TH_HALF = np.concatenate([_TH[: N_THETA // 4], _TH[N_THETA // 2: 3 * N_THETA // 4]])
_SIN_HALF = np.sin(_TH_HALF)
#: The smoothed density for chi is capped below the closure's limit (a contact peak may pass it).
CHI_NU_CAP = 0.75


def _check_grid(z, *arrays):
    z = np.asarray(z, dtype=float)
    if z.ndim != 1 or z.size < 3:
        raise ValueError("z must be a 1-D grid of at least 3 points")
    dz = np.diff(z)
    if np.any(dz <= 0) or np.ptp(dz) > 1e-9 * dz.mean():
        raise ValueError("z must be uniform and increasing")
    out = [np.asarray(a, dtype=float) for a in arrays]
    for a in out:
        if a.shape != z.shape:
            raise ValueError("profiles must have the shape of z")
    return z, float(dz.mean()), out


def contact_value(z, n, sigma=1.0, closure="paper") -> np.ndarray:
    """chi at each height: the closure's g0 at the centre density smoothed over a disk (as an area
    fraction, capped at CHI_NU_CAP); 1 for closure `ideal` (collisions at the dilute rate)."""
    c = get_closure(closure)
    if c.ideal_gas_eos:
        return np.ones_like(np.asarray(z, dtype=float))
    return c.g0(np.clip(smoothed_density(z, n, sigma) * math.pi * sigma**2 / 4.0, 0.0, CHI_NU_CAP))


def smoothed_density(z, n, sigma=1.0):
    """The centre density averaged over a disk of diameter sigma (chord-length weights)."""
    z, dz, (n,) = _check_grid(z, n)
    k = int(round(0.5 * sigma / dz))
    if k < 1:
        return n.copy()
    s = np.arange(-k, k + 1) * dz
    w = np.sqrt(np.maximum(0.25 * sigma * sigma - s * s, 0.0))
    w /= w.sum()
    padded = np.concatenate([np.zeros(k), n, np.full(k, n[-1] if n[-1] > 0 else 0.0)])
    return np.convolve(padded, w, mode="valid")


def _shifted(v, shifts, dz, outside=None):
    """v(z_i + s) for each shift s (rows) on the uniform grid, linear interpolation (np.interp's values):
    beyond the grid the end values, or `outside` if given."""
    pos = np.asarray(shifts) / dz
    k = int(np.ceil(np.max(np.abs(pos)))) + 1
    M = v.size
    if outside is None:
        padded = np.concatenate([np.full(k, v[0]), v, np.full(k, v[-1])])
    else:
        padded = np.concatenate([np.full(k, float(outside)), v, np.full(k, float(outside))])
    out = np.empty((pos.size, M))
    for row, p in enumerate(pos):
        j = math.floor(p)
        w = p - j
        out[row] = (1.0 - w) * padded[k + j: k + j + M] + w * padded[k + j + 1: k + j + 1 + M]
        if outside is not None:  # strictly beyond the ends (np.interp's left/right)
            if p < 0:
                out[row, : min(M, math.ceil(-p))] = outside
            elif p > 0:
                out[row, M - min(M, math.ceil(p)):] = outside
    return out


class Pairs:
    """Partner densities, contact values and pair temperatures of a profile at every angle.

    Built once per profile; the collision integrals below are sums over its rows (the N_THETA/2
    distinct sines of the contact circle's angles, each standing for two angles).
    """

    def __init__(self, z, n, T, sigma=1.0, closure="paper"):
        z, dz, (n, T) = _check_grid(z, n, T)
        self.z, self.dz, self.n, self.sigma = z, dz, n, float(sigma)
        c = get_closure(closure)
        # `ideal` is the ideal-gas law Z = 1: collisions at the dilute rate (chi = 1) but no
        # collisional momentum transfer, so no force and no collisional pressure
        self.transfers_momentum = not c.ideal_gas_eos
        chi_z = contact_value(z, n, sigma, c)
        self.chi_local = c.g0(np.clip(n * math.pi * sigma**2 / 4.0, 0.0, CHI_NU_CAP)) if not c.ideal_gas_eos \
            else np.ones_like(z)
        shift = self.sigma * _SIN_HALF
        # no disk centre below the contact plane; above the grid the profile has ended
        self.n2 = _shifted(n, shift, dz, outside=0.0)
        self.chi = _shifted(chi_z, 0.5 * shift, dz)
        self._set_temperature(T)

    def _set_temperature(self, T):
        self.T = T
        self.T12 = 0.5 * (T[None, :] + _shifted(T, self.sigma * _SIN_HALF, self.dz))
        np.maximum(self.T12, 0.0, out=self.T12)

    def at_temperature(self, T) -> "Pairs":
        """The same pairs (partner densities, contact values) with the temperature profile T."""
        T = np.asarray(T, dtype=float)
        if T.shape != self.z.shape:
            raise ValueError("profiles must have the shape of z")
        other = copy.copy(self)
        other._set_temperature(T)
        return other

    def _circle_sum(self, integrand):
        """The midpoint rule over the contact circle, int dth (.), from the rows of distinct sines."""
        return 2.0 * _DTH * np.sum(integrand, axis=0)

    def collision_frequency(self):
        """omega(z): collisions per unit time of a disk at z (nonlocal Enskog)."""
        return self.sigma * self._circle_sum(self.n2 * self.chi * np.sqrt(self.T12 / math.pi))

    def dissipation_weight(self):
        """W(z) = <n(z') chi_m T_12^(3/2)> over the contact circle (local value: n chi T^(3/2))."""
        return self._circle_sum(self.n2 * self.chi * self.T12**1.5) / (2.0 * math.pi)

    def dissipation_ratio(self):
        """R(z) = W(z) / (n chi T^(3/2)): nonlocal over local dissipation of a disk at z (1 where
        there is no disk)."""
        local = self.n * self.chi_local * np.maximum(self.T, 0.0) ** 1.5
        return np.where(local > 0, self.dissipation_weight() / np.where(local > 0, local, 1.0), 1.0)

    def force(self):
        """F(z): the mean collisional force on a disk at z, upward positive (0 for closure `ideal`)."""
        if not self.transfers_momentum:
            return np.zeros_like(self.z)
        return -self.sigma * self._circle_sum(_SIN_HALF[:, None] * self.n2 * self.chi * self.T12)

    def pressure(self, top: int | None = None, at_top: float = 0.0):
        """P_c(z) = at_top + int_z^{z_top} n F dz' (trapezoid) on z[:top + 1]: the collisional part of
        p_zz.  By default z_top is the grid's end, above which there is nothing (at_top = 0); a profile
        cut inside the bed gives its pressure at the cut (e.g. the local value, where the bed is
        dilute) and its grid a margin above the cut, so that the pairs across it are counted."""
        f = self.n * self.force()
        if top is not None:
            f = f[: top + 1]
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * self.dz)])
        return at_top + (cum[-1] - cum)


def collision_rates(z, n, T, sigma=1.0, closure="paper") -> tuple[float, float]:
    """(nonlocal, local) Enskog pair collisions per unit time and unit width of a profile."""
    pr = Pairs(z, n, T, sigma, closure)
    nonlocal_rate = 0.5 * np.sum(pr.n * pr.collision_frequency()) * pr.dz
    local_rate = 0.5 * np.sum(pr.n * 2.0 * sigma * pr.n * pr.chi_local * np.sqrt(math.pi * np.maximum(pr.T, 0)))
    return float(nonlocal_rate), float(local_rate * pr.dz)


def dissipation_ratio(z, n, T, sigma=1.0, closure="paper") -> np.ndarray:
    """R(z) = nonlocal / local collisional dissipation of a disk at z (1 in a uniform bed).

    The local dissipation per unit area is zeta n T with zeta proportional to chi n T^(1/2); the
    nonlocal one replaces n chi T^(3/2) by the contact-circle average W(z).
    """
    return Pairs(z, n, T, sigma, closure).dissipation_ratio()


def hydrostatic_density(z, T, N, g, sigma=1.0, closure="paper", T_kin=None, tol=1e-9, max_iter=2000):
    """n(z) of the nonlocal hydrostatic balance d(n T_kin)/dz = -n g + n F[n] with int n dz = N.

    T(z) sets the collisions (pair temperature), T_kin(z) the kinetic pressure (default T; pass
    Ty for an anisotropic bed).  z[0] is the contact plane (the floor): int n dz = N by the
    trapezoid rule from there.  Solved by a damped fixed point in ln n started from the barometric
    profile; raises ValueError if it does not converge (too dense for the iteration).
    """
    z, dz, (T, T_kin) = _check_grid(z, T, T if T_kin is None else T_kin)

    def mass(p):  # z[0] is the contact plane: the profile starts there, so the trapezoid rule
        return float(np.sum(p) - 0.5 * (p[0] + p[-1])) * dz

    n = np.exp(-g * (z - z[0]) / max(float(np.mean(T)), 1e-300))
    n *= N / mass(n)
    alpha = 0.1
    for _ in range(max_iter):
        F = Pairs(z, n, T, sigma, closure).force()
        phi = (g - F) / T_kin
        lnp = -np.concatenate([[0.0], np.cumsum(0.5 * (phi[1:] + phi[:-1]) * dz)])
        new = np.exp(lnp - lnp.max()) / T_kin
        new *= N / mass(new)
        err = float(np.max(np.abs(new - n)) / np.max(n))
        n = np.exp((1.0 - alpha) * np.log(np.maximum(n, 1e-300)) + alpha * np.log(np.maximum(new, 1e-300)))
        if err < tol:
            return new
    raise ValueError(f"the nonlocal hydrostatic balance did not converge in {max_iter} iterations (last change {err:.2g})")
