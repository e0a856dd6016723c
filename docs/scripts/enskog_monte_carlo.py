"""The bed as a solution of Enskog's kinetic equation, against the simulation: docs/validation.md,
section 7 ("Enskog's kinetic equation itself").

    python docs/scripts/enskog_monte_carlo.py [--beds fig2 "central sym U0=0.651" ...] [--disks 20000] [--profiles]
        [--duration 300] [--seed 2] [--check]

Is what the hydrodynamic models miss in the dense and the asymmetric beds a failure of Enskog's
kinetic theory (molecular chaos, the equilibrium contact value) or of their closure (Fourier's law
and a Gaussian floor layer)?  This solves the kinetic equation itself, with no closure, and compares
it with the event-driven simulation of the same bed.

The Monte Carlo is floor_test_particle.py's made self-consistent.  Test disks fly under gravity and
collide with partners on the contact circle with Enskog's geometry: for the contact direction
k = (cos th, sin th) from the disk (centre height z) the rate density over th and the partner's
velocity c2 is sigma n(z + sigma sin th) chi_m(z + sigma sin th / 2) ((c - c2).k)+ f(c2 | z + sigma sin th),
no partner below the contact plane, chi_m the closure's contact value (`paper`) at the centre density
smoothed over a disk.  But n, chi_m and f are the test disks' own: snapshots of the population every
SNAP over the last MEMORY blocks of BLOCK time units, binned by DZ in height (partner velocities are
drawn from the bin's samples, the density is the bin's count).  At the fixed point the population
solves the nonlinear Enskog equation of the laterally uniform bed with the floor's exact kinematics
(floor_input.follow, via floor_test_particle.floor_map).  Exact thinning: the majorant over a window
in which the height changes by at most H_WINDOW is sigma n_max chi_max (2 v_max + 2 pi c2_max)
(c2_max: the largest partner speed within reach), th from v_max cos(th - phi)+ + c2_max, the partner
from its bin, acceptance n chi (g)+ / (n_max chi_max (v_max cos(th - phi)+ + c2_max)).  Only the test
disk changes in a collision (the partner is a sample), so energy is conserved on average only: the
mean temperature wanders by ~1 % over a few relaxation times at 20000 disks, and the results carry
batch errors.  Start: the profile of hydro-aniso (nonlocal-grad, else its local form), Gaussian.  In
the dense beds the Monte Carlo relaxes slowly from there (T over hundreds of time units, against ~5
for its energy balance; not understood): run them 600-800 time units (docs/validation.md).

The simulation: the same bed (N = disks / width on width 100, A = 0.01), 200 time units of
relaxation, then `--md-duration` with snapshots every 0.1 (ten batches); S and D from the engine's
energy accumulators.  Columns: T, Tx, Ty, h, S, Cpp of both (batch s.e.; Cpp of the Monte Carlo from
the pairs' loss (1 - e^2) g^2 / 4 of its collisions, half per disk; its floor's impulse over N g, 1 in
a steady state of the true dynamics, where the pairs' forces cancel: the partners being samples, the
Monte Carlo conserves momentum on average only), and those of hydro-aniso with
collisions="nonlocal-grad", as sim/model - 1 in %, and that model's T when it is fed the simulated
input S (floor_input a constant): what is then left is its error at a given input.

--check: an elastic bed (N = 0.5) on a thermal floor at T0 = 4, which re-emits each disk's vertical
speed from the half-Maxwellian flux at T0: the equilibrium of Enskog's equation is then Maxwellian
and isotropic at T0 whatever the density, the floor's incoming flux the half-Maxwellian (T_in = T0),
and the density is Enskog's equilibrium at T, T d ln n/dz = -g + F(z) with F the mean collisional
force of Maxwellian partners on the profile (enskog_nonlocal.Pairs.force), solved self-consistently.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "validation"))
import floor_test_particle as ftp  # noqa: E402
from bed_helpers import relaxed_bed  # noqa: E402

from vibrobed.theory import solve  # noqa: E402
from vibrobed.theory.enskog_nonlocal import Pairs, contact_value  # noqa: E402
from vibrobed.theory.hydro import HydroError  # noqa: E402

G, SIGMA, A, WIDTH = 1.0, 1.0, 0.01, 100.0
DZ = 0.05  # height bins of the partner pools
H_WINDOW = ftp.H_WINDOW  # the largest height change of one thinning window (ftp.flight_window)
SNAP = 0.05  # snapshot spacing of the population
BLOCK = 2.0  # time units between updates of the partners
MEMORY = 3  # blocks of snapshots in the partners
BURN_FRACTION = 0.25  # of the run, before the averages
TWO_PI = 2.0 * math.pi
FIG2_E = 0.9055035818640249
CENTRAL = (3.2, 0.95)
BEDS = {"fig2": (3.0, FIG2_E, 1.0, "symmetric-sawtooth"),
        **{f"central sym U0={u}": (*CENTRAL, u, "symmetric-sawtooth") for u in (0.284, 0.43, 0.651, 0.92, 1.68)},
        **{f"central asym U0={u}": (*CENTRAL, u, "asymmetric-sawtooth") for u in (0.13, 0.36, 0.76, 1.49)}}


class Partners:
    """The population's recent snapshots as partners: n and chi_m on bins of DZ from the contact
    plane, the velocity samples of each bin, and the thinning's majorants within reach of each bin."""

    def __init__(self, z, cx, cz, disks_per_sample, closure="paper"):
        top = max(float(np.max(z)) + SIGMA + 2.0 * DZ, 2.0)
        nb = int(math.ceil(top / DZ))
        b = np.clip((z / DZ).astype(np.intp), 0, nb - 1)
        order = np.argsort(b, kind="stable")
        self.cx, self.cz = cx[order], cz[order]
        self.count = np.bincount(b, minlength=nb)
        self.start = np.concatenate([[0], np.cumsum(self.count)[:-1]])
        self.zc = (np.arange(nb) + 0.5) * DZ
        self.n = self.count * disks_per_sample / DZ  # disks per unit area
        self.chi = contact_value(self.zc, self.n, SIGMA, closure)
        fastest = np.zeros(nb)
        np.maximum.at(fastest, b[order], np.hypot(self.cx, self.cz))
        margin = H_WINDOW + 2.0 * DZ
        # (nothing above the population: zero there)
        self.n_max = ftp.running_max(self.n, SIGMA + margin, DZ, above=0.0)
        self.chi_max = ftp.running_max(self.chi, 0.5 * SIGMA + margin, DZ, above=0.0)
        self.c2_max = ftp.running_max(fastest, SIGMA + margin, DZ, above=0.0)

    def bin(self, z):
        return np.clip((np.maximum(z, 0.0) / DZ).astype(np.intp), 0, self.n.size - 1)

    def density(self, z):
        """n at partner heights: none below the contact plane or above the population."""
        i = (z / DZ).astype(np.intp)
        return np.where((z >= 0.0) & (i < self.n.size), self.n[np.clip(i, 0, self.n.size - 1)], 0.0)

    def velocity(self, z, rng):
        """One velocity sample of the bin of each z (0 where the bin is empty: there n = 0)."""
        i = self.bin(z)
        cnt = self.count[i]
        j = self.start[i] + np.minimum((rng.random(z.size) * cnt).astype(np.intp), np.maximum(cnt - 1, 0))
        j = np.where(cnt > 0, j, 0)
        return np.where(cnt > 0, self.cx[j], 0.0), np.where(cnt > 0, self.cz[j], 0.0)


