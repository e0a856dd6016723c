"""Equation-of-state closures for hard disks: the contact value g0(nu) and Z(nu) = p / (rho T).

Each closure gives g0 (the Enskog factor that scales collision rates in S0 and D0) and the
compressibility factor Z, with analytic derivatives, so that the solver never differentiates
numerically.  The non-ideal closures use Z = 1 + 2 nu g0 (2D virial theorem).  `ideal` is the
low-density theory of Kumaran (1998): the ideal-gas law Z = 1 and g0 = 1 in the collision rates,
so that the dense machinery run with it reproduces the dilute closed form exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np

#: Area fraction of hexagonal (triangular) close packing of disks, pi / (2 sqrt 3).
NU_CLOSE_PACKING = math.pi / (2.0 * math.sqrt(3.0))
#: Upper end of the equilibrium hard-disk fluid (liquid-hexatic transition, nu ~ 0.70).
NU_FLUID_LIMIT = 0.70

PairFn = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


class ClosureState(NamedTuple):
    """Everything the solver needs at area fractions nu, from one evaluation."""

    g0: np.ndarray
    dg0: np.ndarray
    Z: np.ndarray
    dZ: np.ndarray
    f: np.ndarray  # nu Z
    df: np.ndarray  # Z + nu Z'


@dataclass(frozen=True)
class Closure:
    """A hard-disk closure: g0(nu), g0'(nu) and, for `ideal`, an overriding Z = 1."""

    name: str
    description: str
    _g0_dg0: PairFn  # nu -> (g0, dg0/dnu), fused so that powers of 1/(1-nu) are formed once
    ideal_gas_eos: bool = False  # True: Z = 1 (not 1 + 2 nu g0)

    # --- the contact value -------------------------------------------------------------------
    def g0(self, nu):
        return self._g0_dg0(np.asarray(nu, dtype=float))[0]

    def dg0(self, nu):
        return self._g0_dg0(np.asarray(nu, dtype=float))[1]

    def state(self, nu) -> ClosureState:
        """g0, g0', Z, Z', f = nu Z and f' at nu in one pass (the solver's hot path).

        A Python float in gives Python floats out (the scalar solve avoids numpy overhead).
        """
        if type(nu) is float:
            if self.ideal_gas_eos:
                return ClosureState(1.0, 0.0, 1.0, 0.0, nu, 1.0)
            g0, dg0 = self._g0_dg0(nu)
        else:
            nu = np.asarray(nu, dtype=float)
            g0, dg0 = self._g0_dg0(nu)
        if self.ideal_gas_eos:
            Z = np.ones_like(nu)
            dZ = np.zeros_like(nu)
            return ClosureState(g0, dg0, Z, dZ, nu, Z)
        Z = 1.0 + 2.0 * nu * g0
        dZ = 2.0 * g0 + 2.0 * nu * dg0
        return ClosureState(g0, dg0, Z, dZ, nu * Z, Z + nu * dZ)

    # --- equation of state p = rho T Z(nu) -----------------------------------------------------
    def Z(self, nu):
        nu = np.asarray(nu, dtype=float)
        if self.ideal_gas_eos:
            return np.ones_like(nu)
        return 1.0 + 2.0 * nu * self.g0(nu)

    def dZ(self, nu):
        nu = np.asarray(nu, dtype=float)
        if self.ideal_gas_eos:
            return np.zeros_like(nu)
        g0, dg0 = self._g0_dg0(nu)
        return 2.0 * g0 + 2.0 * nu * dg0

    def f(self, nu):
        """nu Z(nu): proportional to the pressure at fixed temperature."""
        nu = np.asarray(nu, dtype=float)
        return nu * self.Z(nu)

    def df(self, nu):
        """d(nu Z)/d nu = Z + nu Z'; the hydrostatic profile has dz = -(T/g) df / nu."""
        nu = np.asarray(nu, dtype=float)
        return self.Z(nu) + nu * self.dZ(nu)

    # --- admissible densities ------------------------------------------------------------------
    @property
    def has_pole_at_one(self) -> bool:
        return not self.ideal_gas_eos

    @property
    def nu_max(self) -> float:
        """Largest area fraction where nu Z(nu) still increases (a fluid profile exists below it)."""
        return _nu_max(self)

    @property
    def nu_limit(self) -> float:
        """Largest admissible wall area fraction: the maximum of nu Z or close packing, whichever
        is lower.  `ideal` has no limit (the low-density theory happily exceeds close packing)."""
        if self.ideal_gas_eos:
            return math.inf
        return min(self.nu_max, NU_CLOSE_PACKING)


