"""Our own simulation points for the paper's figures: which beds to run, and what they give.

A `Plan` says how big and how long the beds are (presets: `smoke` for tests, `quick`, `full`).
`plan_points(plan, table)` turns it into sweep points (`vibrobed.sweep.Point`):

- Fig. 2 (and Fig. 1): the caption's bed, N sigma = 3, g = 1, e from epsilon = 0.3 through the
  low-density relation (figN.parameters()), U0 = 1 (Fig. 2) or 6 (Fig. 1); the profile nu(z) of
  disk *centres* (the theory's density) in bins of `profile_dz` with block errors.
- Fig. 5: McNamara-Luding sets (central set + variants) at U0 chosen so that the dense theory's
  x = 2(h-h0)/sigma takes the plan's target values; each point gives Cpp and x with errors.
- Fig. 3 needs viscous drag, which the engine does not have (physics.mu > 0 is rejected): it
  stays theory-only, as in the paper (whose simulations are for inelastic collisions only).

Durations are counted in energy-relaxation times of the low-density theory,
tau = 2 T0^(1/2) / (sqrt(pi) (1-e^2) N g) (the time the bed takes to dissipate its kinetic
energy), evaluated at the dense theory's T0: the statistics of a point then depend on the plan,
not on how hot its bed is. Every bed starts at T = T0 and has its own fixed seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from vibrobed.sweep import Point
from vibrobed.theory import MCNAMARA_LUDING_SETS, solve

__all__ = ["Plan", "PLANS", "plan_points", "ml_bed_disks", "relaxation_time", "profile_points",
           "mcnamara_luding_points", "profile_comparison", "THEORY_ONLY"]

#: figures without simulation points, and why
THEORY_ONLY = {
    "fig3": "theory only: viscous drag is not simulated (the engine rejects physics.mu > 0); "
            "the paper's simulations are for inelastic collisions only, too",
    "fig4": "theory only, as in the paper (the simulation points are in Fig. 5)",
}


@dataclass(frozen=True)
class Plan:
    """Sizes and durations of the simulation stage (durations in relaxation times tau)."""

    name: str
    profile_disks: int = 300  # Fig. 2 bed (N sigma = 3, width n/3)
    profile_tau: float = 600.0
    fig1: bool = True
    fig1_disks: int = 300
    fig1_tau: float = 300.0
    ml_disks: int = 320  # disks per McNamara-Luding bed (width n/N)
    # ... or more, so that every bed is at least this wide (sigma): narrow beds of many layers
    # are biased (N = 16, width 60: Cpp 4-5% off, T up to 10%, against widths 240 and 960)
    ml_min_width: float = 0.0
    ml_tau: float = 150.0
    # (set, target dense-theory x values): the central set densely, variants at a few x
    ml: tuple = (("central", (2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0, 256.0)),
                 ("N+", (8.0, 32.0, 128.0)), ("N-", (4.0, 16.0, 64.0)), ("g+", (4.0, 16.0, 64.0)),
                 ("g-", (4.0, 16.0, 64.0)), ("e+", (4.0, 16.0, 64.0)), ("e-", (4.0, 16.0, 64.0, 256.0)))
    equilibrate_tau: float = 30.0
    samples_per_tau: float = 4.0
    seed: int = 1

    def __post_init__(self):
        for name in ("profile_disks", "fig1_disks", "ml_disks"):
            if int(getattr(self, name)) < 2:
                raise ValueError(f"{name}: need at least 2 disks, got {getattr(self, name)}")
        for name in ("profile_tau", "fig1_tau", "ml_tau", "equilibrate_tau", "samples_per_tau"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)}")
        if not (math.isfinite(self.ml_min_width) and self.ml_min_width >= 0):
            raise ValueError(f"ml_min_width: must be a finite width >= 0, got {self.ml_min_width}")
        unknown = [s for s, _ in self.ml if s not in MCNAMARA_LUDING_SETS]
        if unknown:
            raise ValueError(f"ml: unknown sets {unknown}; known {list(MCNAMARA_LUDING_SETS)}")


PLANS = {
    # seconds: checks the pipeline end to end; its points are not statistics
    "smoke": Plan("smoke", profile_disks=45, profile_tau=30.0, fig1_disks=45, fig1_tau=20.0, ml_disks=48,
                  ml_tau=15.0, ml=(("central", (4.0, 40.0)),), equilibrate_tau=5.0, samples_per_tau=2.0),
    # about a minute or two on two cores: every set, the central one at eight x
    "quick": Plan("quick"),
    # publication statistics: 3-5x wider beds (N+ 12x: 240 sigma), 4-7x longer windows, all seven
    # sets at ten x each
    "full": Plan("full", profile_disks=1500, profile_tau=4000.0, fig1_disks=1500, fig1_tau=2000.0, ml_disks=960,
                 ml_min_width=240.0, ml_tau=600.0,
                 ml=tuple((label, (1.7, 2.5, 4.0, 7.0, 12.0, 20.0, 35.0, 64.0, 128.0, 256.0))
                          for label in MCNAMARA_LUDING_SETS)),
}


def relaxation_time(T0: float, N: float, g: float, e: float) -> float:
    return 2.0 * math.sqrt(T0) / (math.sqrt(math.pi) * (1.0 - e * e) * N * g)


def _bed(n_disks: int, N: float, g: float, e: float, U0: float, T0: float, tau: float, measure_tau: float,
         plan: Plan) -> dict:
    every = tau / plan.samples_per_tau
    eq = plan.equilibrate_tau * tau
    dur = measure_tau * tau
    return {
        "system": {"kind": "bed", "n_disks": int(n_disks), "width": float(n_disks / N)},
        # the TC model guards the densest beds against inelastic collapse; it changes nothing
        # measurable when collisions are further apart than tc
        "physics": {"sigma": 1.0, "g": float(g), "e": float(e), "e_wall": 1.0, "tc": 1e-5, "T": float(T0)},
        # A << T/g: the theory's limit of a small floor displacement
        "drive": {"waveform": "symmetric-sawtooth", "U0": float(U0), "amplitude": float(min(0.01, 0.005 * T0 / g))},
        "run": {"seed": int(plan.seed), "equilibrate": float(eq), "duration": float(dur), "sample_every": float(every),
                "checkpoint_every": float(25.0 * every)},
        "output": {"frame_every": float(eq + dur)},  # first and last frames only: the points need the averages
    }


def _profile_point(name: str, params: dict, n_disks: int, measure_tau: float, plan: Plan) -> Point:
    th = solve(**params)
    tau = relaxation_time(th.T0, params["N"], params["g"], params["e"])
    cfg = _bed(n_disks, params["N"], params["g"], params["e"], params["U0"], th.T0, tau, measure_tau, plan)
    # ~70 bins over the plotted height (0.6 of the theory's z_max); the whole profile is kept
    dz = 0.25 if th.decay_length < 10 else round(th.decay_length / 25.0, 1)
    return Point(name, cfg, {"profile_dz": dz, "profile_z_max": float(2.0 * th.z_max)})


def _u0_for_x(table: pd.DataFrame, label: str, x: float) -> float | None:
    """U0 at which the set's dense-theory x equals `x` (log-log interpolation of the family table)."""
    d = table[(table["set"] == label) & table["feasible"] & (table["x"] > 0)].sort_values("U0")
    if d.empty or not (d["x"].min() <= x <= d["x"].max()):
        return None
    return float(np.exp(np.interp(np.log(x), np.log(d["x"].to_numpy()), np.log(d["U0"].to_numpy()))))


