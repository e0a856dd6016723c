"""Helpers for the bed validation tests: run a seeded bed and time-average it.

`run_bed` builds a `Simulation` for a bed, advances it sample by sample, feeds every sample to a
`BedAccumulator` (exact area-fraction profiles, T(z), block errors, S/D rates) and returns the
accumulator's summary and profiles together with the engine's invariant check at the end.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from vibrobed.analysis import BedAccumulator, default_z_edges, engine_counters
from vibrobed.simulation import Simulation


@dataclass(frozen=True)
class BedRun:
    summary: dict
    profiles: dict
    timeseries: dict
    invariants: list
    config: dict
    cpu_seconds: float
    energy_drift: float
    coarse_edges: np.ndarray | None = None
    coarse_counts: np.ndarray | None = None  # (measured samples, bins): disk centres per coarse bin


def bed_config(n_disks, width, e, U0, amplitude, *, g=1.0, e_wall=1.0, tc=0.0, T_init=None,
               waveform="symmetric-sawtooth", seed=1, mu=0.0):
    return {
        "system": {"kind": "bed", "n_disks": int(n_disks), "width": float(width)},
        "physics": {"e": float(e), "e_wall": float(e_wall), "tc": float(tc), "g": float(g),
                    "T": float(T_init if T_init is not None else 1.0), "mu": float(mu)},
        "drive": {"waveform": waveform, "U0": float(U0), "amplitude": float(amplitude)},
        "run": {"seed": int(seed)},
    }


def relaxed_bed(n_disks, width, e, U0, waveform, seed, *, amplitude=0.01, relax=200.0) -> Simulation:
    """The docs scripts' bed (docs/scripts/*.py): TC-model threshold 1e-5, started at T = 3 U0^2 and run
    `relax` time units (not synchronised: the event-by-event recorders go on from the last event)."""
    sim = Simulation(bed_config(n_disks, width, e, U0, amplitude, tc=1e-5, T_init=3.0 * U0 * U0,
                                waveform=waveform, seed=seed))
    sim.run(until=relax, sync=False)
    return sim


def dense_theory_at_temperature(N, T, closure="paper", g=1.0):
    """The dense theory's state (hydrostatic profile with the closure's EOS) at temperature T.

    The profile depends on N, g, T0 and the closure only; solve() fixes T0 by the energy
    balance, so pick the <U^2> that gives T0 = T (e is then immaterial)."""
    from scipy.optimize import brentq

    from vibrobed.theory import admissible_range, solve

    lo = 1e-9 if closure == "ideal" else admissible_range(N, g, 0.95, closure=closure)["U2_min"] * (1 + 1e-6)
    U2 = brentq(lambda u2: solve(N, g, 0.95, U2=u2, closure=closure).T0 - T, lo, 1e4, xtol=1e-14, rtol=1e-14)
    return solve(N, g, 0.95, U2=U2, closure=closure)


def run_elastic_bed(seed, g=1.0):
    """docs/validation.md section 0: 300 disks on width 100 (N sigma = 3), e = e_w = 1, a static floor:
    an equilibrium hard-disk gas under gravity (settles at T = 3.28, nu(0) = 0.72; ~2 CPU-s)."""
    cfg = {"system": {"kind": "bed", "n_disks": 300, "width": 100.0},
           "physics": {"e": 1.0, "e_wall": 1.0, "tc": 0.0, "T": 7.0, "g": g},
           "drive": {"waveform": "static"}, "run": {"seed": seed}}
    return run_bed(cfg, equilibrate=50.0, duration=2000.0, sample_every=0.5, z_max=60.0)


def run_bed(config, *, equilibrate, duration, sample_every, z_max, dz=None, n_blocks=16, coarse_edges=None):
    """Run `config` for equilibrate + duration, sampling every `sample_every` after t = 0.

    Samples before `equilibrate` enter only the time series; the accumulator's measurement
    window starts at `equilibrate`. Runs between samples without the sync rebuild (the
    observables at a sample time are exact either way). With `coarse_edges`, the number of
    disk centres in each coarse bin is also kept per measured sample (for fits with block errors).
    """
    cpu0 = time.process_time()
    sim = Simulation(config)
    c = sim.config
    sigma, g = c.physics.sigma, c.physics.g
    d = c.drive_or_default
    acc = BedAccumulator(
        sim.n_disks, sim.width, sigma, g, c.physics.e, d.U0,
        z_edges=default_z_edges(sigma, z_max, d.amplitude, dz=dz),
        measure_from=equilibrate, n_blocks=n_blocks,
    )
    n_samples = int(round((equilibrate + duration) / sample_every))
    start = sim.snapshot()
    coarse = []
    for k in range(1, n_samples + 1):
        t = k * sample_every
        sim.run(until=t, sync=False)
        z = sim.positions()[:, 1] - 0.5 * sigma
        acc.add_sample(t, z, sim.velocities(), engine_counters(sim.counters(), sim.accumulators(),
                                                               drag=c.physics.mu > 0))
        if coarse_edges is not None and t > equilibrate + 1e-9:
            coarse.append(np.histogram(z, coarse_edges)[0])
    sim.run(until=sim.time, sync=True)  # rebuild the queue so the invariant check sees a clean state
    return BedRun(
        summary=acc.summary(), profiles=acc.profiles(), timeseries=acc.timeseries(),
        invariants=sim.check_invariants(), config=config, cpu_seconds=time.process_time() - cpu0,
        energy_drift=sim.energy_drift(start),
        coarse_edges=None if coarse_edges is None else np.asarray(coarse_edges, dtype=float),
        coarse_counts=None if coarse_edges is None else np.array(coarse),
    )


def _exp_slope(edges, counts):
    """Slope of ln(counts) against bin centre, weighted by Poisson counts.

    For equal-width bins the bin integrals of exp(-z/L) form an exact geometric sequence, so the
    slope of the fit is -1/L without any binning correction."""
    ok = counts > 0
    zc = 0.5 * (edges[:-1] + edges[1:])
    slope, _ = np.polyfit(zc[ok], np.log(counts[ok]), 1, w=np.sqrt(counts[ok]))
    return slope


def decay_length(run: BedRun, n_blocks: int = 16) -> tuple[float, float]:
    """Exponential decay length of the centre density over the coarse bins, with a block error
    (fits of `n_blocks` consecutive blocks of samples: samples are correlated, Poisson is not enough)."""
    edges, c = run.coarse_edges, run.coarse_counts
    L = -1.0 / _exp_slope(edges, c.sum(axis=0))
    blocks = [-1.0 / _exp_slope(edges, b.sum(axis=0)) for b in np.array_split(c, n_blocks)]
    return float(L), float(np.std(blocks, ddof=1) / math.sqrt(n_blocks))
