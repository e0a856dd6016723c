"""The wall area fraction nu0: the one scalar root of the theory.

The hydrostatic balance dp/dz = -rho g with p(inf) = 0 gives p(0) = N g exactly, i.e.
    nu0 Z(nu0) = pi sigma^2 N g / (4 T0),                               (1)
so T0 is an explicit function of nu0.  Substituting (1) into S0 = D0 leaves one equation in nu0:

collisional dissipation, S0 = D0:
    Phi(nu0) = g0(nu0) nu0 f(nu0)^2 / I_D(nu0) = pi^2 sigma^3 N^2 g (1-e^2) / (8 sqrt2 <U^2>),
    with f = nu Z and I_D(nu0) = int_0^nu0 g0(s) s f'(s) ds   (the dissipation integral over nu);
viscous drag, S0 = 2 mu N T0:
    Psi(nu0) = g0(nu0) nu0 sqrt(f(nu0)) = pi mu N sigma^2 sqrt(pi sigma^2 N g / 4) / (4 sqrt(2/pi) <U^2>);
rising floor (asymmetric sawtooth: every contact sees the floor rising at +U0, so the source is the
weight times U0, S = N g U0), collisional dissipation, N g U0 = D0:
    Chi(nu0) = f(nu0)^(5/2) / I_D(nu0) = pi (1-e^2) sigma^2 N^(3/2) g^(1/2) / (2 U0);
rising floor with drag, N g U0 = 2 mu N T0: T0 = g U0 / (2 mu) is explicit and (1) alone fixes nu0:
    f(nu0) = pi mu N sigma^2 / (2 U0)                                   (mechanism `pressure`).

All left sides depend on the closure only and increase monotonically from 0 (Phi ~ 2 nu0,
Psi ~ nu0^1.5, Chi ~ 2 nu0^0.5, f ~ nu0 in the dilute limit) up to the closure's limiting density;
a right side beyond that value means the bed is too cold/heavy for the closure.  The root is found by a vectorised
Newton iteration in ln nu0 with analytic derivatives, started from a cached table of the left side
and safeguarded by the table's bracket (bisection if a step leaves it).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from . import quadrature
from .closures import Closure, bisect_sign_change, get_closure

COLLISIONAL = "collisional"  # paper source S0, collisional dissipation D0
DRAG = "drag"  # paper source S0, drag 2 mu N T0
RISING_FLOOR = "rising-floor"  # source N g U0, collisional dissipation D0
PRESSURE = "pressure"  # source N g U0, drag: T0 explicit, nu0 from the wall pressure (1) alone

#: Balances containing the factor f' = d(nu Z)/dnu: they peak exactly where nu Z does (a fold at nu_max).
FOLDS_AT_NU_MAX = frozenset({RISING_FLOOR, PRESSURE})

#: Exponent of the balance in the dilute limit (balance ~ nu0^slope), for extrapolating the table.
DILUTE_SLOPE = {COLLISIONAL: 1.0, DRAG: 1.5, RISING_FLOOR: 0.5, PRESSURE: 1.0}


def mechanism(drag: bool, source: str) -> str:
    """The balance for a dissipation (drag or pair collisions) and a source ("paper" or "rising-floor")."""
    if source == "rising-floor":
        return PRESSURE if drag else RISING_FLOOR
    return DRAG if drag else COLLISIONAL


def bed_integrals(closure: Closure, nu0, order: int = quadrature.DEFAULT_ORDER):
    """(I_D, I_h, I_R) over s in [0, nu0] from one set of nodes (vectorised over nu0):

    I_D = int g0 s f' ds   so that int_0^inf g0 rho^2 dz = (4/(pi sigma^2))^2 (T0/g) I_D;
    I_h = int Z f' ds      so that h = (T0/g) I_h / f(nu0): from int z rho dz = (1/g) int p dz
                           (integration by parts with the hydrostatic balance), no log tail;
    I_R = int (Z-1)/s ds   the regular part of the profile integral (2 g0 for virial closures).
    """
    s, ds = quadrature.nodes(0.0, nu0, log_map=closure.has_pole_at_one, order=order)
    st = closure.state(s)
    ID = (st.g0 * s * st.df * ds).sum(axis=-1)
    Ih = (st.Z * st.df * ds).sum(axis=-1)
    IR = np.zeros_like(ID) if closure.ideal_gas_eos else (2.0 * st.g0 * ds).sum(axis=-1)
    return ID, Ih, IR


def dissipation_integral(closure: Closure, nu0, order: int = quadrature.DEFAULT_ORDER):
    """I_D(nu0) = int_0^nu0 g0(s) s f'(s) ds."""
    s, ds = quadrature.nodes(0.0, nu0, log_map=closure.has_pole_at_one, order=order)
    st = closure.state(s)
    return (st.g0 * s * st.df * ds).sum(axis=-1)