def ml_point_name(label: str, x: float) -> str:
    return f"fig5/{label}/x={x:g}"


def ml_bed_disks(plan: Plan, N: float) -> int:
    """Disks in a McNamara-Luding bed of N disks per unit width: ml_disks, or enough for ml_min_width."""
    return max(plan.ml_disks, math.ceil(N * plan.ml_min_width))


def plan_points(plan: Plan, table: pd.DataFrame | None = None) -> list[Point]:
    """The sweep points of a plan; `table` is theory.family() (computed when not given)."""
    from . import fig1, fig2

    pts = [_profile_point("fig2", fig2.parameters(), plan.profile_disks, plan.profile_tau, plan)]
    if plan.fig1:
        pts.append(_profile_point("fig1", fig1.parameters(), plan.fig1_disks, plan.fig1_tau, plan))
    if table is None:
        from vibrobed.theory import family

        table = family(n=200)
    for label, xs in plan.ml:
        p = MCNAMARA_LUDING_SETS[label]
        for x in xs:
            U0 = _u0_for_x(table, label, x)
            if U0 is None:
                continue  # below the coldest admissible bed of this set
            th = solve(p["N"], p["g"], p["e"], U0, sigma=p["sigma"])
            tau = relaxation_time(th.T0, p["N"], p["g"], p["e"])
            cfg = _bed(ml_bed_disks(plan, p["N"]), p["N"], p["g"], p["e"], U0, th.T0, tau, plan.ml_tau, plan)
            pts.append(Point(ml_point_name(label, x), cfg, {"profiles": False}))
    return pts


