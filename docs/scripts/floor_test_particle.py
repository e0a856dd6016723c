"""The floor layer as a test-particle problem: docs/validation.md, section 7 ("Where the incoming
stream is made").

    python docs/scripts/floor_test_particle.py [--beds "central sym U0=0.92" ...] [--duration 300] [--seed 4]

Can a linear kinetic model of the floor layer reproduce the measured incoming stream?  One test disk
at a time (many at once, vectorised) flies ballistically under gravity and collides with a background
of partners that are Gaussian at their own height's measured Tx(z), Ty(z), with Enskog's geometry:
for the contact direction k = (cos th, sin th) from the test disk (centre height z) to the partner,
the rate density over th and the partner velocity c2 is

    sigma n(z + sigma sin th) chi_m(z + sigma sin th / 2) ((c - c2).k)+ f_G(c2; Tx, Ty at z + sigma sin th),

no partner below the contact plane (n = 0 for z < 0), chi_m the closure's contact value (`paper`) at
the centre density smoothed over a disk (as enskog_nonlocal.Pairs takes it at the pair's midpoint).
The profile n, Tx, Ty is the bed's own (floor_layer.measure / profile: snapshots every 0.02; the bin
below the contact plane, disks touching the floor below its mean height, is folded into the first).

The Monte Carlo, per test disk: over a window in which the disk's height changes by at most H_WINDOW
(and which ends at the floor), a majorant rate Lambda = sigma n_max chi_max (2 v_max + (2 pi)^(1/2)
s_max) (maxima over the window's partner and midpoint heights, v_max the largest speed in the window,
s_max the largest partner thermal speed) bounds the true rate, because E[(a - X)+] <= a+ + s/(2 pi)^(1/2)
for X ~ N(0, s^2).  A proposal at time Exp(Lambda) draws th from b(th) = v_max cos(th - phi_c)+ +
s_max/(2 pi)^(1/2) (whose integral is Lambda's bracket) and is accepted with
n chi_m E[(a - X)+] / (n_max chi_max b(th)), a = c.k, s^2 = Tx cos^2 th + Ty sin^2 th at the partner:
exact thinning.  Given the collision, the normal relative speed g = a - X has the density
g phi((a - g)/s) on g > 0, sampled exactly by rejection; the test disk leaves with
c' = c - (1 + e)/2 g k (the tangential partner component does not enter).  The partner is not moved
(linear model).  Proposals also estimate the time spent at each height (sum of 1/Lambda), which with
the accepted collisions gives the model's collision rate per disk nu(z).

At the floor (the test disk's centre at z = A) the floor's exact kinematics map the downward speed w
to the upward w' after the last contact: vibrobed.theory.floor_input.follow (both sawtooths) with
the crossing time uniform over a floor period, as floor_input_monte_carlo samples arrivals (a stationary
stream crosses a fixed plane at uniformly distributed times; the flux weighting is in the stream
itself).  Test disks start from the measured snapshot samples below z = 4, run T_RUN time units each
and record arrivals after T_BURN; the background is the measured profile up to z = 12 (above it
n = 0, so a disk that rises past z = 13 is collisionless and comes back with its speed reversed;
nothing is re-injected).

Sanity check (printed first): an elastic (e = 1) static floor (w' = w) under an isothermal barometric
background n = n0 exp(-g z/T), Tx = Ty = T must give the half-Maxwellian flux at the floor: T_in = T
and slow share 1.  (Gain equals loss pointwise for a test particle that is Maxwellian at the
background's T whatever the partner density's shape, so the test disks relax to the barometric
Maxwellian whose floor flux is the half-Maxwellian.)

Columns: measured and model T_in = <w^2>/2, slow share (floor_layer.slow_share), <1/w> over a
half-Maxwellian flux's at T_in, the floor's mixture temperature (<w> + <w'>)/(<1/w> + <1/w'>), and the
collision rate per disk at z = 0.5, 1, 2 (+-0.1), model / measured; the arrivals; CPU seconds of the
bed's simulation and of the model.  Below the table, per bed: the model's T_in over the two halves of
its record (steady state), and the test disks' own Tx, Ty and density shape against the bed's.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.special import ndtr

sys.path.insert(0, str(Path(__file__).resolve().parent))
import floor_layer  # noqa: E402

from vibrobed.analysis.floor_streams import FloorApproaches  # noqa: E402
from vibrobed.theory import floor_input  # noqa: E402
from vibrobed.theory.enskog_nonlocal import contact_value  # noqa: E402

G, SIGMA, A = floor_layer.G, 1.0, 0.01
H_WINDOW = 0.25  # the largest height change of one thinning window
Z_FREE = floor_layer.Z_MAX + 1.0  # above this no partner exists (the profile ends at Z_MAX)
T_RUN, T_BURN = 60.0, 15.0
TEST_DISKS = 20000
RATE_AT = (0.5, 1.0, 2.0)
PROFILE_AT = (0.5, 2.0, 4.0)
SQRT2PI = math.sqrt(2.0 * math.pi)


def running_max(a, reach, dz, above=None):
    """The largest value of a within `reach` of each node of its uniform grid (step dz): the thinning's
    majorants.  Below the grid a[0] continues; above it `above` (None: a[-1])."""
    k = int(math.ceil(reach / dz))
    top = a[-1] if above is None else above
    padded = np.concatenate([np.full(k, a[0]), a, np.full(k, top)])
    return np.max(np.lib.stride_tricks.sliding_window_view(padded, 2 * k + 1), axis=1)


class Background:
    """n, Tx, Ty, chi_m on the grid z_i = z0 + i dz (z0 > 0), with the thinning's majorant tables."""

    def __init__(self, z, n, Tx, Ty, closure="paper"):
        self.z, self.n, self.Tx, self.Ty = (np.asarray(a, dtype=float) for a in (z, n, Tx, Ty))
        self.z0, self.dz = float(self.z[0]), float(self.z[1] - self.z[0])
        self.chi = contact_value(self.z, self.n, SIGMA, closure)
        s = np.sqrt(np.maximum(np.maximum(self.Tx, self.Ty), 0.0))
        margin = H_WINDOW + 2.0 * self.dz  # interpolation between nodes and the nearest-node lookup
        self.n_max = running_max(self.n, SIGMA + margin, self.dz)
        self.chi_max = running_max(self.chi, 0.5 * SIGMA + margin, self.dz)
        self.s_max = running_max(s, SIGMA + margin, self.dz)

    def node(self, z):
        return np.clip(np.rint((z - self.z0) / self.dz).astype(np.intp), 0, self.z.size - 1)

    def density(self, z):
        """n at partner heights: 0 below the contact plane and above the profile."""
        return np.where((z >= 0.0) & (z <= self.z[-1] + 0.5 * self.dz), np.interp(z, self.z, self.n), 0.0)

    def at(self, a, z):
        return np.interp(z, self.z, a)


