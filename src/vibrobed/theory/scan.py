"""Families of solutions as a table: scan() over arrays of parameters, family() for Fig. 4."""

from __future__ import annotations

import numpy as np

from .mcnamara_luding import MCNAMARA_LUDING_SETS, u0_grid
from . import params as P
from .solver import diagnostics, evaluate

COLUMNS = ["N", "g", "e", "U0", "U2", "mu", "sigma", "T0", "epsilon", "nu0", "rho0", "h", "h0", "x", "S", "D",
           "Cpp", "D_collisional", "decay_length", "tail_offset", "feasible"]


def scan(N, g, e=None, U0=None, *, sigma=1.0, drive="symmetric-sawtooth", closure="paper", model="dense",
         mu=None, U2=None, source="auto", errors="coerce", warnings=False):
    """Solve many beds at once -> pandas.DataFrame: array arguments broadcast (numpy rules), one row per state.

    errors="coerce" (default) marks states too cold for the closure with feasible = False and NaN
    results; errors="raise" raises InfeasibleBedError instead.  warnings=True adds a `warnings`
    column (validity diagnostics joined by '; ').  `source` as in solve().  The solve is vectorised: one Newton iteration
    serves the whole table.
    """
    import pandas as pd  # lazy: keeps `import vibrobed.theory` light

    st = evaluate(N, g, e, U0, sigma=sigma, drive=drive, closure=closure, model=model, mu=mu, U2=U2,
                  source=source, errors=errors)
    df = pd.DataFrame({k: np.ravel(np.atleast_1d(st[k])) for k in COLUMNS})
    df.insert(0, "model", model)
    df.insert(1, "closure", "ideal" if model == "dilute" else closure)
    df.insert(2, "drive", drive)
    df.insert(3, "source", P.source_name(source, drive))
    if warnings:
        df["warnings"] = ["; ".join(w) for w in diagnostics(st, closure, model)]
    return df


def family(sets: dict | None = None, n: int = 200, *, closure: str = "paper", drive: str = "symmetric-sawtooth",
           model: str = "dense", source: str = "auto"):
    """The Fig. 4 family: for each McNamara-Luding set (label -> params) n states over U0 from the
    coldest admissible bed to a dilute one.  Returns one table with a `set` column."""
    import pandas as pd

    sets = MCNAMARA_LUDING_SETS if sets is None else sets
    frames = []
    for label, p in sets.items():
        U0 = u0_grid(p, n, closure=closure, drive=drive, source=source)
        df = scan(p["N"], p["g"], p["e"], U0, sigma=p.get("sigma", 1.0), drive=drive, closure=closure, model=model,
                  source=source)
        df.insert(0, "set", label)
        frames.append(df)
    return pd.concat(frames, ignore_index=True)
