"""The report of `vibrobed reproduce`: report.md / report.html / comparison.csv (smoke plan, serial)."""

import base64
import json
import re
from decimal import Decimal
from html.parser import HTMLParser

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from matplotlib.container import ErrorbarContainer

from vibrobed.cli import main
from vibrobed.figures import FIGURES, fig1, make, points
from vibrobed.figures._profiles import simulated_density_maximum, theory_density_maximum
from vibrobed.figures.pipeline import reproduce
from vibrobed.figures.report import comparison_table, fig5_models
from vibrobed.theory import solve

PROFILE = ("fig1", "fig2", "fig3")


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    ctx = reproduce(out, plan="smoke", executor="serial")
    return out, ctx


# ------------------------------------------------------------------------------ reading the report back
def md_tables(text: str) -> dict:
    """{tag: (columns, rows)} of the tables of report.md (each preceded by `<!-- table: TAG -->`)."""
    out, lines = {}, text.splitlines()
    for i, line in enumerate(lines):
        m = re.fullmatch(r"<!-- table: (.+) -->", line)
        if not m:
            continue
        body = []
        for row in lines[i + 1:]:
            if not row.startswith("|"):
                break
            body.append([c.strip() for c in re.split(r"(?<!\\)\|", row.strip())[1:-1]])
        out[m.group(1)] = (body[0], body[2:])
    return out


def close_to_printed(text: str, value: float) -> bool:
    """`text` is `value` rounded to the digits printed (half a unit of the last digit)."""
    d = Decimal(text)
    return abs(float(d) - value) <= 0.5 * 10.0 ** d.as_tuple().exponent * (1 + 1e-9) + 1e-12 * abs(value)


def check_err_cell(cell: str, value: float, err: float):
    v, e = cell.split(" ± ")
    assert close_to_printed(v, value) and close_to_printed(e, err), (cell, value, err)


def check_dev_cell(cell: str, dev: float, nsigma: float):
    star = cell.endswith("*")
    assert cell.rstrip("*").endswith("%")
    assert close_to_printed(cell.rstrip("*")[:-1], 100.0 * dev), (cell, dev)
    assert star == (abs(nsigma) <= 2.0), (cell, nsigma)


