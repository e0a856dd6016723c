"""The report of `vibrobed reproduce`: report.md, a self-contained report.html and comparison.csv.

One structured model (`Report`: sections of paragraphs, tables and images) is built from what the
pipeline's stages left in the Context and rendered twice, so the two formats carry the same
strings. The comparison tables are rendered from exactly the rows written to comparison.csv
(`comparison_rows`): one row per figure and quantity (Figs. 1-3) or per point (Fig. 5), the
simulation with its block error, and for every theory model present its value, the relative
deviation `<model>_dev` = sim/theory - 1 and `<model>_nsigma` = (sim - theory)/sim_err. A
difference is called "within the error bars" when |nsigma| <= 2. The paragraphs are generated
from the same rows, never written by hand, so they cannot go stale.

No Markdown library: the two renderers below cover the only constructs the model has (headings,
paragraphs, pipe tables, images).
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from vibrobed.theory import MODELS

from ._profiles import LAYERING_HEIGHT, simulated_density_maximum, theory_density_maximum

#: the order models are listed in; a model not named here follows, by name, wherever it appears
MODEL_ORDER = MODELS  # the theory's models, in its order
MODEL_TITLES = {"dense": "dense leading order", "dilute": "low-density theory", "hydro": "hydrodynamic model",
                "hydro-aniso": "anisotropic hydrodynamic model"}
PROFILE_FIGURES = ("fig1", "fig2", "fig3")
#: |sim - theory| <= WITHIN_SIGMA x (the simulation's block error): "within the error bars"
WITHIN_SIGMA = 2.0
#: near the floor: the bins inside this window (sigma), above the floor's layering
NEAR_FLOOR = (1.0, 2.0)
QUANTITIES = {  # name in comparison.csv -> how the report calls it
    "T": "T (mean)", "h": "h", "nu_floor": "nu near the floor", "Cpp": "Cpp", "x": "x = 2(h-h0)/sigma",
    "epsilon": "epsilon = U0^2/T", "D_drag": "D_drag", "S": "S", "nu_max": "nu at the density maximum",
    "z_nu_max": "z of the density maximum",
}


# ------------------------------------------------------------------------------------ document model
@dataclass(frozen=True)
class Paragraph:
    text: str


@dataclass(frozen=True)
class Table:
    columns: tuple
    rows: tuple  # tuples of strings, already formatted: both renderers print them as they are
    tag: str = ""  # e.g. "comparison fig1": lets a reader (and the tests) find the table


@dataclass(frozen=True)
class Image:
    file: str  # relative to the output directory
    alt: str


@dataclass(frozen=True)
class Section:
    title: str
    blocks: tuple
    level: int = 2


@dataclass(frozen=True)
class Report:
    title: str
    sections: tuple


# ------------------------------------------------------------------------------------ number formats
def _finite(v) -> bool:
    return v is not None and isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(float(v))


def fmt(v, digits: int = 4) -> str:
    return f"{float(v):.{digits}g}" if _finite(v) else "—"


def fmt_err(v, err) -> str:
    """'93.71 ± 0.63': the error to two significant digits, the value to the same decimal place."""
    if not _finite(v):
        return "—"
    if not (_finite(err) and err > 0):
        return fmt(v)
    d = max(0, 1 - math.floor(math.log10(float(err))))
    return f"{float(v):.{d}f} ± {float(err):.{d}f}"


def fmt_dev(dev, nsigma=None) -> str:
    """'-22.1%', with '*' when within the error bars."""
    if not _finite(dev):
        return "—"
    star = "*" if _finite(nsigma) and abs(nsigma) <= WITHIN_SIGMA else ""
    return f"{100.0 * float(dev):+.1f}%{star}"


def _models(names) -> list[str]:
    names = list(dict.fromkeys(names))
    return [m for m in MODEL_ORDER if m in names] + sorted(m for m in names if m not in MODEL_ORDER)


def _title(model: str) -> str:
    return MODEL_TITLES.get(model, f"model '{model}'")


# ------------------------------------------------------------------------------------ comparison rows
def _near_floor(points: pd.DataFrame):
    """The bins of the near-floor window (NEAR_FLOOR) or, for coarse bins, the lowest bin."""
    lo, hi = NEAR_FLOOR
    sel = points[(points["z_lo"] >= lo - 1e-9) & (points["z_hi"] <= hi + 1e-9)]
    if sel.empty:
        sel = points[points["z_lo"] >= -1e-9].iloc[:1]
    return sel


def _row(figure, quantity, sim, sim_err, theory: dict, **extra) -> dict:
    row = {"figure": figure, "quantity": quantity, **extra, "sim": sim, "sim_err": sim_err}
    for m, v in theory.items():
        ok = _finite(v) and _finite(sim)
        row[m] = v
        row[f"{m}_dev"] = float(sim) / float(v) - 1.0 if ok and float(v) != 0.0 else float("nan")
        row[f"{m}_nsigma"] = (float(sim) - float(v)) / float(sim_err) if ok and _finite(sim_err) and sim_err > 0 else float("nan")
    return row


def _result(ctx, name):
    """The finished PointResult of bed `name`, or None."""
    if ctx.sweep is None:
        return None
    try:
        r = ctx.sweep[name]
    except KeyError:
        return None
    return r if r.ok else None


def profile_rows(ctx, name: str) -> list[dict]:
    """The comparison rows of a profile figure (theory values alone when it was not simulated)."""
    models = ctx.theory.get(name, {})
    order = _models(models)
    r = _result(ctx, name)
    s = r.result["summary"] if r is not None else {}
    pts = ctx.sim.get(name)

    def th(attr):
        return {m: getattr(models[m], attr, float("nan")) for m in order}

    rows = [_row(name, "T", s.get("T"), s.get("T_err"), th("T")), _row(name, "h", s.get("h"), s.get("h_err"), th("h"))]
    if pts is not None:
        near = _near_floor(pts)
        zc = near["z"].to_numpy(float)
        err = near["nu_err"].to_numpy(float)
        rows.append(_row(name, "nu_floor", float(near["nu"].mean()), float(np.sqrt(np.sum(err**2)) / len(near)),
                         {m: float(np.mean(models[m].profile(zc))) for m in order},
                         z_from=float(near["z_lo"].min()), z_to=float(near["z_hi"].max())))
    else:
        rows.append(_row(name, "nu_floor", None, None, {m: float(models[m].profile(np.array([0.5 * sum(NEAR_FLOOR)]))[0])
                                                        for m in order}, z_from=NEAR_FLOOR[0], z_to=NEAR_FLOOR[1]))
    drag = s.get("D_drag") is not None or any(_finite(getattr(models[m], "mu", 0.0)) and getattr(models[m], "mu", 0.0)
                                              for m in order)
    if not drag:
        rows.append(_row(name, "Cpp", s.get("Cpp"), s.get("Cpp_err"), th("Cpp")))
    rows.append(_row(name, "x", s.get("x"), s.get("x_err"), th("x")))
    rows.append(_row(name, "epsilon", s.get("epsilon"), s.get("epsilon_err"), th("epsilon")))
    if drag:
        rows.append(_row(name, "D_drag", s.get("D_drag"), s.get("D_drag_err"), th("D")))
        rows.append(_row(name, "S", s.get("S"), s.get("S_err"), th("S")))
    peak = simulated_density_maximum(pts) if pts is not None else None
    if peak is not None and peak.above_floor:
        ztop = 0.6 * max(models["dense"].z_max, models["dilute"].z_max)
        tm = {m: theory_density_maximum(models[m], ztop) for m in order}
        rows.append(_row(name, "z_nu_max", peak.z, peak.z_halfwidth, {m: tm[m].z for m in order}))
        rows.append(_row(name, "nu_max", peak.nu, peak.nu_err, {m: tm[m].nu for m in order}))
    return rows


def fig5_models(points: pd.DataFrame) -> dict:
    """{model: column of its Cpp at the simulated x}: `Cpp_theory_at_x` is the dense theory (of the
    point's own drive), any `Cpp_<model>_at_x` another model."""
    out = {}
    for c in points.columns:
        if c.startswith("Cpp_") and c.endswith("_at_x"):
            model = c[len("Cpp_"):-len("_at_x")]
            out["dense" if model == "theory" else model] = c
    return {m: out[m] for m in _models(out)}


def fig5_rows(points: pd.DataFrame) -> list[dict]:
    cols = fig5_models(points)
    rows = []
    for _, p in points.iterrows():
        extra = {"set": p["set"], **({"drive": p["drive"]} if "drive" in points.columns else {}),
                 "U0": p["U0"], "x": p["x"], "x_err": p["x_err"]}
        rows.append(_row("fig5", "Cpp", p["Cpp"], p["Cpp_err"], {m: p[c] for m, c in cols.items()}, **extra))
    return rows


def eps_rows(points: pd.DataFrame) -> list[dict]:
    """T and h of the eps-series beds against each model's prediction in eps_scan_sim.csv (T_<model>, h_<model>)."""
    models = _models(c[2:] for c in points.columns
                     if c.startswith("T_") and c[2:] in MODELS and f"h_{c[2:]}" in points.columns)
    rows = []
    for _, p in points.iterrows():
        for q in ("T", "h"):
            rows.append(_row("eps-scan", q, p[q], p[f"{q}_err"], {m: p[f"{q}_{m}"] for m in models}, eps=p["eps"]))
    return rows


def comparison_rows(ctx) -> pd.DataFrame:
    """Every comparison of the report, as written to comparison.csv."""
    rows = []
    for name in PROFILE_FIGURES:
        if name in ctx.theory:
            rows += profile_rows(ctx, name)
    if isinstance(ctx.sim.get("fig5"), pd.DataFrame):
        rows += fig5_rows(ctx.sim["fig5"])
    if isinstance(ctx.sim.get("eps-scan"), pd.DataFrame):
        rows += eps_rows(ctx.sim["eps-scan"])
    df = pd.DataFrame(rows)
    lead = [c for c in ("figure", "quantity", "eps", "set", "drive", "U0", "x", "x_err", "z_from", "z_to", "sim",
                        "sim_err")
            if c in df.columns]
    return df[lead + [c for c in df.columns if c not in lead]]


# ------------------------------------------------------------------------------------ tables
def _present(df: pd.DataFrame) -> list[str]:
    return _models(c for c in df.columns if f"{c}_dev" in df.columns and df[c].notna().any())


def comparison_table(df: pd.DataFrame, figure: str) -> Table:
    """The table of one profile figure, rendered from its rows of comparison.csv."""
    d = df[df["figure"] == figure]
    models = _present(d)
    simulated = d["sim"].notna().any()
    cols = ["quantity"] + (["simulation"] if simulated else []) + [
        c for m in models for c in ((m, f"{m} dev") if simulated else (m,))]
    rows = []
    for _, r in d.iterrows():
        label = QUANTITIES.get(r["quantity"], r["quantity"])
        if r["quantity"] == "nu_floor" and _finite(r.get("z_from")):
            label += f" ({r['z_from']:g} < z < {r['z_to']:g})"
        cells = [label] + ([fmt_err(r["sim"], r["sim_err"])] if simulated else [])
        for m in models:
            cells.append(fmt(r[m]))
            if simulated:
                cells.append(fmt_dev(r[f"{m}_dev"], r[f"{m}_nsigma"]))
        rows.append(tuple(cells))
    return Table(tuple(cols), tuple(rows), tag=f"comparison {figure}")


def fig5_table(df: pd.DataFrame) -> Table:
    d = df[df["figure"] == "fig5"]
    models = _present(d)
    drive = "drive" in d.columns and d["drive"].notna().any()
    cols = ["set"] + (["drive"] if drive else []) + ["U0", "x", "Cpp"] + [
        c for m in models for c in (f"{m} at x", f"{m} dev")]
    rows = []
    for _, r in d.iterrows():
        cells = [str(r["set"])] + ([str(r["drive"])] if drive else []) + [
            fmt(r["U0"]), fmt_err(r["x"], r["x_err"]), fmt_err(r["sim"], r["sim_err"])]
        for m in models:
            cells += [fmt(r[m]), fmt_dev(r[f"{m}_dev"], r[f"{m}_nsigma"])]
        rows.append(tuple(cells))
    return Table(tuple(cols), tuple(rows), tag="comparison fig5")


def eps_table(df: pd.DataFrame) -> Table:
    d = df[df["figure"] == "eps-scan"]
    models = _present(d)
    cols = ["eps", "quantity", "simulation"] + [c for m in models for c in (m, f"{m} dev")]
    rows = []
    for _, r in d.iterrows():
        cells = [fmt(r["eps"]), QUANTITIES.get(r["quantity"], r["quantity"]), fmt_err(r["sim"], r["sim_err"])]
        for m in models:
            cells += [fmt(r[m]), fmt_dev(r[f"{m}_dev"], r[f"{m}_nsigma"])]
        rows.append(tuple(cells))
    return Table(tuple(cols), tuple(rows), tag="comparison eps-scan")


def _kv_table(pairs, tag: str) -> Table:
    return Table(("field", "value"), tuple((str(k), str(v)) for k, v in pairs), tag=tag)


def _bed_parameters(r) -> dict:
    c = r.config
    sysc, ph, dr, run = c["system"], c["physics"], c["drive"], c["run"]
    return {"bed": r.name, "N": fmt(sysc["n_disks"] / sysc["width"]), "g": fmt(ph["g"]), "e": fmt(ph["e"], 6),
            "e_wall": fmt(ph.get("e_wall")), "sigma": fmt(ph["sigma"]), "U0": fmt(dr["U0"]),
            "drive": dr["waveform"], "A": fmt(dr["amplitude"]), "mu": fmt(ph.get("mu", 0.0)),
            "disks": str(sysc["n_disks"]), "width": fmt(sysc["width"]), "equilibrate": fmt(run["equilibrate"]),
            "duration": fmt(run["duration"]), "sample_every": fmt(run["sample_every"]), "seed": str(run["seed"])}


def _parameter_table(results, tag: str) -> Table | None:
    rows = [_bed_parameters(r) for r in results if isinstance(r.config, dict) and "system" in r.config]
    if not rows:
        return None
    cols = tuple(rows[0])
    return Table(cols, tuple(tuple(r[c] for c in cols) for r in rows), tag=tag)


# ------------------------------------------------------------------------------------ plain words
def _pct(dev) -> str:
    a = abs(100.0 * dev)
    return f"{a:.1f}%" if a < 10 else f"{a:.0f}%"


def _compare_words(row, models, more: str, less: str, theory_word: str = "") -> str:
    """'22% colder than the dense leading order (T = 119.7), equal to ... within the error bars'."""
    parts = []
    for m in models:
        v, dev, ns = row.get(m), row.get(f"{m}_dev"), row.get(f"{m}_nsigma")
        if not (_finite(v) and _finite(dev)):
            continue
        ref = f"the {_title(m)} ({theory_word}{fmt(v)})"
        if _finite(ns) and abs(ns) <= WITHIN_SIGMA:
            parts.append(f"equal to {ref} within the error bars ({100 * dev:+.1f}%, {ns:+.1f} s.e.)")
        else:
            parts.append(f"{_pct(dev)} {more if dev > 0 else less} {ref}")
    return "; ".join(parts)


def _profile_paragraph(ctx, name: str, df: pd.DataFrame) -> str:
    d = {r["quantity"]: r for _, r in df[df["figure"] == name].iterrows()}
    models = _present(df[df["figure"] == name])
    out = []
    T = d["T"]
    out.append(f"The simulated bed has a mean temperature T = {fmt_err(T['sim'], T['sim_err'])}: "
               + _compare_words(T, models, "hotter than", "colder than", "T = ") + ".")
    h = d["h"]
    out.append(f"Its centre of mass h = {fmt_err(h['sim'], h['sim_err'])} lies "
               + _compare_words(h, models, "higher than", "lower than", "h = ") + ".")
    nf = d["nu_floor"]
    out.append(f"Near the floor ({nf['z_from']:g} < z < {nf['z_to']:g}) the centre area fraction is "
               f"{fmt_err(nf['sim'], nf['sim_err'])}, " + _compare_words(nf, models, "above", "below", "nu = ") + ".")
    if "Cpp" in d and _finite(d["Cpp"]["sim"]):
        c = d["Cpp"]
        out.append(f"The normalised dissipation Cpp = {fmt_err(c['sim'], c['sim_err'])} is "
                   + _compare_words(c, models, "above", "below", "Cpp = ") + ".")
    if "D_drag" in d and _finite(d["D_drag"]["sim"]):
        c, sr = d["D_drag"], d.get("S")
        balance = ""
        if sr is not None and _finite(sr["sim"]):
            diff = sr["sim"] - c["sim"]
            err = math.hypot(sr["sim_err"] or 0.0, c["sim_err"] or 0.0)
            balance = (f" (the floor input S = {fmt_err(sr['sim'], sr['sim_err'])}; S - D_drag = {fmt_err(diff, err)}, "
                       + ("zero within its error" if abs(diff) <= WITHIN_SIGMA * err else "not zero within its error") + ")")
        out.append(f"The drag dissipation D_drag = {fmt_err(c['sim'], c['sim_err'])}{balance} is "
                   + _compare_words(c, models, "above", "below", "D = 2 mu N T0 = ") + ".")
    pts = ctx.sim.get(name)
    if "z_nu_max" in d:
        z, nu = d["z_nu_max"], d["nu_max"]
        peak = simulated_density_maximum(pts)
        words = [(f"Its density has a maximum above the floor, at z = {fmt(z['sim'], 3)} (running mean over "
                  f"{2 * peak.z_halfwidth:.3g} sigma) with nu = {fmt_err(nu['sim'], nu['sim_err'])}")]
        ztop = 0.6 * max(ctx.theory[name]["dense"].z_max, ctx.theory[name]["dilute"].z_max)
        for m in models:
            tm = theory_density_maximum(ctx.theory[name][m], ztop)
            words.append(f"the {_title(m)} has its maximum at z = {fmt(tm.z, 3)} (nu = {fmt(tm.nu, 3)})" if tm.above_floor
                         else f"the {_title(m)} decays from the floor")
        out.append("; ".join(words) + ".")
    elif pts is not None:
        out.append(f"Above z = {LAYERING_HEIGHT:g} (beyond the floor's layering) its density has no maximum: its running "
                   "mean never rises 5% and two errors above its value there.")
    if pts is not None and "T" in pts:
        dense_bins = pts[(pts["nu"] > 0.2 * pts["nu"].max()) & pts["T"].notna()]  # the sparse top is noise
        if len(dense_bins) > 2:
            lo = dense_bins.iloc[0]
            k = dense_bins["T"].idxmin()
            out.append(f"T(z) is not uniform: from {fmt_err(lo['T'], lo['T_err'])} in the lowest bin it falls to "
                       f"{fmt_err(dense_bins.loc[k, 'T'], dense_bins.loc[k, 'T_err'])} at z = {fmt(dense_bins.loc[k, 'z'], 3)}"
                       " (bins above 20% of the peak density).")
    # x and epsilon follow from h and T; a relative deviation of z_nu_max against 0 means nothing
    scored = [q for q in d if q not in ("x", "epsilon", "z_nu_max")]
    score = {m: np.mean(devs) if (devs := [abs(d[q][f"{m}_dev"]) for q in scored if _finite(d[q].get(f"{m}_dev"))])
             else float("nan") for m in models}
    score = {m: v for m, v in score.items() if _finite(v)}
    if len(score) > 1:
        best = min(score, key=score.get)
        out.append(f"Over {', '.join(QUANTITIES[q].split(' (')[0] for q in scored)} the {_title(best)} is closest "
                   f"(mean |deviation| {_pct(score[best])}; "
                   + ", ".join(f"{_title(m)} {_pct(v)}" for m, v in score.items() if m != best) + ").")
    return " ".join(out)


def _fig5_paragraphs(df: pd.DataFrame) -> list[str]:
    d = df[df["figure"] == "fig5"]
    models = _present(d)
    keys = ["set"] + (["drive"] if "drive" in d.columns and d["drive"].notna().any() else [])
    out = []
    for key, g in d.groupby(keys, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        label = key[0] + (f" ({key[1]})" if len(key) > 1 else "")
        parts = []
        for m in models:
            ratio = (1.0 + g[f"{m}_dev"]).dropna()
            if ratio.empty:
                continue
            within = int((g[f"{m}_nsigma"].abs() <= WITHIN_SIGMA).sum())
            side = "below" if ratio.max() < 1 else ("above" if ratio.min() > 1 else "on both sides of")
            parts.append(f"Cpp is {ratio.min():.3f}-{ratio.max():.3f} of the {_title(m)} at the simulated x (mean "
                         f"{ratio.mean():.3f}, {side} it; {within} of {len(ratio)} within the error bars)")
        xs = g["x"].dropna()
        where = f" at x = {xs.min():.3g}-{xs.max():.3g}" if len(xs) else ""
        out.append(f"Set {label}: {len(g)} point{'s' if len(g) != 1 else ''}{where}; " + ("; ".join(parts) or
                                                                                           "no theory at these x") + ".")
    return out


# ------------------------------------------------------------------------------------ the report
def _one_line(error: str | None) -> str:
    """'invalid configuration:\n  physics.e: ...' -> 'invalid configuration: physics.e: ...'."""
    head, *rest = (error or "?").splitlines() or ["?"]
    return " ".join([head.strip()] + ["; ".join(r.strip() for r in rest if r.strip())]).strip()


def _failures(ctx) -> list:
    return [] if ctx.sweep is None else list(ctx.sweep.failed)


def _figure_image(ctx, name: str):
    png = ctx.outdir / f"{name}.png"
    return Image(png.name, f"{name}") if png.is_file() else Paragraph(f"{name}.png was not written.")


def _header_sections(ctx) -> list[Section]:
    from vibrobed import __version__, _engine, engine_identity

    about = [("vibrobed", __version__), ("engine", _engine.version()), ("engine identity", engine_identity()),
             ("written", _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")),
             ("hydrodynamic model", "on" if ctx.hydro else "off (--no-hydro)")]
    blocks = [_kv_table(about, "about")]
    opts = ctx.options or {}
    blocks += [Paragraph("Options of this run:"), _kv_table(sorted(opts.items()), "options")]
    if ctx.plan is None:
        blocks.append(Paragraph("Theory only (--theory-only): no simulation was run, so there are no simulation "
                                "points, seeds or comparisons below, only the theory values."))
    else:
        plan = asdict(ctx.plan)
        plan["ml"] = "; ".join(f"{label}: {', '.join(f'{x:g}' for x in xs)}" for label, xs in ctx.plan.ml)
        blocks += [Paragraph(f"Simulation plan '{ctx.plan.name}' (durations in relaxation times tau, "
                             "vibrobed.figures.points):"), _kv_table(plan.items(), "plan")]
    timing = [(f"stage {k}", f"{v:.1f} s") for k, v in ctx.timings.items()]
    rep = ctx.sim_report or {}
    if ctx.sweep is not None:
        timing += [("simulation: beds", str(rep.get("points", len(ctx.sweep.points)))),
                   ("simulation: reused from the store", str(rep.get("cached", ctx.sweep.n_cached))),
                   ("simulation: failed", str(len(_failures(ctx)))),
                   ("simulation: wall", f"{rep.get('wall_seconds', float('nan')):.1f} s"),
                   ("simulation: bed seconds summed over the workers (run now)", f"{rep.get('point_seconds', 0.0):.1f} s")]
    blocks += [Paragraph("Timings (wall clock; the report stage itself is written last and not timed):"),
               _kv_table(timing, "timings")]
    sections = [Section("About this run", tuple(blocks))]
    if ctx.sweep is not None:
        rows = []
        for r in ctx.sweep.points:
            seed = r.config.get("run", {}).get("seed") if isinstance(r.config, dict) else None
            if r.cached:
                status, secs = ("stored (reused from the store, not run now)" if r.ok else "failed (stored)"), "—"
            else:
                status, secs = r.status, (f"{r.wall_seconds:.1f}" if r.wall_seconds is not None else "—")
            rows.append((r.name, str(seed), status, secs, _one_line(r.error) if r.error else ""))
        blocks = [Table(("bed", "seed", "status", "seconds", "error"), tuple(rows), tag="beds")]
        failed = _failures(ctx)
        if failed:
            blocks.insert(0, Paragraph(f"{len(failed)} bed(s) failed; they are retried by the next run into this "
                                       "directory: " + "; ".join(f"{r.name}: {_one_line(r.error)}"
                                                                  for r in failed) + "."))
        sections.append(Section("Beds (seeds, timings)", tuple(blocks)))
    return sections


def _profile_section(ctx, name: str, df: pd.DataFrame) -> Section:
    from . import fig1, fig2, fig3

    mod = {"fig1": fig1, "fig2": fig2, "fig3": fig3}[name]
    title = {"fig1": "Fig. 1: low density", "fig2": "Fig. 2: high density, inelastic",
             "fig3": "Fig. 3: viscous drag"}[name]
    params = dict(mod.parameters())
    drive = getattr(mod, "DEFAULT_DRIVE", "symmetric-sawtooth")
    blocks = [Paragraph("Theory parameters: " + ", ".join(f"{k} = {fmt(v, 6)}" for k, v in params.items())
                        + f", sigma = 1, drive {drive}, closure 'paper'.")]
    r = _result(ctx, name)
    if r is not None:
        blocks.append(_parameter_table([r], f"parameters {name}"))
    blocks.append(_figure_image(ctx, name))
    for m, why in ctx.theory_missing.get(name, {}).items():
        blocks.append(Paragraph(f"The {_title(m)} is not in this figure: {why.split(';')[0]}."))
    if r is None:
        if ctx.plan is None:
            blocks.append(Paragraph("Theory values (no simulation in this run):"))
        else:
            failed = [f for f in _failures(ctx) if f.name == name]
            why = f"the bed failed: {_one_line(failed[0].error)}" if failed else \
                "the plan has no bed for it"
            blocks.append(Paragraph(f"No simulation points: {why}. Theory values only:"))
        blocks.append(comparison_table(df, name))
    else:
        blocks.append(comparison_table(df, name))
        blocks.append(Paragraph("Deviations are sim/theory - 1; * marks a difference within the error bars "
                                f"(|sim - theory| <= {WITHIN_SIGMA:g} block standard errors)."))
        blocks.append(Paragraph(_profile_paragraph(ctx, name, df)))
    return Section(title, tuple(blocks))


def _fig4_section(ctx) -> Section:
    from vibrobed.theory import MCNAMARA_LUDING_SETS

    from .points import THEORY_ONLY

    blocks = [_figure_image(ctx, "fig4"), Paragraph(f"Fig. 4 is {THEORY_ONLY.get('fig4', 'theory only')}.")]
    table = ctx.theory.get("fig4")
    if isinstance(table, pd.DataFrame):
        words = []
        for label in MCNAMARA_LUDING_SETS:
            d = table[(table["set"] == label) & table["feasible"] & (table["x"] > 0)]
            if len(d):
                p = MCNAMARA_LUDING_SETS[label]
                plateau = math.sqrt(math.pi / 2) * (1 + p["e"])
                words.append(f"{label} (N = {p['N']:g}, g = {p['g']:g}, e = {p['e']:g}): Cpp from {d.Cpp.min():.3f} at "
                             f"x = {d.x.min():.3g} to {d.Cpp.max():.3f} (plateau {plateau:.3f})")
        blocks.append(Paragraph("Dense theory, from the coldest admissible bed to a dilute one, against the low-density "
                                "plateau sqrt(pi/2)(1+e): " + "; ".join(words) + ". The curves are in theory_family.csv."))
    return Section("Fig. 4: McNamara-Luding scaling (theory)", tuple(blocks))


def _fig5_section(ctx, df: pd.DataFrame) -> Section:
    blocks = [_figure_image(ctx, "fig5")]
    pts = ctx.sim.get("fig5")
    if ctx.sweep is not None:
        beds = [r for r in ctx.sweep.points if r.name.startswith("fig5")]
        t = _parameter_table(beds, "parameters fig5")
        if t is not None:
            blocks.append(t)
    if isinstance(pts, pd.DataFrame) and len(pts):
        blocks.append(fig5_table(df))
        blocks.append(Paragraph("x and Cpp: the simulation with block errors; '<model> at x': the model's curve of "
                                "the point's set at the simulated x; dev = Cpp/theory - 1, * within the error bars of "
                                "Cpp (the error of x is not propagated)."))
        blocks += [Paragraph(t) for t in _fig5_paragraphs(df)]
    elif ctx.plan is None:
        blocks.append(Paragraph("Theory only (--theory-only): no simulation points."))
    else:
        failed = [f for f in _failures(ctx) if f.name.startswith("fig5")]
        blocks.append(Paragraph("No simulation points" + (": every bed failed (see Beds)." if failed else ".")))
    return Section("Fig. 5: McNamara-Luding scaling, theory and simulation", tuple(blocks))


def build_report(ctx, df: pd.DataFrame) -> Report:
    """The report of a finished pipeline (`df`: comparison_rows(ctx))."""
    from . import FIGURES

    sections = _header_sections(ctx)
    for name in FIGURES:
        if name in PROFILE_FIGURES and name in ctx.theory:
            sections.append(_profile_section(ctx, name, df))
        elif name == "fig4":
            sections.append(_fig4_section(ctx))
        elif name == "fig5":
            sections.append(_fig5_section(ctx, df))
        else:  # a figure added later: shown, its data are in its own CSV
            csv = ctx.outdir / f"{name.replace('-', '_')}_sim.csv"
            blocks = [_figure_image(ctx, name)]
            if name == "eps-scan" and (df["figure"] == "eps-scan").any():
                blocks.append(eps_table(df))
                blocks.append(Paragraph("The eps series: Fig. 1's bed (N sigma = 3, g = 1, U0 = 6) with e from eps; "
                                        "dev = sim/theory - 1, * within 2 block errors; an empty model cell: no steady "
                                        "solution of that model for the bed."))
            if csv.is_file():
                blocks.append(Paragraph(f"Its simulation points are in {csv.name}."))
            sections.append(Section(name, tuple(blocks)))
    files = [Path(f).name for f in ctx.files] + ["comparison.csv", "report.md", "report.html"]
    sections.append(Section("Files", (Paragraph(", ".join(dict.fromkeys(files)) + "."),)))
    return Report("vibrobed reproduce: theory against simulation", tuple(sections))


# ------------------------------------------------------------------------------------ renderers
def _md_cell(text: str) -> str:
    return text.replace("|", "\\|")


def to_markdown(report: Report) -> str:
    out = [f"# {report.title}", ""]
    for sec in report.sections:
        out += ["#" * sec.level + " " + sec.title, ""]
        for b in sec.blocks:
            if isinstance(b, Paragraph):
                out += [b.text, ""]
            elif isinstance(b, Image):
                out += [f"![{b.alt}]({b.file})", ""]
            elif isinstance(b, Table):
                out.append(f"<!-- table: {b.tag} -->")
                out.append("| " + " | ".join(_md_cell(c) for c in b.columns) + " |")
                out.append("|" + "|".join(" --- " for _ in b.columns) + "|")
                out += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in b.rows]
                out.append("")
    return "\n".join(out)


_CSS = """body{font-family:system-ui,sans-serif;max-width:70em;margin:2em auto;padding:0 1em;line-height:1.45;color:#222}
table{border-collapse:collapse;margin:0.6em 0 1em;font-size:0.9em}td,th{border:1px solid #ccc;padding:0.2em 0.6em;
text-align:left}th{background:#f3f3f3}img{max-width:100%;height:auto;display:block;margin:0.5em 0}
h2{border-bottom:1px solid #ddd;padding-bottom:0.2em;margin-top:2em}"""


def to_html(report: Report, outdir: Path) -> str:
    """Self-contained HTML: the PNGs are embedded as base64 data, nothing refers to another file."""
    esc = html.escape
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">', f"<title>{esc(report.title)}</title>",
           f"<style>{_CSS}</style></head><body>", f"<h1>{esc(report.title)}</h1>"]
    for sec in report.sections:
        out.append(f"<h{sec.level}>{esc(sec.title)}</h{sec.level}>")
        for b in sec.blocks:
            if isinstance(b, Paragraph):
                out.append(f"<p>{esc(b.text)}</p>")
            elif isinstance(b, Image):
                data = base64.b64encode((Path(outdir) / b.file).read_bytes()).decode("ascii")
                out.append(f'<img alt="{esc(b.alt)}" src="data:image/png;base64,{data}">')
            elif isinstance(b, Table):
                out.append(f'<table data-table="{esc(b.tag)}"><thead><tr>'
                           + "".join(f"<th>{esc(c)}</th>" for c in b.columns) + "</tr></thead><tbody>")
                out += ["<tr>" + "".join(f"<td>{esc(c)}</td>" for c in row) + "</tr>" for row in b.rows]
                out.append("</tbody></table>")
    out.append("</body></html>")
    return "\n".join(out)


def write_report(ctx) -> list[Path]:
    """comparison.csv, report.md and report.html into ctx.outdir; returns their paths."""
    csv = ctx.outdir / "comparison.csv"
    comparison_rows(ctx).to_csv(csv, index=False, float_format="%.10g")
    df = pd.read_csv(csv)  # the tables are rendered from exactly the rows of the file
    report = build_report(ctx, df)
    md = ctx.outdir / "report.md"
    md.write_text(to_markdown(report), encoding="utf-8")
    page = ctx.outdir / "report.html"
    page.write_text(to_html(report, ctx.outdir), encoding="utf-8")
    return [csv, md, page]
