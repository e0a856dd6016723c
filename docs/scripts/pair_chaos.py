"""Which feature of the velocities makes the dense beds' x balance: docs/validation.md, section 9.

    python docs/scripts/pair_chaos.py [--bed fig2] [--duration 400] [--seed 3]

Every pair collision of a simulated bed is recorded (vibrobed.analysis.exchange.record_pair_collisions)
and the disks' heights and velocities are sampled every 0.05 time units over as long again.  For each
recorded collision geometry (the two heights and the contact normal) the x share of the energy loss,
X/E (X: the pair's gain of cx^2/2, E: its energy change), is compared with what molecular chaos gives
on that geometry, with partner velocities drawn independently from
- "measured": the sampled velocities of disks within 0.05 sigma of each partner's height;
- "no odd part": the same with the sign of each cz drawn at random (no heat flux, no skewness);
- "marginals": cx and cz from two different sampled disks (the joint correlations removed);
- "Gaussian": Gaussians with each height's measured Tx, Ty (Enskog's assumption);
- "Grad": the Gaussian times Grad's heat-flux factor with each height's measured <cz^3>, <cx^2 cz>;
each draw weighted by its approach speed G+, normalised per collision (the recorded geometry already
carries the real collision rate).  A steady column's X/E is 0 (the floor gives cx nothing).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "validation"))
from bed_helpers import relaxed_bed  # noqa: E402

from vibrobed.analysis.exchange import record_pair_collisions  # noqa: E402

FIG2_E = 0.9055035818640249
BEDS = {"fig2": (300, FIG2_E, 1.0, "symmetric-sawtooth"), "central sym U0=0.651": (320, 0.95, 0.651, "symmetric-sawtooth"),
        "central sym U0=1.24": (320, 0.95, 1.24, "symmetric-sawtooth"),
        "central asym U0=0.76": (320, 0.95, 0.76, "asymmetric-sawtooth")}
HALF = 0.05  # half-width of the height window a partner's velocity is drawn from
DRAWS = 60  # draws per recorded collision


def simulate(bed, duration, seed):
    n, e, U0, wave = BEDS[bed]
    sim = relaxed_bed(n, 100.0, e, U0, wave, seed)
    rec = record_pair_collisions(sim, duration)
    Z, V, t = [], [], sim.time
    for k in range(1, int(duration / 0.05) + 1):
        sim.run(until=t + 0.05 * k, sync=False)
        Z.append(sim.positions()[:, 1] - 0.5)
        V.append(sim.velocities())
    Z, V = np.concatenate(Z), np.concatenate(V)
    order = np.argsort(Z)
    return rec, Z[order], V[order], e


def gain(v1, v2, k, e):
    G = np.sum((v1 - v2) * k, axis=1)
    J = 0.5 * (1.0 + e) * G[:, None] * k
    w1, w2 = v1 - J, v2 + J
    X = 0.5 * (w1[:, 0] ** 2 + w2[:, 0] ** 2 - v1[:, 0] ** 2 - v2[:, 0] ** 2)
    E = 0.5 * (np.sum(w1 ** 2 + w2 ** 2, axis=1) - np.sum(v1 ** 2 + v2 ** 2, axis=1))
    return G, X, E


def window_moments(Z, V, zs):
    """Per height: mean cx, cz, Tx, Tz, <cz'^3>, <cx'^2 cz'> of the samples within HALF."""
    lo, hi = np.searchsorted(Z, zs - HALF), np.searchsorted(Z, zs + HALF)
    cols = np.column_stack([V[:, 0], V[:, 1], V[:, 0] ** 2, V[:, 1] ** 2, V[:, 1] ** 3, V[:, 0] ** 2 * V[:, 1],
                            np.ones(len(Z))])
    c = np.vstack([np.zeros((1, cols.shape[1])), np.cumsum(cols, axis=0)])
    s = (c[hi] - c[lo]) / np.maximum(c[hi] - c[lo], 1e-300)[:, -1:]
    mx, mz = s[:, 0], s[:, 1]
    return mx, mz, s[:, 2] - mx ** 2, s[:, 3] - mz ** 2, s[:, 4], s[:, 5]  # third moments about zero (mean ~ 0)


