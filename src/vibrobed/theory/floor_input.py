"""The floor's energy input for a kinetic incoming distribution: the kinetic floor condition (issue 10).

The paper's floor input S0 = 2 sqrt(2/pi) T^(1/2) <U^2> chi n is the leading order in U0/T^(1/2).
Here the input of the `symmetric-sawtooth` and the `sine` floor is computed to all orders in
tau = U0/T^(1/2), in the theory's limit of a small displacement amplitude A << T/g, and a vectorised
one-disk Monte Carlo of the exact floor kinematics (gravity, finite A, repeated contacts) checks it.

Assumptions (and why):
  * The disks coming down onto the floor are a Maxwellian half-flux at the floor temperature T,
    number density n, enhanced by the contact value chi = g0(nu0) as in the dense model: the flux
    of disks with downward speed in [v, v+dv] per unit width is chi n v f(v) dv,
    f(v) = exp(-v^2/2T)/sqrt(2 pi T).  (The input depends only on the vertical velocity: the floor
    is frictionless.)  "Incoming" means crossing the top of the floor's band, z = A, downwards.
  * A disk is followed from there until it crosses z = A upwards (then the floor can no longer reach
    it) with no pair collision in between: the time it spends in the band is of order A/U0, while
    the mean free time at the floor is of order (mean free path)/T^(1/2), many diameters.  When it
    falls back it is part of the incoming flux again (whatever its history), so the outgoing disks
    need not be Maxwellian, only the incoming ones are.
  * e_w = 1 (an elastic floor: the engine's default and the paper's), floor infinitely heavy.
  * A -> 0 at fixed U0: the floor period (4A/U0, 2 pi A/U0) is short against every flight time, so
    gravity does not act during the contacts and the result depends on v/U0 and the phase only.
    (The Monte Carlo keeps gravity and the finite A; at A g/U0^2 = 0.01 it agrees with the limit.)

Derivation.  Let G(x) U0^2 be the mean energy a disk arriving at speed v = x U0 gains, averaged over
the (uniform) floor phase at its arrival.  Then S = chi n int_0^inf v f(v) G(v/U0) U0^2 dv.
  * For x > max|W|/U0 = 1 every point of the floor's path in the (t, z) plane is some arriving
    disk's first contact (the disk's line is steeper than the floor), with a density proportional to
    the relative speed v + W; one contact gains 2 W^2 + 2 W v, so the mean over the first contact is
    <(v + W)(2 W^2 + 2 W v)>/v = 4 <W^2> exactly (<W> = <W^3> = 0).  If moreover x >= 3, the disk
    leaves at v + 2W >= U0, faster than the floor can follow: no second contact, G = 4 <W^2>/U0^2.
    So G(x) = 4k (k = <U^2>/U0^2: 1 sawtooth, 1/2 sine) for x >= 3, and all the finite-tau physics
    is in 0 <= x < 3 (the disks slower than the floor, and those that a falling floor sends up
    slower than the rising floor: repeated contacts within one period).
  * Symmetric sawtooth, closed form (W = +-U0; a disk hit by the falling floor at speed
    1 < x < 3 leaves at x - 2 and is caught by the rising floor, unless it gets out of the band
    first, which happens for x > 2 with the probability 1 - (3 - x)/(x - 1)):
        G = 2 + 2x                  (0 <= x < 1: only the rising floor can reach it)
        G = (8x - x^2 - 3)/x        (1 <= x < 2)
        G = 4 + (3 - x)^2/x         (2 <= x < 3)
        G = 4                       (x >= 3).
  * Sine: G(x) on 0 <= x < 3 from the exact A -> 0 kinematics (line against sine, every contact
    found, the phase averaged on a fine midpoint grid), tabulated once at Gauss-Legendre nodes.
So, exactly in this limit,
    S / S0 = 1 + tau^2 J(tau) / (4k),   J(tau) = int_0^3 x (G(x) - 4k) exp(-x^2 tau^2 / 2) dx.
First correction.  As tau -> 0, S/S0 = 1 + c1 tau^2 + O(tau^4) with c1 = J(0)/(4k) =
<W^4>/(6 <W^2> U0^2): 1/6 for the symmetric sawtooth (J(0) = 2/3 from the closed form) and 1/8 for
the sine (<cos^4>/(6 <cos^2>)).  It equals the first correction of the Maxwellian-flux formula (a full
Maxwellian at the floor, each disk hit at most once with the rate (v + W)_+, see
`maxwellian_flux_factor`), because a uniform phase-space density is invariant under the floor's
measure-preserving map (Liouville): the two differ only where f differs from f(0), at O(tau^4).  At
O(tau^4) the repeated contacts make the exact input smaller: at tau = 0.5, +2.1 % (sawtooth) instead of
the Maxwellian flux's +4.1 %; beyond tau = 0.874 (sawtooth) or 1.579 (sine) it falls below S0.

The asymmetric sawtooth needs none of this: every contact meets the floor rising at +U0 and the
floor carries the weight on average, so S = N g U0 exactly (the dense model's `rising-floor` source).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import params as P

#: Waveforms with a kinetic input here (the asymmetric sawtooth has the exact S = N g U0).
WAVEFORMS = ("symmetric-sawtooth", "sine")
#: Above this arrival speed (units of U0) one contact always sends the disk out faster than the floor.
X_SINGLE = 3.0
#: Gauss-Legendre nodes per unit interval of x in [0, 3] (G has kinks at x = 1, 2, 3).
NODES_PER_INTERVAL = 24
#: Phases per arrival speed of the sine's tabulation (midpoint rule over one period).
SINE_TABLE_PHASES = 4096

SQRT2PI = math.sqrt(2.0 * math.pi)


def _waveform(waveform: str) -> str:
    if waveform == "asymmetric-sawtooth":
        raise P.TheoryInputError(
            "waveform 'asymmetric-sawtooth' has the exact input S = N g U0 (every contact meets the rising floor);"
            f" the kinetic input here is for {list(WAVEFORMS)}")
    return P.choice("waveform", waveform, WAVEFORMS)


def mean_square_factor(waveform: str) -> float:
    """k = <U^2>/U0^2 of the waveform (1 sawtooth, 1/2 sine)."""
    return P.DRIVES[_waveform(waveform)]


def first_order_coefficient(waveform: str) -> float:
    """c1 in S/S0 = 1 + c1 (U0^2/T) + O((U0^2/T)^2): <W^4>/(6 <W^2> U0^2)."""
    return {"symmetric-sawtooth": 1.0 / 6.0, "sine": 1.0 / 8.0}[_waveform(waveform)]


# --- the mean gain per arriving disk, A -> 0 ------------------------------------------------------
def gain_symmetric_sawtooth(x):
    """G(x): mean energy gain / U0^2 of a disk arriving at speed x U0 on a symmetric sawtooth (A -> 0)."""
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.select(
            [x < 1.0, x < 2.0, x < 3.0],
            [2.0 + 2.0 * x, (8.0 * x - x * x - 3.0) / x, 4.0 + (3.0 - x) ** 2 / x],
            default=4.0,
        )
    return float(out) if out.ndim == 0 else out


def gain(waveform: str, x, *, phases: int = SINE_TABLE_PHASES):
    """G(x) of either waveform (vectorised); the sine's by the exact A -> 0 kinematics over `phases` phases."""
    waveform = _waveform(waveform)
    if waveform == "symmetric-sawtooth":
        return gain_symmetric_sawtooth(x)
    x = np.atleast_1d(np.asarray(x, dtype=float))
    out = np.full(x.shape, 4.0 * P.DRIVES["sine"])
    low = x < X_SINGLE
    if low.any():
        out[low] = _phase_averaged_gain("sine", x[low], phases)
    return float(out[0]) if out.size == 1 else out


