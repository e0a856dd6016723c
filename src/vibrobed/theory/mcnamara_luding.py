"""The McNamara & Luding (1998) parameter sets of the paper's Figs. 4-5 (central set + six variants)."""

from __future__ import annotations

import math

import numpy as np

#: The central set: N = 3.2 disks per unit width, sigma = 1, g = 1, e = 0.95.
CENTRAL = {"N": 3.2, "sigma": 1.0, "g": 1.0, "e": 0.95}

#: Label -> parameters; each variant changes one parameter of the central set.
MCNAMARA_LUDING_SETS: dict[str, dict] = {
    "central": dict(CENTRAL),
    "N+": {**CENTRAL, "N": 16.0},
    "N-": {**CENTRAL, "N": 0.65},
    "g+": {**CENTRAL, "g": 25.0},
    "g-": {**CENTRAL, "g": 0.04},
    "e+": {**CENTRAL, "e": 0.99},
    "e-": {**CENTRAL, "e": 0.75},
}


def u0_grid(params: dict, n: int = 200, *, closure: str = "paper", drive: str = "symmetric-sawtooth",
            height: float = 300.0, source: str = "auto") -> np.ndarray:
    """n floor amplitudes U0 taking the set from just above its coldest admissible state to a dilute
    bed whose centre of mass is ~`height` sigma (low-density theory), log-spaced in U0 - U0_min so
    that both the dense end and the dilute end are sampled on a log 2(h-h0)/sigma axis."""
    from .solver import admissible_range
    from .params import DRIVES, source_name

    N, g, e, sigma = params["N"], params["g"], params["e"], params.get("sigma", 1.0)
    u_min = float(admissible_range(N, g, e, sigma=sigma, drive=drive, closure=closure, source=source)["U0_min"])
    if source_name(source, drive) == "rising-floor":
        # dilute: h = T0/g with T0 = (2 U0 / (sqrt(pi) sigma (1-e^2) N))^2
        u_top = 0.5 * math.sqrt(height * sigma * g) * math.sqrt(math.pi) * sigma * (1.0 - e**2) * N
    else:
        # dilute: h = T0/g with T0 = 4 sqrt2 <U^2> / (pi N sigma (1-e^2))
        u2_top = height * sigma * g * math.pi * N * sigma * (1.0 - e**2) / (4.0 * math.sqrt(2.0))
        u_top = math.sqrt(u2_top / DRIVES[drive])
    if u_min <= 0.0:  # unbounded closure (ideal)
        return np.geomspace(1e-3 * u_top, u_top, n)
    u_top = max(u_top, 10.0 * u_min)
    return u_min + np.geomspace(1e-6 * u_min, u_top - u_min, n)
