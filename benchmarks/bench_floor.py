"""Cost of one disk-floor contact prediction, per waveform (prints one JSON object, last line).

Disk states are drawn as in a vibrated bed (U0 = 1, A = 0.01, g = 1, T ~ 1): half are in flight
(bottom a random height above the floor, Gaussian vertical velocity), half have just bounced off the
floor (at the surface, leaving with restitution 0.9). The predictions run in one C++ loop
(`floor_contact_time_batch`), so the time is the search itself, not Python call overhead.

    python benchmarks/bench_floor.py [--calls 400000] [--amplitude 0.01] [--repeats 5]
"""

import argparse
import json
import time

import numpy as np

from vibrobed import _engine

WAVEFORMS = ["static", "symmetric-sawtooth", "asymmetric-sawtooth", "sine"]
RADIUS = 0.5


def disk_states(f, n, g, rng):
    t0 = rng.uniform(0.0, 1000.0, n)
    hw = f.heights(t0)
    vw = f.velocities(t0)
    flight = rng.random(n) < 0.5
    y0 = np.where(flight, RADIUS + hw + rng.exponential(2.0, n), RADIUS + hw)
    vy_flight = rng.normal(0.0, 1.0, n)
    incoming = vw - np.abs(rng.normal(0.0, 1.0, n)) - 1e-3
    vy_after = 1.9 * vw - 0.9 * incoming  # (1 + e_w) vw - e_w vy with e_w = 0.9
    vy = np.where(flight, vy_flight, vy_after)
    return t0, y0, vy


def bench(kind, calls, amplitude, repeats, g=1.0, seed=1):
    f = _engine.FloorMotion(kind, 1.0, amplitude)
    rng = np.random.default_rng(seed)
    t0, y0, vy = disk_states(f, calls, g, rng)
    _engine.floor_contact_time_batch(f, t0[:1000], y0[:1000], vy[:1000], g, RADIUS)  # warm up
    best = np.inf
    for _ in range(repeats):
        start = time.process_time()
        out = _engine.floor_contact_time_batch(f, t0, y0, vy, g, RADIUS)
        best = min(best, time.process_time() - start)
    steps = [_engine.floor_contact_search(f, t0[i], y0[i], vy[i], g, RADIUS)[1] for i in range(2000)]
    return {
        "calls": int(calls),
        "seconds": float(best),
        "ns_per_call": float(best / calls * 1e9),
        "mean_steps": float(np.mean(steps)),
        "max_steps": int(np.max(steps)),
        "contacts_found": int(np.isfinite(out).sum()),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=400_000)
    parser.add_argument("--amplitude", type=float, default=0.01)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    result = {"amplitude": args.amplitude, "U0": 1.0, "g": 1.0, "timer": "process_time, best of repeats"}
    for kind in WAVEFORMS:
        result[kind] = bench(kind, args.calls, args.amplitude, args.repeats)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