def _phase_averaged_gain(waveform: str, x: np.ndarray, phases: int) -> np.ndarray:
    """Midpoint-rule phase average of the exact gain at arrival speeds x (U0 = A = 1, no gravity)."""
    period = _period(waveform, 1.0, 1.0)
    t0 = (np.arange(phases) + 0.5) / phases * period
    v = np.repeat(x, phases)
    t = np.tile(t0, x.size)
    dE, _ = follow(waveform, 1.0, 1.0, 0.0, t, v)
    return dE.reshape(x.size, phases).mean(axis=1)


@lru_cache(maxsize=4)
def _table(waveform: str, order: int = NODES_PER_INTERVAL) -> tuple[np.ndarray, np.ndarray]:
    """(x nodes, weights * x * (G(x) - 4k)) of the rule for J(tau) on [0, 3]."""
    t, w = np.polynomial.legendre.leggauss(order)
    x = np.concatenate([k + 0.5 * (t + 1.0) for k in range(3)])
    wx = np.concatenate([0.5 * w] * 3) * x
    k = P.DRIVES[waveform]
    if waveform == "symmetric-sawtooth":
        G = gain_symmetric_sawtooth(x)
    else:
        G = _phase_averaged_gain(waveform, x, SINE_TABLE_PHASES)
    return x, wx * (G - 4.0 * k)


