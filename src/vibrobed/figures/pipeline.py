"""`vibrobed reproduce`: an ordered list of stages writing into one output directory.

Stages: theory -> simulation -> figures -> summary -> report.  The simulation stage runs the beds of a
`Plan` (figures.points: `smoke`, `quick`, `full`) as a sweep (vibrobed.sweep) whose result store
is `<outdir>/sweep/`, so a second `reproduce` into the same directory reuses every finished bed;
it fills `ctx.sim["fig1"]`, `["fig2"]`, `["fig3"]` (profiles; Fig. 3 with viscous drag),
`["fig5"]` (Cpp vs x, both sawtooth drives) and `["eps-scan"]` (the eps series), which the figures
stage draws over the theory lines, and writes the points as CSV next to the figures; the report
stage (figures.report) writes report.md, report.html and comparison.csv from what the others left
in the Context.  More stages
join by `add_stage(name, fn, before=...)`; `reproduce(..., simulate=False)` skips the simulations.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

import pandas as pd

from vibrobed.theory import MCNAMARA_LUDING_SETS, family

from . import FIGURES, make, save


@dataclass
class Context:
    outdir: Path
    quick: bool = True
    plan: Any = None  # figures.points.Plan of the simulation stage
    executor: Any = None  # sweep executor: None (process pool), "serial", a dask Client, an Executor
    max_workers: int | None = None
    worker_timeout: float | None = None  # Dask: seconds without a worker before the waiting beds fail
    log: Callable[[str], None] | None = None
    theory: dict = field(default_factory=dict)  # name -> TheorySolution or DataFrame
    sim: dict = field(default_factory=dict)  # figure name -> points for make(sim=...)
    sim_report: dict = field(default_factory=dict)  # what the simulation stage measured
    files: list = field(default_factory=list)
    summary: dict = field(default_factory=dict)
    hydro: bool = True  # the hydrodynamic model on the profile figures (and Fig. 5) and in the report
    theory_missing: dict = field(default_factory=dict)  # figure -> {model: why it could not be solved}
    sweep: Any = None  # the simulation stage's SweepResult (seeds, timings, failures for the report)
    timings: dict = field(default_factory=dict)  # stage name -> wall seconds
    options: dict = field(default_factory=dict)  # how reproduce was called (command-line options)

    def say(self, message: str) -> None:
        if self.log:
            self.log(message)


Stage = Callable[[Context], None]


def _theory(ctx: Context) -> None:
    from . import fig1, fig2, fig3
    from ._profiles import theory_models

    for name, mod in (("fig1", fig1), ("fig2", fig2), ("fig3", fig3)):
        drive = getattr(mod, "DEFAULT_DRIVE", "symmetric-sawtooth")
        ctx.theory[name], missing = theory_models(mod.parameters(), drive=drive, hydro=ctx.hydro)
        if missing:  # e.g. hydro with drag (Fig. 3), not in the theory yet
            ctx.theory_missing[name] = missing
    table = family(n=200 if ctx.quick else 400)
    ctx.theory["fig4"] = table
    path = ctx.outdir / "theory_family.csv"
    table.to_csv(path, index=False)
    ctx.files.append(path)


def _simulation(ctx: Context) -> None:
    from vibrobed.sweep import run_sweep
    from vibrobed.sweep.sweep import SweepResult

    from .points import (ASYMMETRIC, THEORY_ONLY, component_profile_point, eps_profile_points, eps_scan_points,
                         mcnamara_luding_points, ml_family, plan_points, profile_comparison, profile_points)

    plan = ctx.plan
    table = ctx.theory.get("fig4")
    table = table if isinstance(table, pd.DataFrame) else None
    asym_table = ml_family(ASYMMETRIC, n=200 if ctx.quick else 400) if plan.ml_asym else None
    if asym_table is not None:
        ctx.theory["fig5-asym"] = asym_table
    points = plan_points(plan, table, asym_table)
    t0 = time.perf_counter()
    done = [0]

    def report(r):
        done[0] += 1
        how = "stored" if r.cached else (f"{r.wall_seconds:.1f} s" if r.wall_seconds is not None else "")
        ctx.say(f"  [{done[0]}/{len(points)}] {r.name}: {r.status} {how}" + (f" - {r.error}" if r.error else ""))

    extra = {} if ctx.worker_timeout is None else {"worker_timeout": ctx.worker_timeout}
    # the eps beds keep Tx, Ty profiles: their own task, hence their own sweep (same store), first
    eps_points = [p for p in points if p.name.startswith("eps/")]
    runs = []
    if eps_points:
        runs.append(run_sweep(eps_points, ctx.outdir / "sweep", task=component_profile_point, executor=ctx.executor,
                              max_workers=ctx.max_workers, on_result=report, **extra))
    runs.append(run_sweep([p for p in points if not p.name.startswith("eps/")], ctx.outdir / "sweep",
                          executor=ctx.executor, max_workers=ctx.max_workers, on_result=report, **extra))
    res, done_results = runs[-1], [r for run in runs for r in run]
    ctx.sweep = SweepResult(done_results)  # every bed of both sweeps, for the report
    wall = time.perf_counter() - t0
    rep: dict = {"plan": asdict(plan), "wall_seconds": wall, "points": len(done_results),
                 "cached": sum(run.n_cached for run in runs),
                 "failed": [{"name": r.name, "error": r.error} for run in runs for r in run.failed],
                 "point_seconds": sum(r.wall_seconds or 0.0 for r in done_results if not r.cached),  # over workers
                 "theory_only": dict(THEORY_ONLY)}
    for name in ("fig1", "fig2", "fig3"):
        try:
            r = res[name]
        except KeyError:
            continue
        if not r.ok:
            continue
        pts = profile_points(r.result)
        ctx.sim[name] = pts
        ctx.files.append(_write_csv(pts, ctx.outdir / f"{name}_sim.csv"))
        th = ctx.theory[name]
        rep[name] = {"config": r.config, **profile_comparison(pts, r.result["summary"], th["dense"], th["dilute"])}
    ml = mcnamara_luding_points(res, table if table is not None else ml_family("symmetric-sawtooth"), asym_table)
    if len(ml):
        ctx.sim["fig5"] = ml
        ctx.files.append(_write_csv(ml, ctx.outdir / "fig5_sim.csv"))
        ratio = ml["Cpp"] / ml["Cpp_theory_at_x"]

        def by_set(rows):
            return {label: {"points": int(len(g)), "convecting": int(g["convecting"].sum()),
                            "Cpp_over_theory_at_x_mean": float(ratio[g.index].mean()),
                            "Cpp_over_theory_at_x_min": float(ratio[g.index].min()),
                            "Cpp_over_theory_at_x_max": float(ratio[g.index].max())}
                    for label, g in rows.groupby("set", sort=False)}

        rep["fig5"] = {
            "points": ml.to_dict(orient="records"),
            "by_set": by_set(ml[ml["drive"] == "symmetric-sawtooth"]),  # the paper's drive
            "by_drive": {drive: by_set(g) for drive, g in ml.groupby("drive", sort=False)},
        }
    eps = eps_scan_points(done_results)
    if len(eps):
        ctx.sim["eps-scan"] = eps
        ctx.files.append(_write_csv(eps, ctx.outdir / "eps_scan_sim.csv"))
        ctx.files.append(_write_csv(eps_profile_points(done_results), ctx.outdir / "eps_scan_profiles_sim.csv"))
        rep["eps-scan"] = {"points": eps.to_dict(orient="records")}
    ctx.sim_report = rep


def _write_csv(df: pd.DataFrame, path: Path) -> Path:
    df.to_csv(path, index=False, float_format="%.10g")
    return path


def _figures(ctx: Context) -> None:
    exts = (".png",) if ctx.quick else (".png", ".pdf")
    for name in FIGURES:
        kw = {"sim": ctx.sim.get(name)}
        if name in ("fig4", "fig5") and isinstance(ctx.theory.get("fig4"), pd.DataFrame):
            kw["table"] = ctx.theory["fig4"]
        if name == "fig5":
            kw.update(note=_fig5_note(ctx), hydro=ctx.hydro, asym_table=ctx.theory.get("fig5-asym"))
        if name in ("fig1", "fig2", "fig3"):
            kw["hydro"] = ctx.hydro
        fig = make(name, **kw)
        if ctx.plan is not None and name in ("fig1", "fig2", "fig3") and name not in ctx.sim:
            fig.axes[0].text(0.02, 0.02, "no simulation points (see summary.json)", transform=fig.axes[0].transAxes,
                             fontsize=7, color="C3")
        for ext in exts:
            ctx.files.append(save(fig, ctx.outdir / f"{name}{ext}"))
        import matplotlib.pyplot as plt

        plt.close(fig)


def _fig5_note(ctx: Context) -> str | None:
    if ctx.plan is None:
        return "Theory only (reproduce --theory-only): no simulation points."
    rep = ctx.sim_report
    plan = ctx.plan
    wide = f" (more where needed to be {plan.ml_min_width:g} sigma wide)" if plan.ml_min_width > 0 else ""
    text = f"Simulation plan '{plan.name}': {plan.ml_disks} disks per bed{wide}, {plan.ml_tau:g} relaxation times."
    failed = [f["name"] for f in rep.get("failed", []) if f["name"].startswith("fig5/")]
    if failed:
        text += f" Failed (see summary.json): {', '.join(failed)}."
    return text


def _clean(d):
    """NaN/inf -> None, recursively (summary.json is strict JSON)."""
    if isinstance(d, float):
        return d if math.isfinite(d) else None
    if isinstance(d, dict):
        return {k: _clean(v) for k, v in d.items()}
    if isinstance(d, (list, tuple)):
        return [_clean(v) for v in d]
    return d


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
    from .points import THEORY_ONLY

    out["simulation"] = ctx.sim_report if ctx.plan is not None else {"skipped": "theory only",
                                                                     "theory_only": dict(THEORY_ONLY)}
    out["files"] = [str(Path(f).name) for f in ctx.files]
    out["timings"] = {name: round(seconds, 3) for name, seconds in ctx.timings.items()}  # the stages before this one
    out["theory_missing"] = ctx.theory_missing
    ctx.summary = _clean(out)
    path = ctx.outdir / "summary.json"
    path.write_text(json.dumps(ctx.summary, indent=2, default=str))
    ctx.files.append(path)


def _report(ctx: Context) -> None:
    from .report import write_report

    ctx.files.extend(write_report(ctx))


STAGES: list[tuple[str, Stage]] = [("theory", _theory), ("simulation", _simulation), ("figures", _figures),
                                    ("summary", _summary), ("report", _report)]


def add_stage(name: str, fn: Stage, *, before: str = "figures") -> None:
    """Insert a stage (e.g. the simulations) before the named one."""
    names = [n for n, _ in STAGES]
    if name in names:
        raise ValueError(f"stage {name!r} already registered")
    STAGES.insert(names.index(before), (name, fn))


def reproduce(outdir, *, quick: bool = True, simulate: bool = True, plan=None, executor=None,
              max_workers: int | None = None, worker_timeout: float | None = None, hydro: bool = True,
              progress: Callable[[str], None] | None = None, log: Callable[[str], None] | None = None,
              options: dict | None = None) -> Context:
    """Run every stage into outdir (created); returns the context (files written, summary).

    quick: PNG figures, the `quick` simulation plan; False: also PDF, denser theory scans, the
    `full` plan. simulate=False: theory only (the simulation stage is skipped). plan: a Plan or
    a preset name ('smoke', 'quick', 'full') instead of the one `quick` selects. executor,
    max_workers, worker_timeout: where the beds run and how long a Dask cluster may be without a
    worker (vibrobed.sweep.run_sweep). hydro: the hydrodynamic model on the figures and in the
    report. progress(stage name) is called before each stage, log(message) for each finished bed.
    options: how reproduce was called, for the report (the CLI passes its options; default: these
    keyword arguments).
    """
    from .points import PLANS, Plan

    if simulate:
        plan = plan if plan is not None else ("quick" if quick else "full")
        if isinstance(plan, str):
            if plan not in PLANS:
                raise ValueError(f"plan: must be one of {list(PLANS)} or a Plan, got {plan!r}")
            plan = PLANS[plan]
        elif not isinstance(plan, Plan):
            raise TypeError(f"plan: expected a Plan or a preset name, got {type(plan).__name__}")
    else:
        plan = None
    if options is None:
        options = {"quick": quick, "simulate": simulate, "plan": None if plan is None else plan.name,
                   "executor": executor if executor is None or isinstance(executor, str) else type(executor).__name__,
                   "max_workers": max_workers, "worker_timeout": worker_timeout, "hydro": hydro}
    ctx = Context(outdir=Path(outdir), quick=quick, plan=plan, executor=executor, max_workers=max_workers,
                  worker_timeout=worker_timeout, log=log, hydro=bool(hydro), options=dict(options))
    ctx.outdir.mkdir(parents=True, exist_ok=True)
    for name, fn in STAGES:
        if name == "simulation" and plan is None:
            continue
        if progress:
            progress(name)
        t0 = time.perf_counter()
        fn(ctx)
        ctx.timings[name] = time.perf_counter() - t0
    return ctx