def measured_background(zc, n, Tx, Ty):
    """The measured profile on the bins above the contact plane (the one below folded into the first)."""
    above = zc > 0.0
    n_up, Tx_up, Ty_up = n[above].copy(), Tx[above].copy(), Ty[above].copy()
    below = ~above
    nb = n[below].sum()
    if nb > 0:
        w = np.array([n_up[0], nb])
        Tx_up[0] = np.average([Tx_up[0], np.average(Tx[below], weights=np.maximum(n[below], 1e-300))], weights=w)
        Ty_up[0] = np.average([Ty_up[0], np.average(Ty[below], weights=np.maximum(n[below], 1e-300))], weights=w)
        n_up[0] += nb
    return Background(zc[above], n_up, Tx_up, Ty_up)


def floor_map(waveform, U0, rng):
    """w -> w' at the floor (the crossing of z = A), random floor phase uniform over a period."""
    if waveform == "static":
        return lambda w: w
    period = floor_input._period(waveform, U0, A)

    def mapping(w):
        dE, _ = floor_input.follow(waveform, U0, A, G, rng.random(w.size) * period, w)
        return np.sqrt(np.maximum(w * w + 2.0 * dE, 0.0))

    return mapping


def _normal_speed(alpha, rng):
    """t > 0 with density t phi(t - alpha) (exact rejection; g = s t is the normal relative speed)."""
    out = np.empty(alpha.size)
    todo = np.arange(alpha.size)
    while todo.size:
        a = alpha[todo]
        pos = a >= 0.0
        u = rng.random(todo.size)
        # alpha >= 0: majorant (t - alpha)+ phi(t - alpha) + alpha phi(t - alpha), weights phi(0) : alpha
        ray = rng.random(todo.size) * (1.0 / SQRT2PI + np.where(pos, a, 0.0)) < 1.0 / SQRT2PI
        r = np.sqrt(-2.0 * np.log1p(-rng.random(todo.size)))
        t_pos = np.where(ray, a + r, a + rng.standard_normal(todo.size))
        with np.errstate(divide="ignore", invalid="ignore"):
            acc_pos = (t_pos > 0.0) & (u * (np.maximum(t_pos - a, 0.0) + a) <= t_pos)
        # alpha < 0: Rayleigh proposal, accept with exp(alpha t)
        acc_neg = u <= np.exp(a * r)
        t = np.where(pos, t_pos, r)
        acc = np.where(pos, acc_pos, acc_neg)
        out[todo[acc]] = t[acc]
        todo = todo[~acc]
    return out