_NU_MAX_CACHE: dict[str, float] = {}


def bisect_sign_change(fun, a: float, b: float) -> float:
    """Root of fun in [a, b] (fun(a) > 0 >= fun(b)) by bisection to the last bit (no scipy import)."""
    for _ in range(200):
        m = 0.5 * (a + b)
        if m <= a or m >= b:
            break
        if fun(m) > 0:
            a = m
        else:
            b = m
    return 0.5 * (a + b)


def _nu_max(c: Closure) -> float:
    if c.ideal_gas_eos:
        return math.inf
    if c.name not in _NU_MAX_CACHE:
        grid = np.linspace(1e-3, 1.0 - 1e-6, 20001)
        d = c.df(grid)
        neg = np.nonzero(d <= 0.0)[0]
        if neg.size == 0:
            _NU_MAX_CACHE[c.name] = 1.0  # monotone up to the pole at nu = 1
        else:
            i = neg[0]
            _NU_MAX_CACHE[c.name] = bisect_sign_change(lambda s: float(c.df(s)), grid[i - 1], grid[i])
    return _NU_MAX_CACHE[c.name]


# --- the closures -----------------------------------------------------------------------------
# Verlet-Levesque family: g0 = (16 - 7nu)/(16(1-nu)^2) - c nu^3/(1-nu)^4 with c = 1/64 (the paper's
# printed bracket nu^3/(4(1-nu)^2)), 1/128 (Verlet & Levesque), 0 (Henderson).  Derivative:
# (25 - 7nu)/(16(1-nu)^3) - c nu^2 (3 + nu)/(1-nu)^5.
def _vl_family(c: float) -> PairFn:
    def g0_dg0(nu):
        q = 1.0 / (1.0 - nu)
        q2 = q * q
        g0 = (16.0 - 7.0 * nu) * (q2 / 16.0)
        dg0 = (25.0 - 7.0 * nu) * (q2 * q / 16.0)
        if c:
            nu2q4 = nu * nu * q2 * q2
            g0 = g0 - c * nu * nu2q4
            dg0 = dg0 - c * (3.0 + nu) * nu2q4 * q
        return g0, dg0

    return g0_dg0


def _ideal(nu):
    return np.ones_like(nu), np.zeros_like(nu)


CLOSURES: dict[str, Closure] = {
    "paper": Closure(
        "paper",
        "as printed in the paper: g0 = [16 - 7nu - nu^3/(4(1-nu)^2)] / [16(1-nu)^2]",
        _vl_family(1.0 / 64.0),
    ),
    "verlet-levesque": Closure(
        "verlet-levesque",
        "Verlet & Levesque (1982): g0 = [16 - 7nu - nu^3/(8(1-nu)^2)] / [16(1-nu)^2]",
        _vl_family(1.0 / 128.0),
    ),
    "henderson": Closure(
        "henderson",
        "Henderson (1975): g0 = (1 - 7nu/16) / (1-nu)^2, Z = (1 + nu^2/8) / (1-nu)^2",
        _vl_family(0.0),
    ),
    "ideal": Closure(
        "ideal",
        "ideal gas (low-density theory): Z = 1, g0 = 1",
        _ideal,
        ideal_gas_eos=True,
    ),
}


def get_closure(name: str) -> Closure:
    """The closure called `name` (one of CLOSURES); a clear error otherwise."""
    if isinstance(name, Closure):
        return name
    try:
        return CLOSURES[name]
    except (KeyError, TypeError):
        raise ValueError(f"closure must be one of {sorted(CLOSURES)}, got {name!r}") from None