class _Html(HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.images, self.tables, self._cell = [], [], {}, None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        for key in ("src", "href"):
            if key in attrs:
                self.refs.append(attrs[key])
        if tag == "img":
            self.images.append(attrs["src"])
        if tag == "table":
            self._table = self.tables.setdefault(attrs.get("data-table"), [])
        if tag == "tr":
            self._table.append([])
        if tag in ("td", "th"):
            self._cell = ""

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self._table[-1].append(self._cell.strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


# ------------------------------------------------------------------------------ the tables are the CSVs
def test_markdown_tables_equal_comparison_csv(smoke):
    out, _ = smoke
    tables = md_tables((out / "report.md").read_text())
    rows = pd.read_csv(out / "comparison.csv")
    for name in PROFILE:
        cols, body = tables[f"comparison {name}"]
        d = rows[rows["figure"] == name].reset_index(drop=True)
        assert len(body) == len(d) > 4
        models = [c for c in cols[2:] if not c.endswith(" dev")]
        # hydro has the drag (Fig. 3); hydro-aniso has not yet
        assert models[:3] == ["dense", "dilute", "hydro"] and ("hydro-aniso" in models) == (name != "fig3")
        for cells, (_, r) in zip(body, d.iterrows()):
            row = dict(zip(cols, cells))
            check_err_cell(row["simulation"], r["sim"], r["sim_err"])
            for m in models:
                assert close_to_printed(row[m], r[m]), (name, r["quantity"], m)
                if r["quantity"] != "z_nu_max" or r[m] != 0:
                    check_dev_cell(row[f"{m} dev"], r[f"{m}_dev"], r[f"{m}_nsigma"])
    # Fig. 5: one row per point of fig5_sim.csv, the deviation computed here from the file itself
    cols, body = tables["comparison fig5"]
    sim = pd.read_csv(out / "fig5_sim.csv")
    assert len(body) == len(sim) >= 2
    for cells, (_, p) in zip(body, sim.iterrows()):
        row = dict(zip(cols, cells))
        assert row["set"] == p["set"] and close_to_printed(row["U0"], p["U0"])
        check_err_cell(row["x"], p["x"], p["x_err"])
        check_err_cell(row["Cpp"], p["Cpp"], p["Cpp_err"])
        assert close_to_printed(row["dense at x"], p["Cpp_theory_at_x"])
        dev = p["Cpp"] / p["Cpp_theory_at_x"] - 1
        check_dev_cell(row["dense dev"], dev, (p["Cpp"] - p["Cpp_theory_at_x"]) / p["Cpp_err"])


def test_comparison_rows_are_the_measured_and_theory_values(smoke):
    out, _ = smoke
    rows = pd.read_csv(out / "comparison.csv").set_index(["figure", "quantity"])
    summary = json.loads((out / "summary.json").read_text())
    for name in PROFILE:
        cmp, th = summary["simulation"][name], summary["profiles"][name]
        assert rows.loc[(name, "T"), "sim"] == pytest.approx(cmp["T"], rel=1e-9)
        assert rows.loc[(name, "T"), "dense"] == pytest.approx(th["dense"]["T0"], rel=1e-9)
        assert rows.loc[(name, "h"), "dilute"] == pytest.approx(cmp["h_dilute"], rel=1e-9)
        assert rows.loc[(name, "T"), "dense_dev"] == pytest.approx(cmp["T_rel_dense"], rel=1e-8)
        if name != "fig1":  # the same near-floor window (1 < z < 2) as points.profile_comparison
            assert rows.loc[(name, "nu_floor"), "sim"] == pytest.approx(cmp["nu_near_floor"], rel=1e-9)
            assert rows.loc[(name, "nu_floor"), "dense"] == pytest.approx(cmp["nu_near_floor_dense"], rel=1e-9)
    hydro = solve(**fig1.parameters(), model="hydro")
    assert rows.loc[("fig1", "T"), "hydro"] == pytest.approx(hydro.T, rel=1e-9)
    assert rows.loc[("fig1", "x"), "hydro"] == pytest.approx(hydro.x, rel=1e-9)
    # Fig. 3 has drag: D_drag and S against D = 2 mu N T0 instead of Cpp
    assert ("fig3", "Cpp") not in rows.index
    assert rows.loc[("fig3", "D_drag"), "dense"] == pytest.approx(2 * 0.1 * 20 * summary["profiles"]["fig3"]["dense"]["T0"])
    # Fig. 1's coarse bins (4.8 sigma): the near-floor value is the lowest bin
    p1 = pd.read_csv(out / "fig1_sim.csv")
    assert rows.loc[("fig1", "nu_floor"), "sim"] == pytest.approx(p1["nu"].iloc[0])
    assert rows.loc[("fig1", "nu_floor"), "z_to"] == pytest.approx(p1["z_hi"].iloc[0])


def test_paragraphs_are_made_from_the_numbers(smoke):
    out, _ = smoke
    text = (out / "report.md").read_text()
    rows = pd.read_csv(out / "comparison.csv").set_index(["figure", "quantity"])
    for name in ("fig1", "fig2"):
        r = rows.loc[(name, "T")]
        a = abs(100 * r["dense_dev"])
        pct = f"{a:.1f}%" if a < 10 else f"{a:.0f}%"
        word = "colder" if r["dense_dev"] < 0 else "hotter"
        if abs(r["dense_nsigma"]) > 2:
            assert f"{pct} {word} than the dense leading order (T = {r['dense']:.4g})" in text
    assert "The anisotropic hydrodynamic model is not in this figure: mu (viscous drag)" in text  # Fig. 3, said


def test_eps_scan_table_equals_the_csvs(smoke):
    out, _ = smoke
    cols, body = md_tables((out / "report.md").read_text())["comparison eps-scan"]
    rows = pd.read_csv(out / "comparison.csv")
    d = rows[rows["figure"] == "eps-scan"].reset_index(drop=True)
    sim = pd.read_csv(out / "eps_scan_sim.csv")
    assert len(body) == len(d) == 2 * len(sim) > 0
    models = [c for c in cols[3:] if not c.endswith(" dev")]
    from vibrobed.theory import MODELS

    assert models[:2] == ["dense", "dilute"] and "hydro" in models and set(models) <= set(MODELS)  # not T_err
    for cells, (_, r) in zip(body, d.iterrows()):
        row = dict(zip(cols, cells))
        p = sim[sim["eps"] == r["eps"]].iloc[0]
        q = r["quantity"]
        assert r["sim"] == p[q] and r["sim_err"] == p[f"{q}_err"]  # comparison.csv carries the CSV's numbers
        check_err_cell(row["simulation"], p[q], p[f"{q}_err"])
        for m in models:
            if pd.isna(p[f"{q}_{m}"]):  # no steady solution for that bed (eps = 1 for the hydro models)
                assert row[m] == "—" or row[m] == ""
                continue
            assert close_to_printed(row[m], p[f"{q}_{m}"])
            check_dev_cell(row[f"{m} dev"], p[q] / p[f"{q}_{m}"] - 1.0, r[f"{m}_nsigma"])


# ------------------------------------------------------------------------------ self-contained HTML
def test_html_is_self_contained_and_carries_the_same_tables(smoke):
    out, _ = smoke
    page = _Html()
    page.feed((out / "report.html").read_text())
    assert page.refs and all(ref.startswith("data:image/png;base64,") for ref in page.refs)  # no file, no link
    assert len(page.images) == len(FIGURES)
    for src, name in zip(page.images, FIGURES):
        png = base64.b64decode(src.split(",", 1)[1], validate=True)
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and png == (out / f"{name}.png").read_bytes()
    md = md_tables((out / "report.md").read_text())
    assert set(md) == set(page.tables)
    for tag, (cols, body) in md.items():
        html_rows = page.tables[tag]
        assert html_rows[0] == cols and html_rows[1:] == [[c.replace("\\|", "|") for c in r] for r in body], tag


def test_report_lists_version_engine_plan_seeds_and_timings(smoke):
    out, ctx = smoke
    from vibrobed import __version__, engine_identity

    t = md_tables((out / "report.md").read_text())
    about = dict(t["about"][1])
    assert about["vibrobed"] == __version__ and about["engine identity"] == engine_identity()
    plan = dict(t["plan"][1])
    assert set(plan) == set(points.PLANS["smoke"].__dataclass_fields__) and plan["ml_tau"] == str(points.PLANS["smoke"].ml_tau)
    cols, beds = t["beds"]
    assert [b[0] for b in beds] == [p.name for p in ctx.sweep.points]
    assert all(b[1] == str(p.config["run"]["seed"]) for b, p in zip(beds, ctx.sweep.points))
    timings = dict(t["timings"][1])
    assert {f"stage {s}" for s in ("theory", "simulation", "figures", "summary")} <= set(timings)
    assert float(timings["simulation: wall"].split()[0]) == pytest.approx(ctx.sim_report["wall_seconds"], abs=0.06)
    assert dict(t["options"][1])["plan"] == "smoke"
    # the exact parameters of each bed
    cols, (row,) = t["parameters fig3"]
    row = dict(zip(cols, row))
    assert row["mu"] == "0.1" and row["drive"] == "sine" and row["disks"] == "60" and row["N"] == "20"


def test_second_run_says_the_beds_were_reused(smoke, tmp_path):
    out, _ = smoke
    reproduce(out, plan="smoke", executor="serial")
    _, beds = md_tables((out / "report.md").read_text())["beds"]
    assert beds and all(b[2].startswith("stored") and b[3] == "—" for b in beds)


# ------------------------------------------------------------------------------ honest reports
def test_theory_only_report_has_no_simulation_tables(tmp_path):
    reproduce(tmp_path, simulate=False)
    text = (tmp_path / "report.md").read_text()
    t = md_tables(text)
    assert "Theory only (--theory-only)" in text and "beds" not in t and "comparison fig5" not in t
    rows = pd.read_csv(tmp_path / "comparison.csv")
    assert rows["sim"].isna().all() and set(rows["figure"]) == set(PROFILE)
    cols, body = t["comparison fig2"]
    assert "simulation" not in cols and not any(c.endswith(" dev") for c in cols)
    assert body[0][1] == f"{solve(**fig1.parameters() | {'U0': 1.0}).T0:.4g}"  # Fig. 2's dense T0


def test_failed_bed_is_listed_with_its_error(tmp_path, monkeypatch):
    real = points.plan_points

    def broken(plan, *args, **kwargs):
        pts = real(plan, *args, **kwargs)
        for p in pts:
            if p.name == "fig2":
                p.config["physics"]["e"] = 1.5
        return pts

    monkeypatch.setattr(points, "plan_points", broken)
    reproduce(tmp_path, plan="smoke", executor="serial")
    text = (tmp_path / "report.md").read_text()
    t = md_tables(text)
    (fig2_bed,) = [b for b in t["beds"][1] if b[0] == "fig2"]
    assert fig2_bed[2] == "failed" and "physics.e" in fig2_bed[4]
    assert "1 bed(s) failed" in text and "No simulation points: the bed failed:" in text
    cols, _ = t["comparison fig2"]
    assert "simulation" not in cols  # no column of missing data
    assert "simulation" in t["comparison fig1"][0]


def test_no_hydro_leaves_the_model_out(tmp_path):
    r = CliRunner().invoke(main, ["reproduce", "-o", str(tmp_path), "--theory-only", "--no-hydro"])
    assert r.exit_code == 0, r.output
    rows = pd.read_csv(tmp_path / "comparison.csv")
    assert "hydro" not in rows.columns and "dense" in rows.columns
    assert str(tmp_path / "report.html") in r.output


# ------------------------------------------------------------------------------ models found by name
def test_a_model_added_later_appears_by_itself():
    df = pd.DataFrame([{"figure": "fig2", "quantity": "T", "sim": 3.0, "sim_err": 0.01,
                        "dense": 3.2, "dense_dev": 3.0 / 3.2 - 1, "dense_nsigma": -20.0,
                        "hydro-aniso": 3.01, "hydro-aniso_dev": 3.0 / 3.01 - 1, "hydro-aniso_nsigma": -1.0}])
    t = comparison_table(df, "fig2")
    assert t.columns == ("quantity", "simulation", "dense", "dense dev", "hydro-aniso", "hydro-aniso dev")
    assert t.rows[0][-1] == "-0.3%*"  # within 2 errors
    cols = fig5_models(pd.DataFrame(columns=["Cpp", "Cpp_theory_at_x", "Cpp_hydro_at_x", "Cpp_err"]))
    assert cols == {"dense": "Cpp_theory_at_x", "hydro": "Cpp_hydro_at_x"}


# ------------------------------------------------------------------------------ Fig. 1: T(z) panel, maxima
def test_fig1_temperature_panel_and_density_maxima(smoke):
    out, _ = smoke
    sim = pd.read_csv(out / "fig1_sim.csv")
    fig = make("fig1", sim=sim, hydro=True)
    ax, axt = fig.axes
    hydro = fig._vibrobed_solutions["hydro"]
    for name in ("hydro", "hydro-aniso"):  # each model's T(z), exactly
        sol = fig._vibrobed_solutions[name]
        (line,) = [ln for ln in axt.get_lines() if ln.get_label().startswith(f"{name} $T")]
        z, T = line.get_data()
        assert np.allclose(T, sol.temperature(z)) and T[0] == pytest.approx(sol.T_floor, rel=1e-6)
    flat = [ln for ln in axt.get_lines() if "uniform" in ln.get_label()]
    assert len(flat) == 2 and all(np.ptp(ln.get_ydata()) == 0 for ln in flat)  # the leading order: uniform T0
    (bars,) = [c for c in axt.containers if isinstance(c, ErrorbarContainer)]
    zz, TT = bars.lines[0].get_data()
    keep = sim["T"].notna()
    assert np.array_equal(zz, sim["z"][keep]) and np.array_equal(TT, sim["T"][keep])
    # the leading order decays from the floor (uniform T); heat conduction puts a maximum above it
    z_top = 0.6 * max(fig._vibrobed_solutions[m].z_max for m in ("dense", "dilute"))
    assert not theory_density_maximum(fig._vibrobed_solutions["dense"], z_top).above_floor
    tm = theory_density_maximum(hydro, z_top)
    assert tm.above_floor and tm.z > 1.0
    stars = {ln.get_label().split()[0]: ln for ln in ax.get_lines() if ln.get_marker() == "*"}
    assert stars["hydro"].get_xdata()[0] == pytest.approx(tm.z) and stars["hydro"].get_ydata()[0] == pytest.approx(tm.nu)
    ta = theory_density_maximum(fig._vibrobed_solutions["hydro-aniso"], z_top)
    assert ta.above_floor and stars["hydro-aniso"].get_xdata()[0] == pytest.approx(ta.z)
    peak = simulated_density_maximum(sim)
    if peak.above_floor:
        assert stars["simulation"].get_xdata()[0] == peak.z and stars["simulation"].get_ydata()[0] == peak.nu
    plt.close(fig)
    # without the option: the paper's figure, one panel, no hydro line
    fig = make("fig1")
    assert len(fig.axes) == 1 and "hydro" not in fig._vibrobed_solutions
    plt.close(fig)


def test_simulated_maximum_needs_a_real_peak():
    z_lo = np.arange(0.0, 40.0, 1.0)
    zc = z_lo + 0.5
    flat = pd.DataFrame({"z_lo": z_lo, "z_hi": z_lo + 1, "z": zc, "nu": 0.3 * np.exp(-zc / 15), "nu_err": 0.001})
    assert not simulated_density_maximum(flat).above_floor  # falls from the floor
    bump = flat.assign(nu=flat["nu"] + 0.2 * np.exp(-(((zc - 15) / 5) ** 2)))
    m = simulated_density_maximum(bump)
    assert m.above_floor and abs(m.z - zc[np.argmax(bump["nu"])]) <= 1.0 and m.z_halfwidth == 1.5
    rng = np.random.default_rng(1)  # one noisy bin of a flat profile is no maximum
    noisy = flat.assign(nu=0.3 + rng.normal(0, 0.01, z_lo.size), nu_err=0.01)
    assert not simulated_density_maximum(noisy).above_floor
    assert simulated_density_maximum(flat[["z", "nu"]]) is None  # no bins given: nothing to say