def run_block(state, partners, e, floor, t_end, rng, tally):
    """Advance every test disk to t_end among `partners`; returns the snapshots (z, cx, cz) at the
    multiples of SNAP and adds to tally the floor's and the collisions' energy (and the floor's
    incoming speeds)."""
    z, vx, vz, t = state
    active = np.flatnonzero(t < t_end)
    snaps = []
    while active.size:
        za, vxa, vza, ta = z[active], vx[active], vz[active], t[active]
        t_floor, tau, v_max = ftp.flight_window(za, vxa, vza, ta, t_end)
        i = partners.bin(za)
        n_max, chi_max, c2_max = partners.n_max[i], partners.chi_max[i], partners.c2_max[i]
        lam = SIGMA * n_max * chi_max * (2.0 * v_max + TWO_PI * c2_max)
        prop, step = ftp.propose(lam, tau, rng)
        k = np.floor(ta / SNAP + 1e-12).astype(np.int64) + 1  # snapshots in (ta, ta + step]: ballistic
        while True:
            due = k * SNAP <= ta + step + 1e-15
            if not due.any():
                break
            d = np.flatnonzero(due)
            dt = k[d] * SNAP - ta[d]
            snaps.append((za[d] + vza[d] * dt - 0.5 * G * dt * dt, vxa[d], vza[d] - G * dt))
            k = np.where(due, k + 1, k)
        za, vza, ta, at_floor = ftp.fly(za, vza, ta, step, prop, tau, t_floor)
        if prop.any():
            p = np.flatnonzero(prop)
            zp, cx, cz, vm, cm = za[p], vxa[p], vza[p], v_max[p], c2_max[p]
            phi = np.arctan2(cz, cx)
            toward = rng.random(p.size) * (2.0 * vm + TWO_PI * cm) < 2.0 * vm
            th = np.where(toward, phi + np.arcsin(2.0 * rng.random(p.size) - 1.0), TWO_PI * rng.random(p.size))
            ct, st = np.cos(th), np.sin(th)
            z2 = zp + SIGMA * st
            px, pz = partners.velocity(z2, rng)
            g = (cx - px) * ct + (cz - pz) * st
            bound = vm * np.maximum(np.cos(th - phi), 0.0) + cm
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(bound > 0.0, partners.density(z2) * partners.chi[partners.bin(zp + 0.5 * SIGMA * st)]
                                 * np.maximum(g, 0.0) / (n_max[p] * chi_max[p] * bound), 0.0)
            if np.any(ratio > 1.0 + 1e-9):
                raise RuntimeError(f"thinning majorant exceeded: {ratio.max()}")
            hit = np.flatnonzero(rng.random(p.size) < ratio)
            if hit.size:
                kick = 0.5 * (1.0 + e) * g[hit]
                nx, nz = cx[hit] - kick * ct[hit], cz[hit] - kick * st[hit]
                tally["collision_energy"] += 0.5 * float(np.sum(nx * nx + nz * nz - cx[hit] ** 2 - cz[hit] ** 2))
                tally["pair_loss"] += 0.5 * float(np.sum(0.25 * (1.0 - e * e) * g[hit] ** 2))  # each pair twice
                vxa[p[hit]], vza[p[hit]] = nx, nz
        if at_floor.any():
            f = np.flatnonzero(at_floor)
            w = -vza[f]
            wp = floor(w)
            vza[f] = wp
            tally["floor_energy"] += 0.5 * float(np.sum(wp * wp - w * w))
            tally["floor_impulse"] += float(np.sum(w + wp))
            tally["w_in"].append(w)
        z[active], vx[active], vz[active], t[active] = za, vxa, vza, ta
        active = active[ta < t_end]
    return tuple(np.concatenate(a) for a in zip(*snaps))


