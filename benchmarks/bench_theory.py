"""Speed of the theory solver.  Prints one JSON object as its last line:

seconds_per_solve  median wall time of one dense solve() (central set, U0 over the fluid range)
family_seconds     median wall time of the Fig. 4 family: 7 McNamara-Luding sets x 200 U0 points
"""

from __future__ import annotations

import json
import platform
import statistics
import time

import numpy as np

from vibrobed.theory import CENTRAL, family, solve, u0_grid


def time_solves(repeats: int = 5) -> float:
    p = {k: CENTRAL[k] for k in ("N", "g", "e")}
    U0 = u0_grid(CENTRAL, 200)
    solve(**p, U0=float(U0[50]))  # warm the caches (tables per closure)
    times = []
    for _ in range(repeats):
        for u in U0:
            t = time.perf_counter()
            solve(**p, U0=float(u))
            times.append(time.perf_counter() - t)
    return statistics.median(times)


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
    per_solve = time_solves()
    fam = time_family()
    print(f"median dense solve: {per_solve * 1e3:.3f} ms (target < 0.3 ms)")
    print(f"Fig. 4 family (7 x 200): {fam * 1e3:.1f} ms (target < 500 ms)")
    print(json.dumps({
        "benchmark": "theory",
        "seconds_per_solve": per_solve,
        "family_seconds": fam,
        "family_points": 1400,
        "numpy": np.__version__,
        "python": platform.python_version(),
    }))


if __name__ == "__main__":
    main()