def log_balance(closure: Closure, mechanism: str, nu, order: int = quadrature.DEFAULT_ORDER):
    """(ln Phi or ln Psi, its derivative with respect to ln nu) at area fractions nu (vectorised;
    Python floats for a float nu, through math rather than numpy: the fast scalar path of solve)."""
    if type(nu) is float:
        return _log_balance(closure, mechanism, nu, order, math.log, math.sqrt, float)
    return _log_balance(closure, mechanism, np.asarray(nu, dtype=float), order, np.log, np.sqrt, _same)


def _same(x):
    return x


def _log_balance(closure: Closure, mechanism: str, nu, order: int, log, sqrt, as_value):
    st = closure.state(nu)
    if mechanism == COLLISIONAL:
        ID = as_value(dissipation_integral(closure, nu, order))
        val = log(st.g0 * nu * st.f * st.f / ID)
        dval = nu * (st.dg0 / st.g0 + 2.0 * st.df / st.f - st.g0 * nu * st.df / ID) + 1.0
    elif mechanism == DRAG:
        val = log(st.g0 * nu * sqrt(st.f))
        dval = nu * (st.dg0 / st.g0 + 0.5 * st.df / st.f) + 1.0
    elif mechanism == RISING_FLOOR:
        ID = as_value(dissipation_integral(closure, nu, order))
        val = 2.5 * log(st.f) - log(ID)
        dval = nu * st.df * (2.5 / st.f - st.g0 * nu / ID)
    elif mechanism == PRESSURE:
        val = log(st.f)
        dval = nu * st.df / st.f
    else:  # pragma: no cover - internal
        raise ValueError(mechanism)
    return val, dval


def balance_rhs(mechanism: str, N, g, sigma, U2, e=None, mu=None, U0=None):
    """The right-hand side K (Phi, Psi, Chi or f = K), vectorised.  The paper's source enters
    through U2 = <U^2>, the rising floor's through U0."""
    if mechanism == COLLISIONAL:
        return math.pi**2 * sigma**3 * N**2 * g * (1.0 - e**2) / (8.0 * math.sqrt(2.0) * U2)
    if mechanism == RISING_FLOOR:
        return math.pi * (1.0 - e**2) * sigma**2 * N**1.5 * np.sqrt(g) / (2.0 * U0)
    if mechanism == PRESSURE:
        return math.pi * mu * N * sigma**2 / (2.0 * U0)
    return math.pi * mu * N * sigma**2 * np.sqrt(math.pi * sigma**2 * N * g / 4.0) / (4.0 * math.sqrt(2.0 / math.pi) * U2)


@lru_cache(maxsize=32)
def limit(closure_name: str, mechanism: str) -> tuple[float, str]:
    """(nu_lim, reason): the largest wall area fraction on the physical branch of the balance.

    The balance must increase with nu0 (colder bed = denser wall); it stops at the first of: the
    maximum of nu Z (no monotone profile beyond it), the maximum of the balance itself (beyond it
    a second, unphysical branch where stronger driving gives a colder bed), or close packing.
    """
    c = get_closure(closure_name)
    if not math.isfinite(c.nu_limit):
        return math.inf, "unbounded"
    top = c.nu_limit
    reason = "nu Z(nu) peaks" if c.nu_max <= top else "close packing"
    grid = np.linspace(0.05, top, 4001)[:-1]
    d = log_balance(c, mechanism, grid)[1]
    neg = np.flatnonzero(d <= 0)
    if neg.size:
        j = neg[0]
        top = bisect_sign_change(lambda s: float(log_balance(c, mechanism, s)[1]), grid[j - 1], grid[j])
        reason = "balance peaks"
    return float(top), reason