def flight_window(z, vx, vz, t, t_end):
    """Per disk: the time to the floor, the thinning window (the height changes by at most H_WINDOW;
    it ends at the floor or at t_end) and the largest speed within it."""
    t_floor = (vz + np.sqrt(vz * vz + 2.0 * G * np.maximum(z - A, 0.0))) / G
    t_window = 2.0 * H_WINDOW / (np.abs(vz) + np.sqrt(vz * vz + 2.0 * G * H_WINDOW))
    tau = np.minimum(np.minimum(t_floor, t_window), np.maximum(t_end - t, 0.0))
    return t_floor, tau, np.sqrt(vx * vx + (np.abs(vz) + G * tau) ** 2)


def propose(lam, tau, rng):
    """The next proposal of a Poisson process of rate lam within each window tau: (whether there is
    one, the time step to it or to the window's end)."""
    with np.errstate(divide="ignore"):
        s = np.where(lam > 0.0, rng.exponential(1.0, lam.size) / np.where(lam > 0, lam, 1.0), np.inf)
    prop = s < tau
    return prop, np.where(prop, s, tau)


def fly(z, vz, t, step, prop, tau, t_floor):
    """Ballistic flight over `step`: (z, vz, t, at_floor), at_floor where the window ended at the floor
    (the disk then sits at the floor's top, z = A)."""
    z = z + vz * step - 0.5 * G * step * step
    at_floor = ~prop & (tau == t_floor)
    return np.where(at_floor, A, np.maximum(z, A)), vz - G * step, t + step, at_floor


def test_particles(bg, e, mapping, z_init, vx_init, vz_init, rng, t_run=T_RUN, t_burn=T_BURN):
    """Run the test disks; returns a dict: w, w' and time of each arrival after the burn-in, and per
    height bin (edges) the collisions, the time spent (sum of 1/Lambda over proposals) and its cx^2,
    cz^2 moments; the number of proposals."""
    z, vx, vz = (np.array(a, dtype=float) for a in (z_init, vx_init, vz_init))
    z = np.maximum(z, A)
    t = np.zeros(z.size)
    w_in, w_out = [], []
    edges = np.arange(0.0, Z_FREE + 1e-9, 0.05)
    hits, occupancy = np.zeros(edges.size - 1), np.zeros(edges.size - 1)
    kinetic = np.zeros((2, edges.size - 1))  # time-weighted sums of cx^2, cz^2 (the model's Tx, Ty)
    t_arrival = []
    active = np.arange(z.size)
    proposals = 0
    while active.size:
        za, vxa, vza, ta = z[active], vx[active], vz[active], t[active]
        # a disk above the profile moving up: collisionless there, it comes back reversed
        free = (za >= Z_FREE) & (vza > 0.0)
        if free.any():
            ta[free] += 2.0 * vza[free] / G
            vza = np.where(free, -vza, vza)
        t_floor, tau, v_max = flight_window(za, vxa, vza, ta, t_run)
        i = bg.node(za)
        n_max, chi_max, s_max = bg.n_max[i], bg.chi_max[i], bg.s_max[i]
        lam = SIGMA * n_max * chi_max * (2.0 * v_max + SQRT2PI * s_max)
        prop, step = propose(lam, tau, rng)
        za, vza, ta, floor = fly(za, vza, ta, step, prop, tau, t_floor)
        if prop.any():
            p = np.flatnonzero(prop)
            proposals += p.size
            zp, cx, cz, vm, sm = za[p], vxa[p], vza[p], v_max[p], s_max[p]
            phi = np.arctan2(cz, cx)
            cos_branch = rng.random(p.size) * (2.0 * vm + SQRT2PI * sm) < 2.0 * vm
            th = np.where(cos_branch, phi + np.arcsin(2.0 * rng.random(p.size) - 1.0),
                          2.0 * math.pi * rng.random(p.size))
            ct, st = np.cos(th), np.sin(th)
            a = cx * ct + cz * st
            z2 = zp + SIGMA * st
            n2 = bg.density(z2)
            chi = bg.at(bg.chi, zp + 0.5 * SIGMA * st)
            s2 = np.sqrt(np.maximum(bg.at(bg.Tx, z2) * ct * ct + bg.at(bg.Ty, z2) * st * st, 1e-300))
            alpha = a / s2
            mean_g = s2 * (alpha * ndtr(alpha) + np.exp(-0.5 * alpha * alpha) / SQRT2PI)
            b = vm * np.maximum(np.cos(th - phi), 0.0) + sm / SQRT2PI
            ratio = n2 * chi * mean_g / (n_max[p] * chi_max[p] * b)
            if np.any(ratio > 1.0 + 1e-9):
                raise RuntimeError(f"thinning majorant exceeded: {ratio.max()}")
            acc = rng.random(p.size) < ratio
            late = ta[p] >= t_burn
            occupancy += np.histogram(zp[late], edges, weights=1.0 / lam[p][late])[0]
            for j, c in enumerate((cx, cz)):
                kinetic[j] += np.histogram(zp[late], edges, weights=c[late] ** 2 / lam[p][late])[0]
            if acc.any():
                q = np.flatnonzero(acc)
                g_n = s2[q] * _normal_speed(alpha[q], rng)
                kick = 0.5 * (1.0 + e) * g_n
                vxa[p[q]] = cx[q] - kick * ct[q]
                vza[p[q]] = cz[q] - kick * st[q]
                hits += np.histogram(zp[q][late[q]], edges)[0]
        if floor.any():
            f = np.flatnonzero(floor)
            w = -vza[f]
            wp = mapping(w)
            vza[f] = wp
            keep = ta[f] >= t_burn
            w_in.append(w[keep])
            w_out.append(wp[keep])
            t_arrival.append(ta[f][keep])
        z[active], vx[active], vz[active], t[active] = za, vxa, vza, ta
        active = active[ta < t_run]
    return dict(w=np.concatenate(w_in), wp=np.concatenate(w_out), t=np.concatenate(t_arrival), hits=hits,
                occupancy=occupancy, kinetic=kinetic, edges=edges, proposals=proposals)