def correction_integral(waveform: str, tau):
    """J(tau) = int_0^3 x (G(x) - 4k) exp(-x^2 tau^2/2) dx (vectorised over tau)."""
    x, c = _table(_waveform(waveform))
    tau = np.asarray(tau, dtype=float)
    out = np.exp(-0.5 * np.multiply.outer(tau * tau, x * x)) @ c
    return float(out) if out.ndim == 0 else out


def kinetic_factor(waveform: str, tau):
    """S/S0 for the Maxwellian half-flux at the floor, to all orders in tau = U0/T^(1/2) (A -> 0)."""
    waveform = _waveform(waveform)
    tau = np.asarray(tau, dtype=float)
    out = 1.0 + tau * tau * correction_integral(waveform, tau) / (4.0 * P.DRIVES[waveform])
    return float(out) if np.ndim(out) == 0 else out


def maxwellian_flux_factor(waveform: str, tau, *, order: int = 256):
    """S/S0 of the Maxwellian-flux formula: a full Maxwellian at the floor, every disk with u < W hit
    once at the rate (W - u), gain 2 W (W - u); phase-averaged (for comparison: it overestimates)."""
    from scipy.special import erf

    waveform = _waveform(waveform)
    k = P.DRIVES[waveform]
    tau = np.atleast_1d(np.asarray(tau, dtype=float))[:, None]
    ph = (np.arange(order) + 0.5) / order  # phase of one period
    if waveform == "symmetric-sawtooth":
        w = np.where(ph < 0.5, 1.0, -1.0)
    else:
        w = np.cos(2.0 * math.pi * ph)
    # T = 1, W = w tau:  int_{-W}^inf (y + W)^2 phi(y) dy = (1 + W^2) Phi(W) + W phi(W)
    W = w * tau
    Phi = 0.5 * (1.0 + erf(W / math.sqrt(2.0)))
    phi = np.exp(-0.5 * W * W) / SQRT2PI
    S = (2.0 * W * ((1.0 + W * W) * Phi + W * phi)).mean(axis=1)
    S0 = 4.0 * k * tau[:, 0] ** 2 / SQRT2PI
    out = S / S0
    return float(out[0]) if out.size == 1 else out


def leading_input(T, n, chi, U2):
    """The paper's S0 = 2 sqrt(2/pi) T^(1/2) <U^2> chi n."""
    return 2.0 * math.sqrt(2.0 / math.pi) * np.sqrt(T) * U2 * chi * n


def floor_input(T, n, chi, U0, waveform: str):
    """Energy input per unit width of the floor for the Maxwellian half-flux (T, n, chi) (A -> 0)."""
    k = mean_square_factor(waveform)
    return leading_input(T, n, chi, k * U0 * U0) * kinetic_factor(waveform, U0 / np.sqrt(T))


# --- the exact kinematics: one disk against the moving floor -------------------------------------
#: the floors `follow` takes: WAVEFORMS and the asymmetric sawtooth (whose input is exact, N g U0, but
#: whose kinematics a one-disk model of the floor layer still needs)
FOLLOWED = WAVEFORMS + ("asymmetric-sawtooth",)


def _period(waveform: str, U0: float, A: float) -> float:
    """One period of the floor's motion: the engine's (follow mirrors its kinematics)."""
    from vibrobed import _engine

    return _engine.FloorMotion(waveform, U0, A).period()