# ----------------------------------------------------------------------------------- results -> points
def profile_points(result: dict) -> pd.DataFrame:
    """Columns z, nu, nu_err (centre density: the theory's nu) and the rest of the profile, z > 0."""
    p = pd.DataFrame(result["profiles"]).astype(float)
    p = p[p["z_hi"] > 0.0].reset_index(drop=True)
    out = pd.DataFrame({"z": p["z"], "nu": p["nu_centre"], "nu_err": p["nu_centre_err"],
                        "z_lo": p["z_lo"], "z_hi": p["z_hi"], "nu_area": p["nu"], "nu_area_err": p["nu_err"],
                        "T": p["T"], "T_err": p["T_err"]})
    return out


def profile_comparison(points: pd.DataFrame, summary: dict, dense, dilute, z_from: float = 1.0,
                       z_to: float | None = None) -> dict:
    """How the simulated bed compares with the two theories: T, h, and the relative L2 distance of
    the profile over z_from < z < z_to (default: 0.6 of the dense theory's z_max, the plotted range)."""
    z_to = 0.6 * dense.z_max if z_to is None else z_to
    sel = points[(points["z_lo"] >= z_from) & (points["z_hi"] <= z_to)]
    z, nu = sel["z"].to_numpy(), sel["nu"].to_numpy()
    norm = float(np.sqrt(np.sum(nu**2)))

    def dist(th):
        return float(np.sqrt(np.sum((th.profile(z) - nu) ** 2)) / norm) if norm > 0 else float("nan")

    return {
        "T": summary["T"], "T_err": summary["T_err"], "T0_dense": dense.T0, "T0_dilute": dilute.T0,
        "h": summary["h"], "h_err": summary["h_err"], "h_dense": dense.h, "h_dilute": dilute.h,
        "Cpp": summary["Cpp"], "Cpp_err": summary["Cpp_err"], "Cpp_dense": dense.Cpp, "Cpp_dilute": dilute.Cpp,
        "profile_range": [z_from, z_to], "profile_bins": int(len(sel)),
        "profile_rel_L2_dense": dist(dense), "profile_rel_L2_dilute": dist(dilute),
    }


def mcnamara_luding_points(results, table: pd.DataFrame) -> pd.DataFrame:
    """One row per finished Fig. 5 point (`results`: PointResults of the sweep): set, U0, x and
    Cpp with errors, the dense theory at the same U0, and the set's theory curve at the simulated x."""
    rows = []
    for r in results:
        if not (r.name.startswith("fig5/") and r.ok):
            continue
        label = r.name.split("/")[1]
        s, cfg = r.result["summary"], r.config
        p = MCNAMARA_LUDING_SETS[label]
        U0 = cfg["drive"]["U0"]
        th = solve(p["N"], p["g"], p["e"], U0, sigma=p["sigma"])
        d = table[(table["set"] == label) & table["feasible"] & (table["x"] > 0)].sort_values("x")
        at_x = np.interp(np.log(s["x"]), np.log(d["x"]), d["Cpp"], left=np.nan, right=np.nan) if s["x"] > 0 else np.nan
        rows.append({"set": label, "N": p["N"], "g": p["g"], "e": p["e"], "U0": U0,
                     "x": s["x"], "x_err": s["x_err"], "Cpp": s["Cpp"], "Cpp_err": s["Cpp_err"],
                     "T": s["T"], "T_err": s["T_err"], "epsilon": s["epsilon"],
                     "T0_theory": th.T0, "x_theory": th.x, "Cpp_theory": th.Cpp, "Cpp_theory_at_x": float(at_x),
                     "n_disks": s["n_disks"], "duration": s["duration"], "seed": cfg["run"]["seed"]})
    return pd.DataFrame(rows)