def solve_enskog(N, e, U0, waveform, disks, duration, seed, start=None, thermal_floor=None):
    """The Monte Carlo's steady state: dict of T, Tx, Ty, h, S, D (pairs' loss), T_in, the batch s.e.
    of T and h (eight batches), the snapshots of the averaged part (z, cx, cz) and CPU seconds.
    start: (z, cx, cz) of the test disks, else the hydro-aniso profile with Gaussian velocities;
    thermal_floor: a temperature: the floor re-emits every disk with a vertical speed from the
    half-Maxwellian flux at it (the equilibrium check's floor), whatever `waveform`."""
    rng = np.random.default_rng(seed)
    c0 = time.process_time()
    if start is None:
        try:
            sol = solve(N, G, e, U0, drive=waveform, model="hydro-aniso", collisions="nonlocal-grad")
        except HydroError:  # the densest beds: the local model's profile as the start
            sol = solve(N, G, e, U0, drive=waveform, model="hydro-aniso")
        zz = np.linspace(0.0, float(sol.z_samples[-1]), 20001)
        cdf = np.cumsum(sol.density(zz))
        z = np.interp(rng.random(disks), cdf / cdf[-1], zz)
        vx = rng.standard_normal(disks) * np.sqrt(sol.temperature_x(z))
        vz = rng.standard_normal(disks) * np.sqrt(sol.temperature_y(z))
    else:
        z, vx, vz = (np.array(a, dtype=float) for a in start)
    state = (np.maximum(z, A), vx, vz, np.zeros(disks))
    if thermal_floor is not None:
        floor = lambda w: np.sqrt(-2.0 * thermal_floor * np.log1p(-rng.random(w.size)))  # noqa: E731
    else:
        floor = (lambda w: w) if waveform == "static" else ftp.floor_map(waveform, U0, rng)
    weight = N / disks  # disks per unit width that one test disk stands for
    pools = [(state[0].copy(), vx.copy(), vz.copy(), 1)]
    blocks = int(round(duration / BLOCK))
    burn = int(round(BURN_FRACTION * blocks))
    keys = ("collision_energy", "pair_loss", "floor_energy", "floor_impulse")
    tally = dict.fromkeys(keys, 0.0) | {"w_in": []}
    kept, per_block = [], []
    for blk in range(blocks):
        zs, cxs, czs = (np.concatenate([p[j] for p in pools]) for j in range(3))
        partners = Partners(zs, cxs, czs, weight / sum(p[3] for p in pools))
        block_tally = dict.fromkeys(keys, 0.0) | {"w_in": []}
        snap = run_block(state, partners, e, floor, (blk + 1) * BLOCK, rng, block_tally)
        pools = (pools + [(*snap, int(round(BLOCK / SNAP)))])[-MEMORY:]
        if blk >= burn:
            for key in keys:
                tally[key] += block_tally[key]
            tally["w_in"] += block_tally["w_in"]
            kept.append(snap)
            per_block.append((0.5 * float(np.mean(snap[1] ** 2 + snap[2] ** 2)), float(np.mean(snap[0]))))
    span = (blocks - burn) * BLOCK
    z, cx, cz = (np.concatenate([s[j] for s in kept]) for j in range(3))
    w = np.concatenate(tally["w_in"])
    if len(per_block) >= 8:
        batches = np.array(per_block)[: len(per_block) // 8 * 8].reshape(8, -1, 2).mean(axis=1)
        se = batches.std(axis=0, ddof=1) / math.sqrt(8.0)
    else:  # too short a run for batches
        se = np.full(2, math.nan)
    return dict(T=0.5 * float(np.mean(cx**2 + cz**2)), Tx=float(np.mean(cx**2)), Ty=float(np.mean(cz**2)),
                h=float(np.mean(z)), S=tally["floor_energy"] * weight / span, D=tally["pair_loss"] * weight / span,
                D_disks=-tally["collision_energy"] * weight / span, T_in=0.5 * float(np.mean(w * w)),
                weight_on_floor=tally["floor_impulse"] * weight / span / (N * G),
                se_T=float(se[0]), se_h=float(se[1]), snapshots=(z, cx, cz), disks_per_sample=N / z.size,
                cpu=time.process_time() - c0)


def simulate(N, e, U0, waveform, duration, seed):
    """The event-driven bed: T, Tx, Ty, h with batch s.e. (ten batches), S and D per unit width."""
    sim = relaxed_bed(int(round(N * WIDTH)), WIDTH, e, U0, waveform, seed, amplitude=A)
    t0, acc0 = sim.time, sim.accumulators()
    rows, profile = [], np.zeros((3, PROFILE_EDGES.size - 1))
    for k in range(1, int(round(duration / 0.1)) + 1):
        sim.run(until=t0 + 0.1 * k, sync=False)
        v, z = sim.velocities(), sim.positions()[:, 1] - 0.5 * SIGMA
        rows.append((np.mean(v[:, 0] ** 2), np.mean(v[:, 1] ** 2), np.mean(z)))
        profile += binned(z, v[:, 0], v[:, 1])
    acc, span = sim.accumulators(), sim.time - t0
    r = np.array(rows)
    b = r[: len(r) // 10 * 10].reshape(10, -1, 3).mean(axis=1)
    m, se = r.mean(axis=0), b.std(axis=0, ddof=1) / math.sqrt(10.0)
    return dict(Tx=m[0], Ty=m[1], T=0.5 * (m[0] + m[1]), h=m[2], se_T=0.5 * math.hypot(se[0], se[1]), se_h=se[2],
                profile=profile_of(profile, N / (len(rows) * sim.n_disks)),
                S=(acc["energy_in_floor"] - acc0["energy_in_floor"]) / span / WIDTH,
                D=(acc["energy_lost_pairs"] - acc0["energy_lost_pairs"]) / span / WIDTH)


PROFILE_EDGES = np.concatenate([[0.0], np.arange(0.05, 20.0 + 1e-9, 0.1)])  # the floor's contact bin apart
PROFILE_AT = (0.1, 0.5, 1.0, 2.0, 4.0, 8.0)  # (the Monte Carlo has no disk below the floor top A: not z = 0)


def binned(z, cx, cz):
    """Counts and sums of cx^2, cz^2 on PROFILE_EDGES (the heights below 0, a disk on the floor's
    lowest part, in the first bin)."""
    z = np.maximum(z, 0.0)
    return np.stack([np.histogram(z, PROFILE_EDGES, weights=w)[0] for w in (None, cx * cx, cz * cz)])


def profile_of(sums, disks_per_sample):
    """(z, n, Tx, Ty) at PROFILE_AT (the bins holding them) from binned sums; n in disks per unit area
    (disks_per_sample: the disks per unit width one sample stands for)."""
    width = np.diff(PROFILE_EDGES)
    i = np.clip(np.searchsorted(PROFILE_EDGES, PROFILE_AT, side="right") - 1, 0, width.size - 1)
    count = np.maximum(sums[0][i], 1.0)
    return [(float(PROFILE_AT[j]), float(sums[0][k] * disks_per_sample / width[k]), float(sums[1][k] / count[j]),
             float(sums[2][k] / count[j])) for j, k in enumerate(i)]


def cpp(D, T, N, e):
    return D / ((1.0 - e) * N * N * SIGMA * G * math.sqrt(T / 2.0))


def enskog_equilibrium(N, T, z):
    """The density of Enskog's elastic equilibrium at T on the grid z (from the contact plane):
    T d ln n/dz = -g + F[n](z), F the mean collisional force of Maxwellian partners
    (enskog_nonlocal.Pairs.force), int n dz = N; a damped fixed point."""
    dz = float(z[1] - z[0])
    n = np.exp(-G * z / T)
    n *= N / np.trapezoid(n, z)
    for _ in range(500):
        F = Pairs(z, n, np.full(z.size, T), SIGMA, "paper").force()
        a = -G + F
        new = np.exp(np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * dz)]) / T)
        new *= N / np.trapezoid(new, z)
        if np.max(np.abs(new - n)) < 1e-10 * np.max(n):
            return new
        n = 0.5 * (n + new)
    raise RuntimeError("the Enskog equilibrium did not converge")


