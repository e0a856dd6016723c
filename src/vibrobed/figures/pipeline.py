"""`vibrobed reproduce`: an ordered list of stages writing into one output directory.

For now the stages are theory -> figures -> summary.  A simulation stage joins later by
`add_stage("simulation", fn, before="figures")`: it receives the same context and fills
`ctx.sim["fig1"]` (etc.) with points that the figures stage then draws over the theory lines.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import pandas as pd

from vibrobed.theory import MCNAMARA_LUDING_SETS, family, solve

from . import FIGURES, make, save


@dataclass
class Context:
    outdir: Path
    quick: bool = True
    theory: dict = field(default_factory=dict)  # name -> TheorySolution or DataFrame
    sim: dict = field(default_factory=dict)  # figure name -> points for make(sim=...)
    files: list = field(default_factory=list)
    summary: dict = field(default_factory=dict)


Stage = Callable[[Context], None]


def _theory(ctx: Context) -> None:
    from . import fig1, fig2, fig3

    for name, mod in (("fig1", fig1), ("fig2", fig2), ("fig3", fig3)):
        drive = getattr(mod, "DEFAULT_DRIVE", "symmetric-sawtooth")
        ctx.theory[name] = {
            "dense": solve(**mod.parameters(), drive=drive),
            "dilute": solve(**mod.parameters(), drive=drive, model="dilute"),
        }
    table = family(n=200 if ctx.quick else 400)
    ctx.theory["fig4"] = table
    path = ctx.outdir / "theory_family.csv"
    table.to_csv(path, index=False)
    ctx.files.append(path)


def _figures(ctx: Context) -> None:
    exts = (".png",) if ctx.quick else (".png", ".pdf")
    for name in FIGURES:
        kw = {"sim": ctx.sim.get(name)}
        if name == "fig4" and isinstance(ctx.theory.get("fig4"), pd.DataFrame):
            kw["table"] = ctx.theory["fig4"]
        fig = make(name, **kw)
        for ext in exts:
            ctx.files.append(save(fig, ctx.outdir / f"{name}{ext}"))
        import matplotlib.pyplot as plt

        plt.close(fig)


def _clean(d: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}


def _summary(ctx: Context) -> None:
    out = {"profiles": {}, "family": {}}
    for name in ("fig1", "fig2", "fig3"):
        if name in ctx.theory:
            out["profiles"][name] = {k: _clean(s.to_dict()) for k, s in ctx.theory[name].items()}
    table = ctx.theory.get("fig4")
    if isinstance(table, pd.DataFrame):
        for label in MCNAMARA_LUDING_SETS:
            d = table[(table["set"] == label) & table["feasible"]]
            out["family"][label] = {"points": int(len(d)), "U0_min": float(d.U0.min()), "x_min": float(d.x.min()),
                                    "Cpp_min": float(d.Cpp.min()), "Cpp_max": float(d.Cpp.max())}
    out["simulation"] = sorted(ctx.sim)
    ctx.summary = out
    path = ctx.outdir / "summary.json"
    path.write_text(json.dumps(out, indent=2))
    ctx.files.append(path)


STAGES: list[tuple[str, Stage]] = [("theory", _theory), ("figures", _figures), ("summary", _summary)]


def add_stage(name: str, fn: Stage, *, before: str = "figures") -> None:
    """Insert a stage (e.g. the simulations) before the named one."""
    names = [n for n, _ in STAGES]
    if name in names:
        raise ValueError(f"stage {name!r} already registered")
    STAGES.insert(names.index(before), (name, fn))


def reproduce(outdir, *, quick: bool = True, progress: Callable[[str], None] | None = None) -> Context:
    """Run every stage into outdir (created); returns the context (files written, summary)."""
    ctx = Context(outdir=Path(outdir), quick=quick)
    ctx.outdir.mkdir(parents=True, exist_ok=True)
    for name, fn in STAGES:
        if progress:
            progress(name)
        fn(ctx)
    return ctx