def stream_row(w, wp):
    T_in, ratio = floor_layer.stream_shape(w)
    mix = FloorApproaches(w, wp, 1.0, 1.0, w, w, np.zeros(w.size, dtype=np.intp)).mixture_temperature
    return T_in, floor_layer.slow_share(w), ratio, mix


def rate_near(counts, per_disk_time, centres, z, half=0.1):
    sel = np.abs(centres - z) <= half + 1e-9
    return counts[sel].sum() / max(per_disk_time[sel].sum(), 1e-300)


def equilibrium_check(rng, T=1.0, n0=0.5, disks=TEST_DISKS, t_run=T_RUN, t_burn=T_BURN):
    z = np.arange(0.025, floor_layer.Z_MAX, 0.05)
    bg = Background(z, n0 * np.exp(-G * z / T), np.full(z.size, T), np.full(z.size, T))
    # start far from equilibrium: all near the floor and twice too hot
    z0 = rng.random(disks) * 2.0
    v = rng.standard_normal((2, disks)) * math.sqrt(2.0 * T)
    r = test_particles(bg, 1.0, floor_map("static", 0.0, rng), z0, v[0], v[1], rng, t_run, t_burn)
    T_in, share, ratio, _ = stream_row(r["w"], r["wp"])
    return T_in, share, ratio, r["w"].size, n0, T