@lru_cache(maxsize=32)
def _table(closure_name: str, mechanism: str):
    """The balance tabulated up to its limit (monotone; checked), for starting the Newton iteration.

    Returns y = ln nu, v = ln balance, dv = dv/dy, the limit nu_top, v_top, and, when the limit is a
    fold (the balance peaks, or it contains f' and nu Z peaks), the fold variable S = sqrt(v_top - v) with dy/dS: y is smooth in S
    through the fold, where it has a square-root singularity in v.
    """
    c = get_closure(closure_name)
    top, reason = limit(closure_name, mechanism)
    if not math.isfinite(top):
        top = 1e3
    nu = np.concatenate([np.geomspace(1e-9, 0.05, 120, endpoint=False), np.linspace(0.05, top, 600)])
    val, dval = log_balance(c, mechanism, nu)
    if not (np.diff(val) > 0).all():
        raise RuntimeError(f"balance of closure {closure_name!r} ({mechanism}) is not monotone; solver assumption broken")
    y = np.log(nu)
    fold = None
    if reason == "balance peaks" or (reason == "nu Z(nu) peaks" and mechanism in FOLDS_AT_NU_MAX):
        v_top = float(val[-1])
        S = np.sqrt(np.maximum(v_top - val, 0.0))
        S[-1] = 0.0
        curv = (dval[-1] - dval[-2]) / (y[-1] - y[-2])  # v'' at the fold (< 0)
        dydS = np.empty_like(S)
        dydS[:-1] = -2.0 * S[:-1] / dval[:-1]
        dydS[-1] = -1.0 / math.sqrt(-0.5 * curv)
        fold = (S[::-1].copy(), y[::-1].copy(), dydS[::-1].copy())
    return y, val, dval, top, float(val[-1]), fold


def limit_value(closure: Closure, mechanism: str) -> float:
    """ln of the balance at the limiting wall density (inf for `ideal`)."""
    if not math.isfinite(closure.nu_limit):
        return math.inf
    return _table(closure.name, mechanism)[4]


def _hermite(x, xs, ys, ms):
    """Cubic Hermite interpolation of increasing xs (clipped to the table)."""
    i = np.clip(np.searchsorted(xs, x), 1, xs.size - 1)
    x0, x1 = xs[i - 1], xs[i]
    h = x1 - x0
    t = (x - x0) / h
    t2, t3 = t * t, t * t * t
    return ((2 * t3 - 3 * t2 + 1) * ys[i - 1] + (t3 - 2 * t2 + t) * h * ms[i - 1]
            + (-2 * t3 + 3 * t2) * ys[i] + (t3 - t2) * h * ms[i]), ys[i - 1], ys[i]


