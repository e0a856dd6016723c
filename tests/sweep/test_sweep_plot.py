"""vibrobed.figures.sweep_plot: the plots of a sweep carry exactly its table, and the theory curves
are the theory at their abscissae.

Fixtures are real sweeps (`run_spec`, 32-disk beds of a few time units). Artists are found by their
gid (module doc of sweep_plot); their data are compared with results.csv read back with pandas, and
the theory curves with `vibrobed.theory.solve` at the parameters of each abscissa.
"""

import math

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

import vibrobed.runner
from vibrobed.config import parse_config
from vibrobed.figures import sweep_plot
from vibrobed.sweep import load_spec, run_spec, theory_columns
from vibrobed.theory import solve

BED = {"system": {"kind": "bed", "n_disks": 32, "width": 10.0}, "physics": {"e": 0.9, "tc": 1e-5, "T": 2.0},
       "drive": {"U0": 1.0}, "run": {"seed": 3, "equilibrate": 2.0, "duration": 4.0, "sample_every": 1.0}}
CURVE = 4  # abscissae of a smooth curve besides the points: enough to test, cheap to solve (hydro)
OBS = ("T", "h", "x", "Cpp", "D", "S", "epsilon", "Tx", "Ty")


def sweep(directory, axes, mode="grid", replicas=1, base=BED):
    spec = load_spec({"base": base, "axes": axes, "sweep": {"mode": mode, "replicas": replicas}})
    run_spec(spec, directory, executor="serial")
    return pd.read_csv(directory / "results.csv")


def panels(fig):
    return [ax for ax in fig.axes if ax.get_visible() and ax.get_gid() != "key"]


def footnote(fig):
    return [t.get_text() for ax in fig.axes for t in ax.texts if t.get_gid() == "footnote"]


def legend(fig):
    key = [ax for ax in fig.axes if ax.get_gid() == "key"][0]
    return [t.get_text() for t in key.get_legend().get_texts()]


def figures(directory):
    figs = sweep_plot.make(directory, curve_points=CURVE)
    return figs


def by_gid(fig, gid):
    found = [a for ax in fig.axes for a in ax.get_children() if a.get_gid() == gid]
    return found


def one(fig, gid):
    found = by_gid(fig, gid)
    assert len(found) == 1, (gid, sorted({a.get_gid() for ax in fig.axes for a in ax.get_children() if a.get_gid()}))
    return found[0]


def bars(fig, gid):
    """(x, y - err, y + err) of the error bars of the errorbar series `gid`."""
    seg = np.array(one(fig, f"{gid}:err").get_segments())
    return seg[:, 0, 0], seg[:, 0, 1], seg[:, 1, 1]


def theory_at(config: dict, axis: str, value, model: str, key: str) -> float:
    """The theory, computed here from `solve` (not through sweep_plot or the table), at `config`
    with `axis` set to `value`."""
    section, field = axis.split(".")
    cfg = parse_config({**config, section: {**config.get(section, {}), field: value}})
    p, d = cfg.physics, cfg.drive_or_default
    try:
        sol = solve(cfg.system.n_disks / cfg.system.width, p.g, p.e, d.U0, sigma=p.sigma, drive=d.waveform,
                    model=model, mu=p.mu if p.mu > 0 else None)
    except Exception:  # noqa: BLE001 - no solution: the curve has a gap
        return math.nan
    return float(sol.T0 if key == "T" and not hasattr(sol, "T") else getattr(sol, key))


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    """2 x 2 grid over U0 and e, 2 replicas."""
    out = tmp_path_factory.mktemp("grid")
    table = sweep(out, {"drive.U0": [0.8, 1.2], "physics.e": [0.9, 0.95]}, replicas=2)
    figs = figures(out)
    yield out, table, figs
    for f in figs.values():
        plt.close(f)


def test_one_figure_per_axis_with_a_panel_per_observable(grid):
    out, table, figs = grid
    assert list(figs) == ["drive.U0", "physics.e"]
    for axis, fig in figs.items():
        assert [ax.get_xlabel() for ax in panels(fig)] == [axis] * len(OBS)
        assert len(panels(fig)) == len(OBS)  # T, h, x, Cpp, D, S, epsilon, Tx, Ty: all in the table