def equilibrium_start(N, T0, disks, seed):
    """(z, cx, cz) of `disks` drawn from Enskog's equilibrium at T0 (the check's start: no transient)."""
    rng = np.random.default_rng(seed)
    grid = np.arange(0.0, 40.0 + 1e-9, DZ)
    cdf = np.cumsum(enskog_equilibrium(N, T0, grid))
    z = np.interp(rng.random(disks), cdf / cdf[-1], grid)
    v = rng.standard_normal((2, disks)) * math.sqrt(T0)
    return z, v[0], v[1]


def equilibrium_check(disks, duration, seed, N=0.5, T0=4.0):
    """An elastic bed on a thermal floor at T0 (it re-emits each disk's vertical speed from the
    half-Maxwellian flux at T0): its equilibrium is Maxwellian at T0; checked: T / T0, isotropy, the
    Maxwellian's kurtosis, T_in / T, and the density against Enskog's equilibrium at the measured T."""
    r = solve_enskog(N, 1.0, 0.0, "static", disks, duration, seed, start=equilibrium_start(N, T0, disks, seed),
                     thermal_floor=T0)
    zs, cx, cz = r["snapshots"]
    T = r["T"]
    print(f"equilibrium check (e = 1, thermal floor at T0 = {T0:g}, N = {N}, {disks} disks, {duration:g} time units): "
          f"T / T0 = {T / T0:.4f} +- {r['se_T'] / T0:.4f}, Tx/Ty = {r['Tx'] / r['Ty']:.4f}, <c^4>/(3 <c^2>^2) of cx, cz: "
          f"{np.mean(cx**4) / (3 * np.mean(cx**2) ** 2):.4f}, {np.mean(cz**4) / (3 * np.mean(cz**2) ** 2):.4f}; "
          f"T_in / T = {r['T_in'] / T:.4f}")
    grid = np.arange(0.0, 40.0 + 1e-9, DZ)
    n_eq = enskog_equilibrium(N, T, grid)
    # the Monte Carlo's density on bins of 0.25 from 0.05 (its disks live above the floor's top, A)
    edges = np.arange(0.05, 12.05 + 1e-9, 0.25)
    n_mc = np.histogram(zs, edges)[0] * N / (zs.size * 0.25)
    n_bin = np.array([n_eq[(grid >= a) & (grid < b)].mean() for a, b in zip(edges[:-1], edges[1:])])
    ratio = n_mc / n_bin
    picks = [0, 1, 3, 7, 15, 31, 47]
    print("  density / Enskog's equilibrium at z = " + ", ".join(
        f"{0.5 * (edges[k] + edges[k + 1]):.2f}: {ratio[k]:.4f}" for k in picks)
        + f"; h {np.mean(zs):.4f} against {np.trapezoid(grid * n_eq, grid) / N:.4f}")