def forms(rec, Z, V, e, rng):
    k = np.repeat(rec.k, DRAWS, axis=0)
    out = {}

    def draw(zs):
        lo, hi = np.searchsorted(Z, zs - HALF), np.searchsorted(Z, zs + HALF)
        return V[lo[:, None] + (rng.random((zs.size, DRAWS)) * (hi - lo)[:, None]).astype(int)]

    def measured(zs, how):
        c = draw(zs)
        if how == "no odd part":
            c = np.stack([c[..., 0], c[..., 1] * rng.choice([-1.0, 1.0], size=c.shape[:2])], -1)
        elif how == "marginals":
            c = np.stack([c[..., 0], draw(zs)[..., 1]], -1)
        return c.reshape(-1, 2)

    for how in ("measured", "no odd part", "marginals"):
        out[how] = gain(measured(rec.z1, how), measured(rec.z2, how), k, e) + (None,)
    gauss, weights = [], []
    for zs in (rec.z1, rec.z2):
        mx, mz, tx, tz, c3, c21 = window_moments(Z, V, zs)
        r = rng.standard_normal((zs.size, DRAWS, 2))
        ux, uz = r[..., 0].ravel(), r[..., 1].ravel()
        gauss.append(np.column_stack([np.repeat(mx, DRAWS) + np.repeat(np.sqrt(tx), DRAWS) * ux,
                                      np.repeat(mz, DRAWS) + np.repeat(np.sqrt(tz), DRAWS) * uz]))
        a, b = np.repeat(c3 / (6.0 * tz ** 1.5), DRAWS), np.repeat(c21 / (2.0 * tx * np.sqrt(tz)), DRAWS)
        weights.append(1.0 + a * (uz ** 3 - 3.0 * uz) + b * (ux * ux - 1.0) * uz)
    out["Gaussian"] = gain(gauss[0], gauss[1], k, e) + (None,)
    out["Grad"] = gain(gauss[0], gauss[1], k, e) + (weights[0] * weights[1],)
    return out


def share(form, select):
    """X/E of a chaos form over the selected collisions (weights G+ times Grad's factor, normalised per
    collision by the G+ total)."""
    G, X, E, extra = form
    w0 = np.clip(G, 0.0, None).reshape(-1, DRAWS)
    w = (w0 * (1.0 if extra is None else extra.reshape(-1, DRAWS))) / np.maximum(w0.sum(axis=1, keepdims=True), 1e-300)
    w, X, E = w[select], X.reshape(-1, DRAWS)[select], E.reshape(-1, DRAWS)[select]
    return float(np.sum(w * X) / np.sum(w * E))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bed", choices=list(BEDS), default="fig2")
    ap.add_argument("--duration", type=float, default=400.0)
    ap.add_argument("--seed", type=int, default=3)
    a = ap.parse_args()
    rec, Z, V, e = simulate(a.bed, a.duration, a.seed)
    _, X, E = gain(rec.v1, rec.v2, rec.k, e)
    zc = 0.5 * (rec.z1 + rec.z2)
    chaos = forms(rec, Z, V, e, np.random.default_rng(1))
    print(f"{a.bed}: {rec.t.size} collisions over {a.duration:g} time units")
    print("pair centre z | collisions | X/E recorded | " + " | ".join(chaos))
    edges = [0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, np.inf]
    for lo, hi in [*zip(edges[:-1], edges[1:]), (0.0, np.inf)]:
        sel = (zc >= lo) & (zc < hi)
        blocks = [X[b].sum() / E[b].sum() for b in np.array_split(np.nonzero(sel)[0], 20)]
        label = "column" if (lo, hi) == (0.0, np.inf) else f"{lo:g}-{hi:g}"
        print(f"{label} | {sel.sum()} | {X[sel].sum() / E[sel].sum():+.4f} +- {np.std(blocks) / np.sqrt(20):.4f} | "
              + " | ".join(f"{share(f, sel):+.4f}" for f in chaos.values()))


if __name__ == "__main__":
    main()
