"""Speed of model `hydro-aniso` (one steady two-temperature state per solve).  Prints one JSON object.

    python benchmarks/bench_hydro_aniso.py [--repeat 5]

seconds_per_solve: median wall time of one solve (the paper's Fig. 1 and Fig. 2 beds, the
McNamara-Luding central set at U0 = 1 and 3, the eps = 0.03 bed at N sigma = 3, U0 = 6), after a
first solve that imports scipy; by top (navier-stokes, knudsen) and the CPU time beside it (the
machine is shared: CPU time is the steadier number).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

from vibrobed.theory import solve

STATES = [
    dict(N=3.0, g=1.0, e=0.905504, U0=6.0),
    dict(N=3.0, g=1.0, e=0.905504, U0=1.0),
    dict(N=3.2, g=1.0, e=0.95, U0=1.0),
    dict(N=3.2, g=1.0, e=0.95, U0=3.0),
    dict(N=3.0, g=1.0, e=0.990956, U0=6.0),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    solve(**STATES[0], model="hydro-aniso")  # imports scipy
    wall, cpu = [], []
    per_top, cpu_per_top = {}, {}
    for top in ("navier-stokes", "knudsen"):
        times, cpus = [], []
        for _ in range(args.repeat):
            for kw in STATES:
                t, c = time.perf_counter(), time.process_time()
                solve(**kw, model="hydro-aniso", top=top)
                times.append(time.perf_counter() - t)
                cpus.append(time.process_time() - c)
        per_top[top], cpu_per_top[top] = statistics.median(times), statistics.median(cpus)
        wall += times
        cpu += cpus
    print(json.dumps({
        "seconds_per_solve": statistics.median(wall),
        "cpu_seconds_per_solve": statistics.median(cpu),
        "seconds_per_solve_by_top": per_top,
        "cpu_seconds_per_solve_by_top": cpu_per_top,
        "solves": len(wall),
        "load_average": os.getloadavg()[0],
    }))


if __name__ == "__main__":
    main()
