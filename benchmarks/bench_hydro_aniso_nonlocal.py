"""Speed of model `hydro-aniso` with collisions="nonlocal" (Enskog's collisions between heights, a
fixed point of collocations).  Prints one JSON object.

    python benchmarks/bench_hydro_aniso_nonlocal.py [--repeat 1] [--states fig2 central-0.651 ...]
                                                    [--collisions nonlocal | nonlocal-grad]

Per state (symmetric sawtooth unless named): cpu_seconds (median CPU time of one nonlocal solve, the
local solve it starts from included; the machine is shared, CPU time is the steadier number),
wall_seconds, local_cpu_seconds (the same state with local collisions), collocations (the solution's
nonlocal_iterations), and T, h, Cpp, Tx, Ty.  After a warm-up solve at Fig. 2 with the same
collisions (it imports scipy, builds the floor tables and the nonlocal grids' first-call caches), so
that the per-state numbers are steady-state costs.  States: Fig. 2 (N sigma = 3), the McNamara-Luding central set (N = 3.2, e = 0.95) at
U0 = 0.651, 1.68, 2.31 and its asymmetric sawtooth at U0 = 0.36, the tall eps = 0.03 bed
(h ~ 1200 sigma).  --collisions nonlocal-grad times Grad's heat-flux velocities in the same
collisions instead (0.7-1.4 s CPU per state on 2 cores at load ~3.6; 1.9-4.5 s before its kernel
was C++).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

from vibrobed.theory import solve

CENTRAL = dict(N=3.2, g=1.0, e=0.95)
STATES = {
    "fig2": dict(N=3.0, g=1.0, e=0.9055035818640249, U0=1.0),
    "central-0.651": dict(CENTRAL, U0=0.651),
    "central-1.68": dict(CENTRAL, U0=1.68),
    "central-2.31": dict(CENTRAL, U0=2.31),
    "central-asym-0.36": dict(CENTRAL, U0=0.36, drive="asymmetric-sawtooth"),
    "eps-0.03": dict(N=3.0, g=1.0, e=0.9909559393216522, U0=6.0),
}


def _timed(kw):
    t, c = time.perf_counter(), time.process_time()
    s = solve(**kw, model="hydro-aniso")
    return s, time.perf_counter() - t, time.process_time() - c


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--states", nargs="+", default=list(STATES), choices=list(STATES))
    ap.add_argument("--collisions", choices=("nonlocal", "nonlocal-grad"), default="nonlocal")
    args = ap.parse_args()
    # warm-up with the timed collisions: scipy's import, the floor tables, the nonlocal first-call set-up
    solve(**STATES["fig2"], model="hydro-aniso", collisions=args.collisions)
    out = {"collisions": args.collisions, "states": {}}
    for name in args.states:
        kw = STATES[name]
        local = [_timed(kw)[2] for _ in range(args.repeat)]
        runs = [_timed(dict(kw, collisions=args.collisions)) for _ in range(args.repeat)]
        s = runs[-1][0]
        out["states"][name] = {
            "cpu_seconds": statistics.median(r[2] for r in runs),
            "wall_seconds": statistics.median(r[1] for r in runs),
            "local_cpu_seconds": statistics.median(local),
            "collocations": s.nonlocal_iterations,
            "T": s.T, "h": s.h, "Cpp": s.Cpp, "Tx": s.Tx, "Ty": s.Ty,
        }
    cpus = [v["cpu_seconds"] for v in out["states"].values()]
    out["median_cpu_seconds"] = statistics.median(cpus)
    out["cpu_count"] = os.cpu_count()
    out["load_average_1min"] = os.getloadavg()[0]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
