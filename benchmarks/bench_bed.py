"""Throughput of the vibrated bed against the periodic box, measured back to back.

The bed is McNamara & Luding's central set (N = 3.2 layers, sigma = 1, g = 1, e = 0.95), e_w = 1,
TC model tc = 1e-5, symmetric sawtooth floor (U0, A), run the way `run_config` runs it: samples
every 1 time unit (no resync), synchronisation (restart) points every 10. The box reference is
elastic, same number of disks, area fraction --box-phi. Last line: one JSON object.
Usage: python benchmarks/bench_bed.py --disks 3200 --seconds 5
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # idle BLAS threads would be billed as CPU time

import argparse
import json
import time

from vibrobed.simulation import Simulation


def measure(sim: Simulation, seconds: float, dt: float, sync_every: int) -> dict:
    c0 = sim.counters()
    t0 = time.process_time()
    k = 0
    while time.process_time() - t0 < seconds:
        k += 1
        sim.run(until=sim.time + dt, sync=(k % sync_every == 0))
    cpu = time.process_time() - t0
    c1 = sim.counters()
    return {"collisions": c1["pair"] - c0["pair"], "events": c1["events"] - c0["events"],
            "events_by_kind": {key: c1[key] - c0[key] for key in ("pair", "floor", "cross", "check")},
            "cpu_seconds": cpu, "collisions_per_cpu_second": (c1["pair"] - c0["pair"]) / cpu}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--disks", type=int, default=3200)
    ap.add_argument("--layers", type=float, default=3.2, help="N sigma: disks per unit width")
    ap.add_argument("--U0", type=float, default=1.0)
    ap.add_argument("--amplitude", type=float, default=0.01)
    ap.add_argument("--box-phi", type=float, default=0.3)
    ap.add_argument("--seconds", type=float, default=5.0)
    a = ap.parse_args()

    bed = Simulation({
        "system": {"kind": "bed", "n_disks": a.disks, "width": a.disks / a.layers},
        "physics": {"e": 0.95, "e_wall": 1.0, "tc": 1e-5, "g": 1.0, "T": a.U0**2},
        "drive": {"waveform": "symmetric-sawtooth", "U0": a.U0, "amplitude": a.amplitude},
    })
    bed.run(until=50.0)  # fluidise: not timed
    box = Simulation({"system": {"kind": "box", "n_disks": a.disks, "phi": a.box_phi}})
    box.run(collisions=5 * a.disks)
    # Interleave short rounds of bed and box so that both see the same load of the shared
    # machine; report totals and the median of the per-round ratios.
    rounds = max(1, int(round(a.seconds)))
    bed_rounds, box_rounds = [], []
    for _ in range(rounds):
        bed_rounds.append(measure(bed, a.seconds / rounds, 1.0, 10))
        box_rounds.append(measure(box, a.seconds / rounds, 1.0, 10))
    b = {key: sum(r[key] for r in bed_rounds) for key in ("collisions", "events", "cpu_seconds")}
    b["events_by_kind"] = {k: sum(r["events_by_kind"][k] for r in bed_rounds) for k in bed_rounds[0]["events_by_kind"]}
    b["collisions_per_cpu_second"] = b["collisions"] / b["cpu_seconds"]
    box_rate = sum(r["collisions"] for r in box_rounds) / sum(r["cpu_seconds"] for r in box_rounds)
    ratios = sorted(x["collisions_per_cpu_second"] / y["collisions_per_cpu_second"] for x, y in zip(bed_rounds, box_rounds))
    bx = {"collisions_per_cpu_second": box_rate}
    out = {"benchmark": "engine-bed", "n_disks": a.disks, "layers": a.layers, "U0": a.U0, "amplitude": a.amplitude,
           **b, "box_phi": a.box_phi, "box_collisions_per_cpu_second": bx["collisions_per_cpu_second"],
           "bed_over_box": b["collisions_per_cpu_second"] / bx["collisions_per_cpu_second"],
           "bed_over_box_median_round": ratios[len(ratios) // 2],
           "bytes_per_disk": bed.engine.bytes / a.disks}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