def model_bed(bed, approaches, pairs, Z, V, snapshots, rng, disks=TEST_DISKS):
    _, e, U0, wave = floor_layer.BEDS[bed]
    zc, n, Tx, Ty, per_bin, edges = floor_layer.profile(Z, V, snapshots)
    bg = measured_background(zc, n, Tx, Ty)
    low = np.flatnonzero((Z >= 0.0) & (Z < 4.0))
    pick = rng.choice(low, disks)
    r = test_particles(bg, e, floor_map(wave, U0, rng), Z[pick], V[pick, 0], V[pick, 1], rng)
    c_mc = 0.5 * (r["edges"][1:] + r["edges"][:-1])
    # measured collision rate per disk (as floor_layer.rebuilt)
    z_hit = np.concatenate([pairs.z1, pairs.z2])
    hits_sim = np.histogram(z_hit, edges)[0]
    rates = [(rate_near(r["hits"], r["occupancy"], c_mc, z), rate_near(hits_sim, pairs.duration * per_bin, zc, z))
             for z in RATE_AT]
    # diagnostics: the test disks' own profile against the bed's (density shape relative to z = 1),
    # and the record's steady state (T_in over the first and second half of the record)
    occ = r["occupancy"]
    diag = {}
    for z in PROFILE_AT:
        m, s = np.abs(c_mc - z) <= 0.1 + 1e-9, np.abs(zc - z) <= 0.1 + 1e-9
        m1, s1 = np.abs(c_mc - 1.0) <= 0.1 + 1e-9, np.abs(zc - 1.0) <= 0.1 + 1e-9
        cnt = np.histogram(Z, edges)[0]
        diag[z] = (r["kinetic"][0][m].sum() / occ[m].sum(), (Tx * cnt)[s].sum() / cnt[s].sum(),
                   r["kinetic"][1][m].sum() / occ[m].sum(), (Ty * cnt)[s].sum() / cnt[s].sum(),
                   (occ[m].sum() / occ[m1].sum()) / (per_bin[s].sum() / per_bin[s1].sum()))
    mid = 0.5 * (T_BURN + T_RUN)
    halves = tuple(0.5 * float(np.mean(r["w"][sel] ** 2)) for sel in (r["t"] < mid, r["t"] >= mid))
    return stream_row(r["w"], r["wp"]), rates, r["w"].size, r["proposals"], diag, halves


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--beds", nargs="+", default=list(floor_layer.BEDS), choices=list(floor_layer.BEDS))
    ap.add_argument("--duration", type=float, default=300.0)
    ap.add_argument("--seed", type=int, default=4)
    ap.add_argument("--disks", type=int, default=TEST_DISKS)
    ap.add_argument("--skip-check", action="store_true")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    if not args.skip_check:
        c0 = time.process_time()
        T_in, share, ratio, arrivals, n0, T = equilibrium_check(rng, disks=args.disks)
        print(f"equilibrium check (e = 1, static floor, n = {n0} exp(-g z/T), T = {T}): T_in = {T_in:.4f} "
              f"(+-{T_in / math.sqrt(arrivals):.4f} if the arrivals were independent), slow share = {share:.3f}, "
              f"<1/w> ratio = {ratio:.3f}, {arrivals} arrivals, {time.process_time() - c0:.0f} CPU-s", flush=True)
    print("| bed | T_in sim | T_in test-particle | slow share sim | slow share test-particle | <1/w> ratio sim | "
          "<1/w> ratio test-particle | Ty_mix sim | Ty_mix test-particle | collision rate per disk at z = "
          + ", ".join(f"{z:g}" for z in RATE_AT)
          + ": test-particle / sim | arrivals sim / test-particle | CPU-s sim, model |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    rows, notes = [], []
    for bed in args.beds:
        c0 = time.process_time()
        approaches, pairs, Z, V, snapshots = floor_layer.measure(bed, args.duration, args.seed)
        c1 = time.process_time()
        (T_m, share_m, ratio_m, mix_m), rates, arrivals, proposals, diag, halves = model_bed(
            bed, approaches, pairs, Z, V, snapshots, rng, args.disks)
        c2 = time.process_time()
        w = approaches.w_in
        T_s, ratio_s = floor_layer.stream_shape(w)
        rate_cell = ", ".join(f"{m:.2f} / {s:.2f}" for m, s in rates)
        rows.append(f"| {bed} | {T_s:.3f} | {T_m:.3f} | {floor_layer.slow_share(w):.2f} | {share_m:.2f} | "
                    f"{ratio_s:.3f} | {ratio_m:.3f} | {approaches.mixture_temperature:.2f} | {mix_m:.2f} | {rate_cell} | "
                    f"{w.size} / {arrivals} | {c1 - c0:.0f}, {c2 - c1:.0f} |")
        print(rows[-1], flush=True)
        notes.append(f"{bed}: model T_in over the first / second half of the record {halves[0]:.3f} / {halves[1]:.3f}; "
                     f"{proposals} thinning proposals; the test disks' own Tx, Ty (model / bed) and density shape "
                     "(n(z)/n(1), model over bed) at " + "; ".join(
                         f"z = {z:g}: Tx {d[0]:.2f} / {d[1]:.2f}, Ty {d[2]:.2f} / {d[3]:.2f}, shape {d[4]:.3f}"
                         for z, d in diag.items()))
    print()
    for note in notes:
        print("- " + note)


if __name__ == "__main__":
    main()
