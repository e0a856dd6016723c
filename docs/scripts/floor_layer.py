"""Where the incoming stream at a vibrating floor is made: docs/validation.md, section 7.

    python docs/scripts/floor_layer.py [--beds fig2 "central asym U0=0.76"] [--duration 300] [--seed 4]

Per bed (300-320 disks on width 100, A = 0.01, 200 time units of relaxation), three stretches of
`duration`: the floor's approaches with each disk's origin (vibrobed.analysis.floor_streams), every
pair collision (vibrobed.analysis.exchange.record_pair_collisions) and the profile n(z), Tx(z),
Ty(z) from snapshots every 0.02.  Then the incoming stream is rebuilt as emission times survival:
each disk leaving a collision at height z with vertical velocity u flies ballistically to the floor
(via its apex if u > 0), arriving with w = (u^2 + 2 g z)^(1/2) if it is not hit on the way, with
probability exp(-int nu dt) for the measured collision rate per disk nu(z), times the hard-disk
dependence on the disk's own speed (or not: a column).  Emissions: the recorded post-collision
velocities; or Gaussians at the local (Tx + Ty)/2 at the measured collision rate (the BGK form of
the same integral, which gives the half-Maxwellian flux exactly in an isothermal barometric gas).
Columns: the incoming stream's T_in = <w^2>/2, <1/w> over a half-Maxwellian flux's of that T_in and
its slow share (slow_share), measured and rebuilt; the returners' share; the median fall from the
last collision to the floor.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "validation"))
from bed_helpers import relaxed_bed  # noqa: E402

from vibrobed.analysis.exchange import record_pair_collisions  # noqa: E402
from vibrobed.analysis.floor_streams import record_floor_approaches  # noqa: E402

FIG2_E = 0.9055035818640249
BEDS = {"fig2": (300, FIG2_E, 1.0, "symmetric-sawtooth"), "central sym U0=0.92": (320, 0.95, 0.92, "symmetric-sawtooth"),
        "central sym U0=0.651": (320, 0.95, 0.651, "symmetric-sawtooth"),
        "central asym U0=0.76": (320, 0.95, 0.76, "asymmetric-sawtooth")}
WIDTH, DZ, Z_MAX, G = 100.0, 0.05, 12.0, 1.0
FLIGHT_NODES = np.linspace(0.0, 1.0, 41)


def measure(bed, duration, seed):
    n, e, U0, wave = BEDS[bed]
    sim = relaxed_bed(n, WIDTH, e, U0, wave, seed)
    approaches = record_floor_approaches(sim, duration)
    pairs = record_pair_collisions(sim, duration)
    Z, V, t = [], [], sim.time
    for k in range(1, int(duration / 0.02) + 1):
        sim.run(until=t + 0.02 * k, sync=False)
        Z.append(sim.positions()[:, 1] - 0.5)
        V.append(sim.velocities())
    return approaches, pairs, np.concatenate(Z), np.concatenate(V), len(Z)


def profile(Z, V, snapshots):
    """Bin centres, n, Tx, Ty and the number of disks per bin (a snapshot's mean)."""
    edges = np.arange(-DZ, Z_MAX + 1e-9, DZ)
    count = np.histogram(Z, edges)[0]
    per_bin = count / snapshots
    T = [np.histogram(Z, edges, weights=V[:, c] ** 2)[0] / np.maximum(count, 1) for c in (0, 1)]
    return 0.5 * (edges[1:] + edges[:-1]), per_bin / (WIDTH * DZ), T[0], T[1], per_bin, edges


def survival(z0, u, rate, ux=None, temperature=None):
    """exp(-int nu dt) over the flight from height z0 with vertical velocity u to the floor; the
    flight's speed at z is (2 g (apex - z))^(1/2), so z = apex (1 - s^2) makes dt = (2 apex/g)^(1/2) ds.
    With ux and temperature(z): the rate of a disk of speed c among Gaussian partners at T,
    nu(z) 1F1(-1/2; 1; -c^2/2T) / 2^(1/2) (its mean over a Gaussian c is nu)."""
    from scipy.special import hyp1f1

    apex = z0 + u * u / (2.0 * G)
    safe = np.maximum(apex, 1e-12)

    def leg(z_from, z_to):
        s0 = np.sqrt(np.clip((apex - z_from) / safe, 0.0, 1.0))
        s1 = np.sqrt(np.clip((apex - z_to) / safe, 0.0, 1.0))
        s = s0[:, None] + (s1 - s0)[:, None] * FLIGHT_NODES[None, :]
        z = apex[:, None] * (1.0 - s * s)
        nu = rate(z)
        if ux is not None:
            c2 = ux[:, None] ** 2 + 2.0 * G * apex[:, None] * s * s
            nu = nu * hyp1f1(-0.5, 1.0, -c2 / (2.0 * temperature(z))) / math.sqrt(2.0)
        return np.trapezoid(nu * np.sqrt(2.0 * safe / G)[:, None], s, axis=1)

    return np.exp(-(leg(z0, np.zeros_like(z0)) + np.where(u > 0.0, 2.0 * leg(apex, z0), 0.0)))


def slow_share(w):
    """P(w < T_in^(1/2) / 2) over a half-Maxwellian flux's, 1 - exp(-1/8): the slow end, robustly
    (the flux-weighted <1/w> has no finite variance)."""
    T_in = 0.5 * float(np.mean(w * w))
    return float(np.mean(w < 0.5 * math.sqrt(T_in))) / (1.0 - math.exp(-0.125))


def stream_shape(w, weight=None):
    """T_in = <w^2>/2 and <1/w> over a half-Maxwellian flux's at that T_in (flux-weighted samples)."""
    weight = np.ones_like(w) if weight is None else weight
    T_in = 0.5 * float(np.average(w * w, weights=weight))
    return T_in, float(np.average(1.0 / w, weights=weight)) / math.sqrt(math.pi / (2.0 * T_in))


def rebuilt(pairs, Z, V, snapshots):
    """The incoming stream rebuilt as emission times survival: (T_in, <1/w> ratio) from the recorded
    emissions with the speed-dependent rate and with the rate independent of speed, and from
    Gaussian emissions at the local T with the speed-dependent rate."""
    zc, n, Tx, Ty, per_bin, edges = profile(Z, V, snapshots)
    z_hit = np.concatenate([pairs.z1, pairs.z2])
    hits = np.histogram(z_hit, edges)[0]
    nu = hits / pairs.duration / np.maximum(per_bin, 1e-12)  # collisions per disk per unit time

    def rate(z):
        return np.interp(z, zc, nu)

    def temperature(z):
        return np.interp(z, zc, 0.5 * (Tx + Ty))

    inside = (z_hit > -DZ) & (z_hit < Z_MAX - 2.0)
    z0 = np.maximum(z_hit[inside], 0.0)
    ux, u = (np.concatenate([pairs.w1[:, c], pairs.w2[:, c]])[inside] for c in (0, 1))
    w = np.sqrt(u * u + 2.0 * G * z0)
    recorded = stream_shape(w, survival(z0, u, rate, ux, temperature))
    speed_blind = stream_shape(w, survival(z0, u, rate))
    # BGK: emissions at the rate density nu(c) n f_G(c), the gain term of a Gaussian gas at the local
    # T = (Tx + Ty)/2 (with it the equilibrium flux is the half-Maxwellian again)
    from scipy.special import hyp1f1

    zz = zc[(zc > 0.0) & (zc < Z_MAX - 2.0)]
    x = np.linspace(-4.0, 4.0, 81)  # velocity components in units of the local sqrt(T)
    Zg, Xg, Yg = (a.ravel() for a in np.meshgrid(zz, x, x, indexing="ij"))
    root_T = np.sqrt(temperature(Zg))
    c2 = Xg * Xg + Yg * Yg
    weight = np.interp(Zg, zc, nu * n) * np.exp(-0.5 * c2) * hyp1f1(-0.5, 1.0, -0.5 * c2) / math.sqrt(2.0)
    ug = Yg * root_T
    gaussian = stream_shape(np.sqrt(ug * ug + 2.0 * G * Zg), weight * survival(Zg, ug, rate, Xg * root_T, temperature))
    return recorded, speed_blind, gaussian


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--beds", nargs="+", default=list(BEDS), choices=list(BEDS))
    ap.add_argument("--duration", type=float, default=300.0)
    ap.add_argument("--seed", type=int, default=4)
    args = ap.parse_args(argv)
    print("| bed | T_in sim | <1/w> ratio sim | slow share sim | returners | median fall | rebuilt, recorded emissions, "
          "speed-dependent rate: T_in, <1/w> ratio | same, rate independent of speed | rebuilt, Gaussian emissions at "
          "the local T: T_in, <1/w> ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    for bed in args.beds:
        approaches, pairs, Z, V, snapshots = measure(bed, args.duration, args.seed)
        T_in, ratio = stream_shape(approaches.w_in)
        fall = np.median(approaches.drop[np.isfinite(approaches.drop)])
        cells = [f"{T:.3f}, {r:.3f}" for T, r in rebuilt(pairs, Z, V, snapshots)]
        print(f"| {bed} | {T_in:.3f} | {ratio:.3f} | {slow_share(approaches.w_in):.2f} | "
              f"{np.mean(approaches.returned_from >= 0):.3f} | {fall:.2f} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
