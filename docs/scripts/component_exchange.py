"""The horizontal component's collisional gain in simulated dense beds against Enskog's for Gaussian
velocities on each bed's own measured profile: the table of docs/validation.md, section 9.

    python docs/scripts/component_exchange.py [--duration 500] [--seed 5] [--beds fig1 fig2 ...]

Each bed is simulated here (300-320 disks, width 100, A = 0.01, tc = 1e-5; 200 time units of
relaxation), since the measurement needs the velocities every 0.002 time units
(vibrobed.analysis.exchange).  Columns: the measured input S (= D in a steady bed); the gain of the
floor layer, int_0^sigma Px dz, measured and from the three forms of gaussian_enskog_production, and
the column's total int Px dz (zero in a steady bed: the floor gives cx nothing), both as fractions
of S.  (The gain of the contact layer alone, centres within 0.05 sigma of the floor, holds ~2 disks
at a time: over 500 time units its noise is ~0.1, too much to tabulate.)
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "validation"))
from bed_helpers import relaxed_bed  # noqa: E402

from vibrobed.analysis import engine_counters  # noqa: E402
from vibrobed.analysis.exchange import gaussian_enskog_production, measure_component_balance  # noqa: E402

FIG2_E = 0.9055035818640249
BEDS = {  # name: (disks, e, U0, waveform); Fig. 1 is the dilute contrast (bins of sigma/4: h ~ 100 sigma)
    "fig1": (300, FIG2_E, 6.0, "symmetric-sawtooth"),
    "fig2": (300, FIG2_E, 1.0, "symmetric-sawtooth"),
    "central sym U0=0.651": (320, 0.95, 0.651, "symmetric-sawtooth"),
    "central sym U0=1.24": (320, 0.95, 1.24, "symmetric-sawtooth"),
    "central asym U0=0.76": (320, 0.95, 0.76, "asymmetric-sawtooth"),
    "central asym U0=1.49": (320, 0.95, 1.49, "asymmetric-sawtooth"),
}
WIDTH, LAYER = 100.0, 1.0


def measure(name, duration, seed):
    n_disks, e, U0, wave = BEDS[name]
    sim = relaxed_bed(n_disks, WIDTH, e, U0, wave, seed)
    start = engine_counters(sim.counters(), sim.accumulators(), drag=False)
    bal = measure_component_balance(sim, duration, dz=0.25 if name == "fig1" else 0.025)
    end = engine_counters(sim.counters(), sim.accumulators(), drag=False)
    S = (end["energy_in_floor"] - start["energy_in_floor"]) / (duration * WIDTH)
    return bal, S, gaussian_enskog_production(bal, e, grad=True)


def table(duration, seed, names=tuple(BEDS)) -> str:
    rows = ["| bed | S (= D) | floor layer, int_0^1 Px / S: sim | local | scaled (R) | nonlocal | nonlocal Grad "
            "| column, int Px / S: sim | local | scaled (R) | nonlocal | nonlocal Grad |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    forms = ("local", "scaled", "nonlocal", "grad")
    for name in names:
        bal, S, th = measure(name, duration, seed)
        k = int(round(LAYER / bal.dz))
        layer = [np.sum(bal.Px[:k])] + [np.sum(th[f][:k]) for f in forms]
        total = [np.sum(bal.Px)] + [np.sum(th[f]) for f in forms]
        rows.append(f"| {name} | {S:.4g} | " + " | ".join(f"{v * bal.dz / S:+.3f}" for v in layer + total) + " |")
        print(rows[-1], file=sys.stderr, flush=True)
    return "\n".join(rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=500.0)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--beds", nargs="*", choices=list(BEDS), default=list(BEDS))
    a = ap.parse_args()
    print(table(a.duration, a.seed, a.beds))


if __name__ == "__main__":
    main()