def test_replicas_and_their_means_are_the_table(grid):
    out, table, figs = grid
    for axis, other in (("drive.U0", "physics.e"), ("physics.e", "drive.U0")):
        fig = figs[axis]
        for value, rows in table.groupby(other, sort=False):
            label = f"{other} = {value:g}"
            for key in OBS:
                line = one(fig, f"sim:replicas:{key}:{label}")
                np.testing.assert_array_equal(line.get_xdata(), rows[axis].to_numpy())
                np.testing.assert_array_equal(line.get_ydata(), rows[key].to_numpy())
                x, lo, hi = bars(fig, f"sim:replicas:{key}:{label}")
                np.testing.assert_allclose(hi - lo, 2 * rows[f"{key}_err"].to_numpy(), rtol=1e-12)
                mean = one(fig, f"sim:mean:{key}:{label}")
                g = rows.groupby(axis, sort=False)[key]
                np.testing.assert_array_equal(mean.get_xdata(), list(g.groups))
                np.testing.assert_allclose(mean.get_ydata(), g.mean().to_numpy(), rtol=1e-14)
                _, lo, hi = bars(fig, f"sim:mean:{key}:{label}")
                # the spread of the replicas: std / sqrt(n) (n = 2 here)
                np.testing.assert_allclose((hi - lo) / 2, g.std(ddof=1).to_numpy() / math.sqrt(2), rtol=1e-12)
        names = legend(fig)
        assert [f"{other} = {v:g}" for v in table[other].unique()] == names[:2]
        assert "each replica (block error)" in names and "dense theory" in names


def test_theory_points_are_the_table_and_the_curves_the_theory_at_their_abscissae(grid):
    out, table, figs = grid
    config = {**BED, "physics": {**BED["physics"]}}
    for axis, other in (("drive.U0", "physics.e"), ("physics.e", "drive.U0")):
        fig = figs[axis]
        for value, rows in table.groupby(other, sort=False):
            label = f"{other} = {value:g}"
            pts = rows.drop_duplicates(axis)
            section, field = other.split(".")
            cfg = {**config, section: {**config[section], field: value}}
            for model in ("dense", "dilute", "hydro", "hydro-aniso"):
                for key in ("T", "h", "Cpp", "x", "D", "S", "epsilon"):
                    p = one(fig, f"theory:{model}:{key}:{label}:points")
                    np.testing.assert_array_equal(p.get_xdata(), pts[axis].to_numpy())
                    np.testing.assert_array_equal(p.get_ydata(), pts[f"theory_{model}_{key}"].to_numpy())
                    c = one(fig, f"theory:{model}:{key}:{label}:curve")
                    xs, ys = np.asarray(c.get_xdata()), np.asarray(c.get_ydata())
                    assert xs[0] == pts[axis].min() and xs[-1] == pts[axis].max() and len(xs) > len(pts)
                    assert set(pts[axis]) <= set(xs)  # the curve goes through the points' abscissae
                    if model.startswith("hydro") and key != "T":
                        continue  # one key of the hydrodynamic models suffices (each solve takes 0.1-0.2 s)
                    expected = [theory_at(cfg, axis, v, model, key) for v in xs]
                    np.testing.assert_allclose(ys, expected, rtol=1e-9, equal_nan=True)
                    at_points = {v: y for v, y in zip(xs, ys)}
                    np.testing.assert_allclose([at_points[v] for v in pts[axis]], pts[f"theory_{model}_{key}"],
                                               rtol=1e-12)


def test_which_axes_are_theory_inputs():
    """THEORY_INPUTS is what theory_columns reads: changing any of them changes the theory, changing
    another field does not (the figures draw a smooth curve exactly along these)."""
    base = theory_columns(BED)
    changed = {"drive.U0": 1.3, "physics.e": 0.8, "physics.g": 2.0, "physics.sigma": 1.1, "physics.mu": 0.05,
               "system.n_disks": 40, "system.width": 12.0}
    assert set(changed) == set(sweep_plot.THEORY_INPUTS)
    for path, value in changed.items():
        section, field = path.split(".")
        other = theory_columns({**BED, section: {**BED[section], field: value}})
        assert other["theory_dense_T"] != base["theory_dense_T"], path
    for path, value in {"physics.T": 7.0, "physics.tc": 0.0, "run.duration": 9.0, "drive.amplitude": 0.02,
                        "physics.e_wall": 0.9}.items():
        section, field = path.split(".")
        assert theory_columns({**BED, section: {**BED.get(section, {}), field: value}}) == base, path


def test_a_zip_sweep_is_one_series_along_each_axis(tmp_path):
    table = sweep(tmp_path, {"drive.U0": [0.6, 1.0, 1.6], "physics.T": [2.0, 5.0, 12.0]}, mode="zip")
    figs = figures(tmp_path)
    try:
        u0, T = figs["drive.U0"], figs["physics.T"]
        line = one(u0, "sim:replicas:T:")  # one series, no other axis naming it
        np.testing.assert_array_equal(line.get_xdata(), table["drive.U0"])
        np.testing.assert_array_equal(line.get_ydata(), table["T"])
        assert "physics.T varying with it" in u0._suptitle.get_text()
        assert not by_gid(u0, "sim:mean:T:")  # one replica: no means
        # U0 is a theory input: a smooth curve; physics.T (the initial temperature) is not: the
        # theory at the points, joined
        assert len(one(u0, "theory:dense:T::curve").get_xdata()) > 3
        c = one(T, "theory:dense:T::curve")
        np.testing.assert_array_equal(c.get_xdata(), table["physics.T"])
        np.testing.assert_array_equal(c.get_ydata(), table["theory_dense_T"])
        assert panels(T)[0].get_xscale() == "linear"  # 2 .. 12: less than a decade
    finally:
        for f in figs.values():
            plt.close(f)


