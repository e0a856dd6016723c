"""Throughput of the event-driven engine in the periodic box (elastic unless --e < 1).

Prints one JSON object as its last line: collisions (pair), events (all kinds), cpu_seconds,
collisions_per_cpu_second, bytes_per_disk (engine arrays), and the parameters.
Usage: python benchmarks/bench_engine.py --N 10000 --phi 0.3 --seconds 5
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # idle BLAS threads would be billed as CPU time

import argparse
import json
import time

from vibrobed.simulation import Simulation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--N", type=int, default=10_000, help="number of disks")
    ap.add_argument("--phi", type=float, default=0.3, help="area fraction")
    ap.add_argument("--e", type=float, default=1.0, help="restitution (1 = elastic)")
    ap.add_argument("--seconds", type=float, default=5.0, help="CPU seconds to measure")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()

    sim = Simulation({"system": {"kind": "box", "n_disks": a.N, "phi": a.phi},
                      "physics": {"e": a.e, "tc": 1e-6 if a.e < 1 else 0.0}, "run": {"seed": a.seed}})
    sim.run(collisions=5 * a.N)  # melt the lattice: not timed
    c0 = sim.counters()
    chunk = max(200_000, 10 * a.N)
    t0 = time.process_time()
    while time.process_time() - t0 < a.seconds:
        sim.run(collisions=chunk)
    cpu = time.process_time() - t0
    c1 = sim.counters()
    pairs = c1["pair"] - c0["pair"]
    out = {
        "benchmark": "engine-box",
        "N": a.N,
        "phi": a.phi,
        "e": a.e,
        "collisions": pairs,
        "events": c1["events"] - c0["events"],
        "events_by_kind": {k: c1[k] - c0[k] for k in ("pair", "cross", "check")},
        "cpu_seconds": cpu,
        "collisions_per_cpu_second": pairs / cpu,
        "bytes_per_disk": sim.engine.bytes / a.N,
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