def wall_area_fraction(closure: Closure, mechanism: str, K, *, order: int = quadrature.DEFAULT_ORDER,
                       tol: float = 1e-8, maxiter: int = 60) -> np.ndarray:
    """nu0 solving balance(nu0) = K (vectorised over K).  Entries with no admissible root are NaN.

    Newton's method in y = ln nu0 on the residual v(y) - ln K, or, for closures whose balance
    peaks (a fold), on sqrt(v_top - ln K) - sqrt(v_top - v(y)), which stays linear through the
    fold; started from cubic Hermite interpolation of the table (error ~1e-9) and kept inside the
    table's bracket (bisection if a step leaves it).  Iteration stops after the first step smaller
    than tol: quadratic convergence puts the error of that last, applied step near tol^2.
    """
    if np.ndim(K) == 0:
        return _wall_area_fraction_scalar(closure, mechanism, float(K), order, tol, maxiter)
    lnK = np.log(np.asarray(K, dtype=float))
    lnnu, val, dval, top, val_top, fold = _table(closure.name, mechanism)
    slope0 = DILUTE_SLOPE[mechanism]
    bounded = math.isfinite(closure.nu_limit)
    feasible = lnK <= val_top if bounded else np.ones(lnK.shape, bool)

    if fold is not None:
        s_target = np.sqrt(np.maximum(val_top - lnK, 0.0))
        y, hi, lo = _hermite(s_target, *fold)  # S decreases with y
    else:
        y, lo, hi = _hermite(lnK, val, lnnu, 1.0 / dval)
    y = np.clip(y, lo, hi)
    below = lnK < val[0]
    if below.any():
        y_dilute = lnnu[0] + (lnK - val[0]) / slope0
        y = np.where(below, y_dilute, y)
        lo = np.where(below, y_dilute - 1.0, lo)
        hi = np.where(below, lnnu[0], hi)
    above = lnK >= val[-1]
    if above.any() and not bounded:  # the unbounded ideal closure: Phi = 2 nu, Psi = nu^1.5, Chi = 2 nu^0.5, f = nu exactly
        y_id = lnnu[-1] + (lnK - val[-1]) / slope0
        y = np.where(above, y_id, y)
        lo = np.where(above, lnnu[-1], lo)
        hi = np.where(above, y_id + 1.0, hi)
    if not feasible.all():
        y = np.where(feasible, y, math.log(0.5 * min(top, 1.0)))  # dummy, finite values for the infeasible
        lo = np.where(feasible, lo, y - 1.0)
        hi = np.where(feasible, hi, y + 1.0)

    converged = ~feasible
    for _ in range(maxiter):
        v, dv = log_balance(closure, mechanism, np.exp(y), order)
        if fold is None:
            F, dF = v - lnK, dv
        else:
            gap = val_top - v
            root = np.sqrt(np.maximum(gap, 0.0))
            F = s_target - root
            with np.errstate(divide="ignore", invalid="ignore"):
                dF = np.where(gap > 0, dv / (2.0 * root), np.nan)
        lo = np.where(F < 0, y, lo)
        hi = np.where(F > 0, y, hi)
        step = F / dF
        y_new = y - step
        bad = ~((y_new >= lo) & (y_new <= hi))  # also catches NaN steps
        if bad.any():
            y_new = np.where(bad, 0.5 * (lo + hi), y_new)
        # a converged entry is frozen: round-off noise in F must not push it around the bracket
        now = ((np.abs(step) <= tol) & ~bad) | (hi - lo <= 1e-15 * np.abs(y))
        y = np.where(converged, y, y_new)
        converged = converged | now
        if converged.all():
            break
    else:
        raise RuntimeError("wall-density iteration did not converge (report this as a bug)")
    return np.where(feasible, np.exp(y), np.nan)


def _wall_area_fraction_scalar(closure: Closure, mechanism: str, K: float, order: int, tol: float,
                               maxiter: int) -> float:
    """The same iteration as wall_area_fraction for one state, in Python floats (no array overhead)."""
    lnK = math.log(K)
    lnnu, val, dval, top, val_top, fold = _table(closure.name, mechanism)
    bounded = math.isfinite(closure.nu_limit)
    if bounded and lnK > val_top:
        return math.nan
    slope0 = DILUTE_SLOPE[mechanism]
    if lnK < val[0]:
        y = float(lnnu[0] + (lnK - val[0]) / slope0)
        lo, hi = y - 1.0, float(lnnu[0])
    elif lnK >= val[-1] and not bounded:
        y = float(lnnu[-1] + (lnK - val[-1]) / slope0)
        lo, hi = float(lnnu[-1]), y + 1.0
    elif fold is not None:
        y, hi, lo = (float(a) for a in _hermite(math.sqrt(max(val_top - lnK, 0.0)), *fold))
    else:
        y, lo, hi = (float(a) for a in _hermite(lnK, val, lnnu, 1.0 / dval))
    y = min(max(y, lo), hi)
    s_target = math.sqrt(max(val_top - lnK, 0.0)) if fold is not None else 0.0
    for _ in range(maxiter):
        v, dv = log_balance(closure, mechanism, math.exp(y), order)
        if fold is None:
            F, dF = v - lnK, dv
        else:
            gap = val_top - v
            if gap <= 0.0:  # at or past the fold: step back
                F, dF = s_target, math.nan
            else:
                root = math.sqrt(gap)
                F, dF = s_target - root, dv / (2.0 * root)
        if F < 0:
            lo = y
        elif F > 0:
            hi = y
        step = F / dF if dF == dF and dF != 0.0 else math.nan
        y_new = y - step
        if not (lo <= y_new <= hi):  # also catches NaN
            y_new = 0.5 * (lo + hi)
            converged = hi - lo <= 1e-15 * abs(y)
        else:
            converged = abs(step) <= tol
        y = y_new
        if converged:
            return math.exp(y)
    raise RuntimeError("wall-density iteration did not converge (report this as a bug)")