def _exit_time(z, u, g, A):
    """Time until the disk (height z < A, velocity u) crosses z = A upwards; inf if it does not."""
    d = A - z
    disc = u * u - 2.0 * g * d
    ok = (u > 0) & (disc >= 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = 2.0 * d / (u + np.sqrt(np.where(ok, disc, 0.0)))
    return np.where(ok, s, np.inf)


def follow(waveform: str, U0: float, A: float, g: float, t0, v, *, max_steps: int = 200_000):
    """Follow disks that cross z = A downwards at times t0 with speeds v until they cross z = A upwards.

    Exact kinematics of the engine's floor (docs/floor.md phase: y_w(0) = 0 rising), gravity g, an
    elastic floor, every contact found (sawtooths: the exact root on each linear piece, the pieces
    2A/U0 long between the kinks at A/U0 + k 2A/U0, rising from -A, the symmetric one's every other
    piece falling from A; sine: conservative advancement with the curvature bound -g - A omega^2, which
    never steps over a contact).  waveform: one of FOLLOWED.
    Returns (energy gained per disk, contacts per disk).
    """
    waveform = P.choice("waveform", waveform, FOLLOWED)
    t = np.array(t0, dtype=float).ravel().copy()
    u = -np.array(v, dtype=float).ravel().copy()
    z = np.full(t.shape, float(A))
    E0 = 0.5 * u * u + g * z
    contacts = np.zeros(t.shape, dtype=np.int64)
    active = np.arange(t.size)
    half = 2.0 * A / U0
    seg = np.floor((t + A / U0) / half).astype(np.int64)  # sawtooth piece index
    omega = U0 / A
    K = g + A * omega * omega  # |lower bound| of the gap's curvature (sine)
    tol = 1e-13 * (A + U0 * U0 / max(K, 1e-300))
    for _ in range(max_steps):
        if active.size == 0:
            break
        ta, za, ua = t[active], z[active], u[active]
        out = (za >= A) & (ua > 0)
        if waveform != "sine":
            k = seg[active]
            rising = ((k % 2) == 0) | (waveform == "asymmetric-sawtooth")
            W = np.where(rising, U0, -U0)
            ts = k * half - A / U0
            yw = np.where(rising, -A, A) + W * (ta - ts)
            c = np.maximum(za - yw, 0.0)
            b = ua - W
            disc = np.sqrt(b * b + 2.0 * g * c)
            with np.errstate(divide="ignore", invalid="ignore"):
                s_hit = np.where(b < 0, 2.0 * c / (disc - b), (b + disc) / g if g > 0 else np.inf)
            s_end = ts + half - ta
            s_out = _exit_time(za, ua, g, A)
            leave = out | ((s_out <= s_hit) & (s_out <= s_end))
            hit = ~leave & (s_hit < s_end)
            s = np.where(hit, s_hit, s_end)
            seg[active] = np.where(hit | leave, k, k + 1)
        else:
            ph = omega * ta
            yw = A * np.sin(ph)
            W = U0 * np.cos(ph)
            G0 = za - yw
            G1 = ua - W
            hit = (G0 <= tol) & (G1 < 0) & ~out
            C = np.where((G0 <= tol) & ~hit, np.maximum(G0, 0.0) + tol, np.maximum(G0, 0.0))
            root = np.sqrt(G1 * G1 + 2.0 * K * C)
            # no contact before t + s (the positive root of C + G1 s - K s^2/2, cancellation-free)
            with np.errstate(divide="ignore", invalid="ignore"):
                s = np.where(G1 < 0, 2.0 * C / (root - G1), (G1 + root) / K)
            s_out = _exit_time(za, ua, g, A)
            leave = out | (~hit & (s_out <= s))
            s = np.where(hit, 0.0, s)
        move = ~leave
        sm = s[move]
        idx = active[move]
        z[idx] = za[move] + ua[move] * sm - 0.5 * g * sm * sm
        u[idx] = ua[move] - g * sm
        t[idx] = ta[move] + sm
        hit_idx = active[hit]
        if hit_idx.size:
            if waveform != "sine":
                Wh = W[hit]
                z[hit_idx] = np.where(rising[hit], -A, A) + Wh * (t[hit_idx] - ts[hit])
            else:
                ph = omega * t[hit_idx]
                Wh = U0 * np.cos(ph)
                z[hit_idx] = A * np.sin(ph)
            u[hit_idx] = 2.0 * Wh - u[hit_idx]
            contacts[hit_idx] += 1
        active = active[~leave]
    else:
        raise RuntimeError(f"floor kinematics: {active.size} disks still at the floor after {max_steps} steps")
    return 0.5 * u * u + g * z - E0, contacts


@dataclass(frozen=True)
class MonteCarloInput:
    """One-disk Monte Carlo of the floor input.  gain: mean energy gain per incoming disk (with its
    standard error); ratio = gain / (4 <U^2>) = S/S0; contacts: mean floor contacts per incoming disk."""

    waveform: str
    U0: float
    T: float
    amplitude: float
    g: float
    gain: float
    gain_err: float
    ratio: float
    ratio_err: float
    contacts: float
    disks: int

    @property
    def tau(self) -> float:
        return self.U0 / math.sqrt(self.T)


def floor_input_monte_carlo(waveform: str, U0: float, T: float, *, amplitude: float = 1e-3, g: float = 1.0,
                            speeds: int = 4096, phases: int = 32, seed: int = 0) -> MonteCarloInput:
    """Mean energy gain per disk of the incoming Maxwellian half-flux at T, by the exact floor kinematics.

    `speeds` arrival speeds v from the flux-weighted half-Maxwellian (v f(v): v = sqrt(-2 T ln(1-r))),
    each at `phases` floor phases stratified over one period (one uniform phase per stratum): the
    phase-averaged gain of each speed is one independent sample, so the error is the standard error
    of those.  Followed with gravity g and the finite amplitude, repeated contacts included, until the
    disk crosses z = amplitude upwards.  Same seed, same result.
    """
    waveform = _waveform(waveform)
    U0 = float(P.positive("U0", U0, "floor velocity amplitude"))
    T = float(P.positive("T", T, "floor temperature"))
    A = float(P.positive("amplitude", amplitude, "floor displacement amplitude"))
    if not (math.isfinite(g) and g >= 0):
        raise P.TheoryInputError(f"g (gravity) must be finite and >= 0, got {g!r}")
    if int(speeds) < 2 or int(phases) < 1:
        raise P.TheoryInputError(f"speeds must be >= 2 and phases >= 1, got {speeds!r}, {phases!r}")
    speeds, phases = int(speeds), int(phases)
    rng = np.random.default_rng(seed)
    v = np.sqrt(-2.0 * T * np.log1p(-rng.random(speeds)))
    period = _period(waveform, U0, A)
    t0 = (np.arange(phases)[None, :] + rng.random((speeds, phases))) / phases * period
    dE, n_contacts = follow(waveform, U0, A, g, t0.ravel(), np.repeat(v, phases))
    per_speed = dE.reshape(speeds, phases).mean(axis=1)
    mean = float(per_speed.mean())
    err = float(per_speed.std(ddof=1) / math.sqrt(speeds))
    norm = 4.0 * P.DRIVES[waveform] * U0 * U0
    return MonteCarloInput(waveform=waveform, U0=U0, T=T, amplitude=A, g=float(g), gain=mean, gain_err=err,
                           ratio=mean / norm, ratio_err=err / norm, contacts=float(n_contacts.mean()),
                           disks=speeds * phases)


# --- the two-stream floor: incoming and outgoing disks at the floor --------------------------------
# A floor that feeds energy sends the disks back faster than they came: at the floor the gas is two
# streams, the incoming half-flux at T_in and the floor's image of it.  The weight is carried by the
# contacts, exactly: N g = J (<w> + <w'>) per unit width (J approaches per unit time, w, w' the speeds
# before and after one approach, repeated contacts included).  For a half-Maxwellian flux at T_in the
# flux-weighted means are, in units of T_in^(1/2), <w> = <1/w> = sqrt(pi/2); the
# outgoing stream's <w'>, <1/w'> come from the exact A -> 0 floor kinematics (follow, g = 0), tabulated
# over tau = U0/T_in^(1/2).  The stream densities J <1/w> + J <1/w'> give the contact density n_c, and
# n_c Ty_floor = N g fixes what a hydrodynamic floor temperature Ty_floor (the mixture) means for T_in.

#: tau = U0/T_in^(1/2) of the tabulation (the outgoing stream's moments; beyond it they continue as
#: powers of tau, which only trial states of a solver and beds at eps >~ 2 reach).
TWO_STREAM_TAU_MAX = 3.0
TWO_STREAM_NODES = 61
TWO_STREAM_PHASES = 256  # arrival phases of the slow disks (followed contact by contact)
HALF_FLUX_MEAN = math.sqrt(math.pi / 2.0)  # <w> = <1/w> of a half-Maxwellian flux at T = 1


def _speed_nodes(tau: float):
    """Gauss-Legendre nodes and flux weights w exp(-w^2/2) dw for the arrival speed w (T_in = 1):
    NODES_PER_INTERVAL per interval between the kinks w = tau, 2 tau, 3 tau, then [3 tau, 3 tau + 14]."""
    x, wt = np.polynomial.legendre.leggauss(NODES_PER_INTERVAL)
    edges = [0.0, tau, 2.0 * tau, 3.0 * tau] if tau > 0 else [0.0]
    nodes, weights = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        nodes.append(lo + (hi - lo) * (x + 1.0) / 2.0)
        weights.append(wt * (hi - lo) / 2.0)
    x2, wt2 = np.polynomial.legendre.leggauss(8 * NODES_PER_INTERVAL)
    lo, hi = edges[-1], edges[-1] + 14.0
    nodes.append(lo + (hi - lo) * (x2 + 1.0) / 2.0)
    weights.append(wt2 * (hi - lo) / 2.0)
    w = np.concatenate(nodes)
    return w, np.concatenate(weights) * w * np.exp(-0.5 * w * w)


def outgoing_moments(waveform: str, tau, *, phases: int = TWO_STREAM_PHASES):
    """(<w'>, <1/w'>) of the outgoing stream, flux-weighted, in units of T_in^(1/2), for the incoming
    half-Maxwellian at T_in = 1 and floor velocity amplitude tau (A -> 0).  Speeds w >= 3 tau meet the
    floor once, with the probability density of the floor velocity W proportional to w + W (module
    docstring): w' = w + 2W averaged in closed form over W; slower ones are followed contact by
    contact (follow, g = 0) over `phases` arrival phases.  Deterministic (Gauss-Legendre in w between
    the kinks of the sawtooth's kinematics, midpoint rule in the phase)."""
    waveform = _waveform(waveform)
    tau = float(tau)
    w, dF = _speed_nodes(tau)
    dF = dF / dF.sum()  # (the exact total flux is 1)
    if tau == 0.0:
        return float(dF @ w), float(dF @ (1.0 / w))
    out, inv = np.empty_like(w), np.empty_like(w)
    fast = w >= X_SINGLE * tau
    wf = w[fast][:, None]
    if waveform == "symmetric-sawtooth":
        W = np.array([tau, -tau])[None, :]
        p = (wf + W) / (2.0 * wf)  # rising / falling floor
    else:
        ph = (np.arange(2 * phases) + 0.5) / (2 * phases) * 2.0 * math.pi
        W = tau * np.cos(ph)[None, :]
        p = (wf + W) / (wf * W.shape[1])
    out[fast] = np.sum(p * (wf + 2.0 * W), axis=1)
    inv[fast] = np.sum(p / (wf + 2.0 * W), axis=1)
    slow = ~fast
    A = 1.0  # with g = 0 the kinematics scale with A: any amplitude is the A -> 0 limit
    period = _period(waveform, tau, A)
    t0 = np.tile((np.arange(phases) + 0.5) / phases * period, int(slow.sum()))
    ws = np.repeat(w[slow], phases)
    dE, _ = follow(waveform, tau, A, 0.0, t0, ws)
    w_out = np.sqrt(ws * ws + 2.0 * dE).reshape(-1, phases)
    out[slow] = w_out.mean(axis=1)
    inv[slow] = (1.0 / w_out).mean(axis=1)
    return float(dF @ out), float(dF @ inv)


class _Extended:
    """A spline of ln(ratio) on [0, tau_max], continued beyond it linearly in ln(tau) (value and slope
    at tau_max): the ratio as a power of tau there."""

    def __init__(self, spline, tau_max):
        self.spline, self.tau_max = spline, tau_max
        self.end, self.power = float(spline(tau_max)), float(spline(tau_max, 1)) * tau_max

    def __call__(self, tau):
        tau = float(tau)
        if tau <= self.tau_max:
            return float(self.spline(tau))
        return self.end + self.power * math.log(tau / self.tau_max)


@lru_cache(maxsize=None)
def _two_stream_table(waveform: str):
    """ln(<w'>/<w>) and ln(<1/w'>/<1/w>) over tau (cubic splines, 0 at tau = 0; powers of tau beyond
    the table)."""
    from scipy.interpolate import CubicSpline

    tau = np.linspace(0.0, TWO_STREAM_TAU_MAX, TWO_STREAM_NODES)
    a0, b0 = outgoing_moments(waveform, 0.0)
    m = np.array([outgoing_moments(waveform, t) for t in tau])
    return (_Extended(CubicSpline(tau, np.log(m[:, 0] / a0)), TWO_STREAM_TAU_MAX),
            _Extended(CubicSpline(tau, np.log(m[:, 1] / b0)), TWO_STREAM_TAU_MAX))


def outgoing_ratios(waveform: str, tau) -> tuple[float, float]:
    """(<w'>/<w>, <1/w'>/<1/w>): the outgoing stream's flux-weighted mean speed and mean inverse speed
    over the incoming half-Maxwellian's (sqrt(pi/2) T_in^(+-1/2) each), at tau = U0/T_in^(1/2)."""
    la, lb = _two_stream_table(_waveform(waveform))
    return math.exp(la(tau)), math.exp(lb(tau))


def mixture_ratio(waveform: str, tau) -> float:
    """Ty_floor / T_in: the mixture's temperature (momentum flux over contact density) over the
    incoming stream's, (<w> + <w'>) / (<1/w> + <1/w'>) in units of T_in."""
    ra, rb = outgoing_ratios(waveform, tau)
    return (1.0 + ra) / (1.0 + rb)


def incoming_temperature(waveform: str, U0: float, Ty_floor: float) -> float:
    """T_in of the incoming half-Maxwellian whose two-stream mixture at the floor has Ty_floor."""
    from scipy.optimize import brentq

    if not (math.isfinite(Ty_floor) and Ty_floor > 0.0):
        raise ValueError(f"Ty_floor: must be a finite temperature > 0, got {Ty_floor!r}")
    u_m = U0 / math.sqrt(Ty_floor)
    f = lambda u: u - u_m * math.sqrt(mixture_ratio(waveform, u))  # noqa: E731  (T_in = U0^2/u^2)
    if u_m == 0.0 or f(u_m) >= 0.0:  # (the mixture of a floor at rest: no second stream)
        return Ty_floor
    hi = 2.0 * u_m
    while f(hi) <= 0.0:  # the ratio grows slower than tau^2: u - u_m ratio^(1/2) turns positive
        hi *= 2.0
        if hi > 1e6 * max(u_m, 1.0):
            # a floor state far beyond any bed (a solver's trial step): a finite, monotone answer
            return Ty_floor / mixture_ratio(waveform, u_m)
    u = brentq(f, u_m, hi, xtol=1e-14, rtol=1e-14)
    return (U0 / u) ** 2


def two_stream_input(waveform: str, U0: float, Ty_floor: float, N: float, g: float) -> float:
    """Energy input per unit width of the two-stream floor: S = J 4 k U0^2 K(tau_in),
    J = N g / (T_in^(1/2) (<w> + <w'>)), tau_in = U0/T_in^(1/2), T_in from Ty_floor (incoming_temperature).
    As U0/Ty^(1/2) -> 0 it is 4 k U0^2 N g / (2 pi Ty)^(1/2): the paper's S0 with the contact
    theorem's density N g / Ty in place of g0 rho0."""
    waveform = _waveform(waveform)
    T_in = incoming_temperature(waveform, U0, Ty_floor)
    tau = U0 / math.sqrt(T_in)
    J = N * g / (math.sqrt(T_in) * HALF_FLUX_MEAN * (1.0 + outgoing_ratios(waveform, tau)[0]))
    return J * 4.0 * P.DRIVES[waveform] * U0 * U0 * kinetic_factor(waveform, tau)
