"""Speed of the theory solver.  Prints one JSON object as its last line:

seconds_per_solve      median wall time of one dense solve() (central set, the 200 U0 of its Fig. 4 curve)
cpu_seconds_per_solve  mean process CPU time per solve over one pass of the same 200 states
family_seconds         median wall time of the Fig. 4 family: 7 McNamara-Luding sets x 200 U0 points
load_average           1-minute load average when the benchmark started (the machine is shared)
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import time

import numpy as np

from vibrobed.theory import CENTRAL, family, solve, u0_grid


def time_solves(repeats: int = 5) -> tuple[float, float]:
    p = {k: CENTRAL[k] for k in ("N", "g", "e")}
    U0 = [float(u) for u in u0_grid(CENTRAL, 200)]
    solve(**p, U0=U0[50])  # warm the caches (tables per closure)
    wall = []
    for _ in range(repeats):
        for u in U0:
            t = time.perf_counter()
            solve(**p, U0=u)
            wall.append(time.perf_counter() - t)
    c = time.process_time()  # process_time ticks coarsely: time a whole pass
    for u in U0:
        solve(**p, U0=u)
    cpu_pass = (time.process_time() - c) / len(U0)
    return statistics.median(wall), cpu_pass


def time_family(repeats: int = 7) -> float:
    family(n=200)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        df = family(n=200)
        times.append(time.perf_counter() - t)
    assert len(df) == 7 * 200 and bool(df.feasible.all())
    return statistics.median(times)


def main() -> None:
    load = os.getloadavg()[0]
    per_solve, cpu_per_solve = time_solves()
    fam = time_family()
    print(f"median dense solve: {per_solve * 1e3:.3f} ms (target < 0.3 ms)")
    print(f"Fig. 4 family (7 x 200): {fam * 1e3:.1f} ms (target < 500 ms)")
    print(json.dumps({
        "benchmark": "theory",
        "seconds_per_solve": per_solve,
        "cpu_seconds_per_solve": cpu_per_solve,
        "family_seconds": fam,
        "load_average": load,
        "family_points": 1400,
        "numpy": np.__version__,
        "python": platform.python_version(),
    }))


if __name__ == "__main__":
    main()