def model_profile(th, z):
    """n, Tx, Ty of a hydro-aniso solution at z (nan without one)."""
    if th is None:
        return (math.nan,) * 3
    return float(th.density(z)), float(th.temperature_x(z)), float(th.temperature_y(z))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--beds", nargs="+", default=["fig2", "central sym U0=0.92", "central sym U0=0.651",
                                                  "central asym U0=0.76"], choices=list(BEDS))
    ap.add_argument("--disks", type=int, default=20000)
    ap.add_argument("--duration", type=float, default=300.0, help="Monte Carlo time units (a quarter burned)")
    ap.add_argument("--md-duration", type=float, default=3000.0)
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--check", action="store_true", help="only the elastic equilibrium check")
    ap.add_argument("--profiles", action="store_true", help="also n, Tx, Ty of the floor layer and above")
    args = ap.parse_args(argv)
    if args.check:
        equilibrium_check(args.disks, args.duration, args.seed)
        return
    print("| bed | T sim | T Enskog MC | T hydro-aniso nonlocal-grad | h sim | h Enskog MC | h model | Tx sim / MC / model "
          "| Ty sim / MC / model | S sim / MC / model | Cpp sim / MC / model | T model fed S sim | T_in MC | weight on the floor MC | CPU-s MC |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for bed in args.beds:
        N, e, U0, wave = BEDS[bed]
        md = simulate(N, e, U0, wave, args.md_duration, args.seed)
        mc = solve_enskog(N, e, U0, wave, args.disks, args.duration, args.seed)
        try:
            th = solve(N, G, e, U0, drive=wave, model="hydro-aniso", collisions="nonlocal-grad")
            model = dict(T=th.T, h=th.h, Tx=th.Tx, Ty=th.Ty, S=th.S, Cpp=th.Cpp)
            # the same model fed the simulated input: what is left is the model's dissipation
            model["T_at_S"] = solve(N, G, e, U0, drive=wave, model="hydro-aniso", collisions="nonlocal-grad",
                                    floor_input=lambda Ty, n0, chi0, S=md["S"]: S).T
        except HydroError:
            th = None
            model = dict.fromkeys(("T", "h", "Tx", "Ty", "S", "Cpp", "T_at_S"), math.nan)

        def dev(sim, other):
            return f"{100.0 * (sim / other - 1.0):+.1f} %" if math.isfinite(other) else "—"

        md_cpp, mc_cpp = cpp(md["D"], md["T"], N, e), cpp(mc["D"], mc["T"], N, e)
        print(f"| {bed} | {md['T']:.4g} ± {md['se_T']:.2g} | {mc['T']:.4g} ± {mc['se_T']:.2g} ({dev(md['T'], mc['T'])}) | "
              f"{model['T']:.4g} ({dev(md['T'], model['T'])}) | {md['h']:.4g} ± {md['se_h']:.2g} | "
              f"{mc['h']:.4g} ({dev(md['h'], mc['h'])}) | {model['h']:.4g} ({dev(md['h'], model['h'])}) | "
              f"{md['Tx']:.4g} / {mc['Tx']:.4g} / {model['Tx']:.4g} | {md['Ty']:.4g} / {mc['Ty']:.4g} / {model['Ty']:.4g} | "
              f"{md['S']:.4g} / {mc['S']:.4g} / {model['S']:.4g} | {md_cpp:.4g} / {mc_cpp:.4g} / {model['Cpp']:.4g} | "
              f"{model['T_at_S']:.4g} ({dev(md['T'], model['T_at_S'])}) | {mc['T_in']:.4g} | {mc['weight_on_floor']:.4f} | "
              f"{mc['cpu']:.0f} |", flush=True)
        if args.profiles:
            zs, cx, cz = mc["snapshots"]
            mc_profile = profile_of(binned(zs, cx, cz), mc["disks_per_sample"])
            print(f"  {bed}: n, Tx, Ty (sim / MC" + (" / model" if th is not None else "") + ") at z = " + "; ".join(
                f"{a[0]:g}: " + ", ".join(f"{a[q]:.4g} / {b[q]:.4g}" + (f" / {m:.4g}" if th is not None else "")
                                           for q, m in zip((1, 2, 3), model_profile(th, a[0])))
                for a, b in zip(md["profile"], mc_profile)), flush=True)


if __name__ == "__main__":
    main()