def test_a_zip_of_two_theory_inputs_has_no_curve_that_holds_one_fixed(tmp_path):
    table = sweep(tmp_path, {"drive.U0": [0.8, 1.2], "physics.e": [0.95, 0.9]}, mode="zip")
    figs = figures(tmp_path)
    try:
        for axis in ("drive.U0", "physics.e"):
            c = one(figs[axis], "theory:dense:T::curve")
            order = np.argsort(table[axis].to_numpy())
            np.testing.assert_array_equal(c.get_xdata(), table[axis].to_numpy()[order])
            np.testing.assert_array_equal(c.get_ydata(), table["theory_dense_T"].to_numpy()[order])
    finally:
        for f in figs.values():
            plt.close(f)


def test_failed_points_are_left_out_and_named_in_the_footnote(tmp_path, monkeypatch):
    real = vibrobed.runner.run

    def broken(config, *args, **kwargs):
        if config["drive"]["U0"] == 1.2 and config["run"]["seed"] == 3:
            raise RuntimeError("the engine gave up")
        return real(config, *args, **kwargs)

    monkeypatch.setattr(vibrobed.runner, "run", broken)
    table = sweep(tmp_path, {"drive.U0": [0.8, 1.2]}, replicas=2)
    assert table["status"].tolist() == ["ok", "ok", "failed", "ok"]
    figs = figures(tmp_path)
    try:
        fig = figs["drive.U0"]
        ok = table[table["status"] == "ok"]
        line = one(fig, "sim:replicas:h:")
        np.testing.assert_array_equal(line.get_xdata(), ok["drive.U0"])
        np.testing.assert_array_equal(line.get_ydata(), ok["h"])
        mean = one(fig, "sim:mean:h:")  # U0 = 1.2 has one replica left: its mean is it, without spread
        np.testing.assert_allclose(mean.get_ydata(), [ok["h"].iloc[:2].mean(), ok["h"].iloc[2]], rtol=1e-14)
        note = footnote(fig)[0]
        assert note.startswith("Left out, 1 run(s) not ok: drive.U0 = 1.2, replica 0 (failed: RuntimeError: "
                               "the engine gave up)")
        # the theory is drawn at every point, the failed one too
        np.testing.assert_array_equal(one(fig, "theory:dense:h::points").get_xdata(), [0.8, 1.2])
    finally:
        for f in figs.values():
            plt.close(f)


def test_a_one_point_sweep_is_its_point_and_theory_without_a_curve(tmp_path):
    table = sweep(tmp_path, {"drive.U0": [1.0]})
    figs = figures(tmp_path)
    try:
        fig = figs["drive.U0"]
        line = one(fig, "sim:replicas:Cpp:")
        assert line.get_xdata().tolist() == [1.0] and line.get_ydata().tolist() == [table.loc[0, "Cpp"]]
        assert one(fig, "theory:dense:Cpp::points").get_ydata().tolist() == [table.loc[0, "theory_dense_Cpp"]]
        assert not by_gid(fig, "theory:dense:Cpp::curve")
        assert not footnote(fig)
    finally:
        for f in figs.values():
            plt.close(f)
    empty = tmp_path / "no-axes"
    sweep(empty, {})
    assert sweep_plot.make(empty) == {}


def test_plot_writes_one_png_per_axis_and_redraws(grid, tmp_path):
    out, table, _ = grid
    paths = sweep_plot.plot(out, tmp_path / "plots", curve_points=CURVE)
    assert [p.name for p in paths] == ["drive.U0.png", "physics.e.png"]
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == ["drive.U0.png", "physics.e.png"]
    first = paths[0].read_bytes()
    assert first[:8] == b"\x89PNG\r\n\x1a\n"
    paths[0].write_bytes(b"stale")
    sweep_plot.plot(out, tmp_path / "plots", curve_points=CURVE)
    assert paths[0].read_bytes() == first  # the same table draws the same picture
    with pytest.raises(ValueError, match="no results.csv"):
        sweep_plot.load(tmp_path)


def test_a_box_sweep_draws_the_box_observables_without_theory(tmp_path):
    box = {"system": {"kind": "box", "n_disks": 50, "phi": 0.3},
           "run": {"seed": 2, "equilibrate": 1.0, "duration": 4.0, "sample_every": 1.0}}
    table = sweep(tmp_path, {"system.phi": [0.2, 0.4]}, base=box)
    figs = figures(tmp_path)
    try:
        fig = figs["system.phi"]
        assert [ax.get_ylabel() for ax in panels(fig)] == ["Z = pA/(nT)", "collision rate", "T"]
        np.testing.assert_array_equal(one(fig, "sim:replicas:Z:").get_ydata(), table["Z"])
        assert not [a for ax in fig.axes for a in ax.get_children() if str(a.get_gid()).startswith("theory:")]
    finally:
        plt.close(fig)
