"""`vibrobed plot FILE.h5` and vibrobed.figures.run_plot: the figure carries exactly the file's data.

Fixtures are real runs written by the runner (32 disks, seconds of simulated time). Artists are
found by their gid (see the module doc of run_plot) and compared with the H5MD datasets read
directly with h5py, and the theory lines with `solve(...)` at the parameters of the config.
"""

import json
import math
import shutil

import h5py
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from PIL import Image

from vibrobed.cli import main
from vibrobed.figures import run_plot
from vibrobed.runner import run
from vibrobed.theory import solve

N_DISKS, WIDTH, E, U0, EQUILIBRATE, DURATION = 32, 10.0, 0.95, 0.5, 2.0, 6.0


def bed_toml(e=E, U0=U0, seed=3):
    return f"""
[system]
kind = "bed"
n_disks = {N_DISKS}
width = {WIDTH}
[physics]
e = {e}
tc = 1e-5
[drive]
U0 = {U0}
amplitude = 0.01
[run]
seed = {seed}
equilibrate = {EQUILIBRATE}
duration = {DURATION}
sample_every = 0.5
"""


BOX_TOML = """
[system]
kind = "box"
n_disks = 50
phi = 0.3
[physics]
e = 1.0
[run]
seed = 1
equilibrate = 1.0
duration = 4.0
sample_every = 0.5
"""


def _run(tmp_path_factory, name, toml):
    d = tmp_path_factory.mktemp(name)
    cfg = d / f"{name}.toml"
    cfg.write_text(toml)
    out = d / f"{name}.h5"
    run(cfg, out, progress=False)
    return out


@pytest.fixture(scope="module")
def bed(tmp_path_factory):
    return _run(tmp_path_factory, "bed", bed_toml())


@pytest.fixture(scope="module")
def bed_fig(bed):
    fig = run_plot.make(bed)
    yield fig
    plt.close(fig)


def artist(fig, gid):
    found = [a for ax in fig.axes for a in (*ax.lines, *ax.collections, *ax.patches, *ax.texts) if a.get_gid() == gid]
    assert len(found) == 1, f"{len(found)} artists with gid {gid!r}"
    return found[0]


def artists(fig, gid):
    return [a for ax in fig.axes for a in (*ax.lines, *ax.collections, *ax.patches, *ax.texts) if a.get_gid() == gid]


def band_vertices(coll) -> np.ndarray:
    return np.concatenate([p.vertices for p in coll.get_paths()])


def assert_band(coll, x, lo, hi):
    """The band's outline is exactly the points (x, lo) and (x, hi) of the finite bins."""
    v = band_vertices(coll)
    ok = np.isfinite(lo) & np.isfinite(hi)
    want = np.concatenate([np.column_stack([x[ok], lo[ok]]), np.column_stack([x[ok], hi[ok]])])
    # every wanted point is a vertex, and every vertex is a wanted point
    for pts, of in ((want, v), (v, want)):
        d = np.min(np.abs(pts[:, None, 0] - of[None, :, 0]) + np.abs(pts[:, None, 1] - of[None, :, 1]), axis=1)
        assert np.max(d) < 1e-12


def table_text(fig) -> str:
    return artist(fig, "table").get_text()


def span_x(patch) -> tuple[float, float]:
    v = patch.get_patch_transform().transform(patch.get_path().vertices)
    return float(v[:, 0].min()), float(v[:, 0].max())


# ----------------------------------------------------------------------------------------- profiles
@pytest.mark.parametrize("key", ["nu_centre", "nu", "T", "Tx", "Ty"])
def test_profile_lines_and_bands_are_the_files_profiles(bed, bed_fig, key):
    with h5py.File(bed, "r") as f:
        prof = {k: f[f"observables/profiles/{k}"][()] for k in ("z", key, f"{key}_err")}
    line = artist(bed_fig, f"profile:{key}")
    np.testing.assert_array_equal(line.get_xdata(), prof["z"])  # sigma = 1: z/sigma = z
    np.testing.assert_array_equal(line.get_ydata(), prof[key])  # NaN bins stay NaN (gaps)
    y, err = prof[key], prof[f"{key}_err"]
    assert_band(artist(bed_fig, f"band:{key}"), prof["z"], y - err, y + err)
    assert np.isfinite(y).sum() > 10  # the run did fill bins: the comparison is not of empty arrays


def test_theory_lines_are_solve_at_the_runs_parameters(bed_fig):
    N = N_DISKS / WIDTH
    for model in ("dense", "dilute", "hydro"):
        sol = solve(N=N, g=1.0, e=E, U0=U0, sigma=1.0, drive="symmetric-sawtooth", model=model)
        line = artist(bed_fig, f"theory:nu:{model}")
        z = np.asarray(line.get_xdata())
        assert z[0] == 0.0 and z[-1] > 3.0
        np.testing.assert_allclose(line.get_ydata(), sol.profile(z), rtol=1e-13)
        # leading order: one T0; hydrodynamics: its T(z)
        T_want = sol.temperature(z) if model == "hydro" else np.full(z.size, sol.T0)
        np.testing.assert_allclose(artist(bed_fig, f"theory:T:{model}").get_ydata(), T_want, rtol=1e-13)
        assert artist(bed_fig, f"theory:Tt:{model}").get_ydata()[0] == sol.T0
        assert artist(bed_fig, f"theory:S:{model}").get_ydata()[0] == sol.S
        assert f"{sol.T0:.4g}" in table_text(bed_fig)
    assert not [a for a in bed_fig.axes[0].lines if (a.get_gid() or "").startswith("nosolution:")]
    hydro_T = artist(bed_fig, "theory:T:hydro").get_ydata()
    assert np.ptp(hydro_T) > 0.1  # a real T(z), not a constant


def test_theory_parameters_come_from_the_files_config(bed):
    p = run_plot.theory_parameters(run_plot.load(bed))
    assert p == {"N": N_DISKS / WIDTH, "g": 1.0, "e": E, "sigma": 1.0, "U0": U0, "drive": "symmetric-sawtooth"}


# -------------------------------------------------------------------------------------- time series
def test_time_series_are_the_files_observables(bed, bed_fig):
    with h5py.File(bed, "r") as f:
        obs = {k: (f[f"observables/{k}/time"][()], f[f"observables/{k}/value"][()])
               for k in ("T", "Tx", "Ty", "energy_in_floor", "energy_lost_pairs")}
        summary = json.loads(f["observables/summary"].attrs["json"])
    for key in ("T", "Tx", "Ty"):
        line = artist(bed_fig, f"series:{key}")
        np.testing.assert_array_equal(line.get_xdata(), obs[key][0])
        np.testing.assert_array_equal(line.get_ydata(), obs[key][1])
    for key, counter in (("S", "energy_in_floor"), ("D", "energy_lost_pairs")):
        t, c = obs[counter]
        line = artist(bed_fig, f"series:{key}")
        assert line.get_drawstyle() == "steps-pre"  # the rate of (t[k-1], t[k]] is drawn up to t[k]
        np.testing.assert_array_equal(line.get_xdata(), t[1:])
        np.testing.assert_allclose(line.get_ydata(), np.diff(c) / np.diff(t) / WIDTH, rtol=1e-14)
        # the window average and its error band are the summary's
        mean = artist(bed_fig, f"mean:{key}")
        assert list(mean.get_xdata()) == [summary["t_start"], summary["t_end"]]
        assert list(mean.get_ydata()) == [summary[key]] * 2
        v = band_vertices(artist(bed_fig, f"meanband:{key}"))
        assert np.isclose(v[:, 1].min(), summary[key] - summary[f"{key}_err"])
        assert np.isclose(v[:, 1].max(), summary[key] + summary[f"{key}_err"])
    # no drag, elastic floor: their all-zero rates are not drawn
    assert not artists(bed_fig, "series:D_drag") and not artists(bed_fig, "series:floor_loss")


def test_interval_rates_average_to_the_summary_over_the_measurement_window(bed, bed_fig):
    """The per-interval rates, weighted by their intervals, give the summary's S and D, and the
    samples of T after the baseline give its T: the drawn series and the window are the summary's."""
    summary = run_plot.load(bed).summary
    for key in ("S", "D"):
        line = artist(bed_fig, f"series:{key}")
        t_right, rate = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
        dt = np.diff(np.concatenate([[t_right[0] - 0.5], t_right]))  # sample_every = 0.5
        inside = t_right > summary["t_start"]
        assert math.isclose(np.sum(rate[inside] * dt[inside]) / np.sum(dt[inside]), summary[key], rel_tol=1e-12)
    line = artist(bed_fig, "series:T")
    t, T = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
    assert math.isclose(np.mean(T[t > summary["t_start"]]), summary["T"], rel_tol=1e-12)


def test_windows_are_marked_at_the_configs_times(bed_fig):
    for gid, want in (("window:equilibration", (0.0, EQUILIBRATE)),
                      ("window:measurement", (EQUILIBRATE, EQUILIBRATE + DURATION))):
        spans = artists(bed_fig, gid)
        assert len(spans) == 2  # on both time-series panels
        for patch in spans:
            assert span_x(patch) == pytest.approx(want, abs=1e-12)
            assert patch.axes.get_xlim() == pytest.approx((0.0, EQUILIBRATE + DURATION))


def test_table_holds_the_summary_with_errors(bed, bed_fig):
    s = run_plot.load(bed).summary
    text = table_text(bed_fig)
    for key in ("T", "h", "Cpp", "x"):
        assert f"{s[key]:.4g} ± {s[f'{key}_err']:.2g}" in text
    assert "32 disks, width 10" in text and "U0 = 0.5" in text


# ------------------------------------------------------------------------------ theory without solution
def test_a_bed_too_cold_for_the_dense_theory_is_noted_not_raised(tmp_path_factory):
    path = _run(tmp_path_factory, "cold", bed_toml(U0=0.05))
    fig = run_plot.make(path)
    try:
        assert not artists(fig, "theory:nu:dense") and not artists(fig, "theory:T:dense")
        assert artist(fig, "nosolution:dense").get_label().startswith("dense theory: no solution")
        assert "dense theory: no solution: bed too cold/heavy for closure 'paper'" in " ".join(table_text(fig).split())
        assert "hydro theory: no solution: bed too cold/heavy" in " ".join(table_text(fig).split())
        # the dilute theory has a solution here and is still drawn
        sol = solve(N=N_DISKS / WIDTH, g=1.0, e=E, U0=0.05, model="dilute")
        line = artist(fig, "theory:nu:dilute")
        np.testing.assert_allclose(line.get_ydata(), sol.profile(np.asarray(line.get_xdata())), rtol=1e-13)
    finally:
        plt.close(fig)


def test_an_elastic_bed_has_no_theory_and_says_why(tmp_path_factory, tmp_path):
    path = _run(tmp_path_factory, "elastic", bed_toml(e=1.0))
    out = run_plot.plot(path, tmp_path / "el.png")
    assert out.exists()
    fig = run_plot.make(path)
    try:
        assert not [a for ax in fig.axes for a in ax.lines if (a.get_gid() or "").startswith("theory:")]
        text = " ".join(table_text(fig).split())
        assert "dense theory: no solution: e = 1 (elastic disks) without drag" in text
        assert "dilute theory: no solution: e = 1" in text
        assert "hydro theory: no solution: e = 1" in text
    finally:
        plt.close(fig)


def test_a_run_with_drag_draws_D_drag_and_the_theory_with_mu(tmp_path_factory):
    path = _run(tmp_path_factory, "drag", bed_toml().replace("tc = 1e-5", "tc = 1e-5\nmu = 0.05"))
    with h5py.File(path, "r") as f:
        t, lost = f["observables/energy_lost_drag/time"][()], f["observables/energy_lost_drag/value"][()]
        summary = json.loads(f["observables/summary"].attrs["json"])
    fig = run_plot.make(path)
    try:
        line = artist(fig, "series:D_drag")
        np.testing.assert_allclose(line.get_ydata(), np.diff(lost) / np.diff(t) / WIDTH, rtol=1e-14)
        assert np.all(np.asarray(line.get_ydata()) > 0)  # drag removes energy in every interval
        assert artist(fig, "mean:D_drag").get_ydata()[0] == summary["D_drag"]
        sol = solve(N=N_DISKS / WIDTH, g=1.0, e=E, U0=U0, mu=0.05)
        th = artist(fig, "theory:nu:dense")
        np.testing.assert_allclose(th.get_ydata(), sol.profile(np.asarray(th.get_xdata())), rtol=1e-13)
        assert sol.T0 != solve(N=N_DISKS / WIDTH, g=1.0, e=E, U0=U0).T0  # mu changed the theory
        hyd = solve(N=N_DISKS / WIDTH, g=1.0, e=E, U0=U0, mu=0.05, model="hydro")  # hydro has the drag too
        th = artist(fig, "theory:nu:hydro")
        np.testing.assert_allclose(th.get_ydata(), hyd.profile(np.asarray(th.get_xdata())), rtol=1e-13)
        assert hyd.D_drag > 0
    finally:
        plt.close(fig)


# ---------------------------------------------------------------------------------------------- box
def test_a_box_file_gets_its_time_series(tmp_path_factory):
    path = _run(tmp_path_factory, "box", BOX_TOML)
    with h5py.File(path, "r") as f:
        t, T = f["observables/T/time"][()], f["observables/T/value"][()]
        pairs = f["observables/pair_collisions/value"][()]
        summary = json.loads(f["observables/summary"].attrs["json"])
    fig = run_plot.make(path)
    try:
        line = artist(fig, "series:T")
        np.testing.assert_array_equal(line.get_xdata(), t)
        np.testing.assert_array_equal(line.get_ydata(), T)
        rate = artist(fig, "series:collision_rate")
        np.testing.assert_allclose(rate.get_ydata(), 2.0 * np.diff(pairs) / np.diff(t) / 50, rtol=1e-14)
        assert artist(fig, "mean:collision_rate").get_ydata()[0] == summary["collision_rate"]
        assert f"{summary['Z']:.4g} ± {summary['Z_err']:.2g}" in table_text(fig)
        assert span_x(artists(fig, "window:measurement")[0]) == pytest.approx((1.0, 5.0))
        assert not artists(fig, "profile:nu")
    finally:
        plt.close(fig)


# ---------------------------------------------------------------------------------------------- CLI
MAGIC = {".png": b"\x89PNG", ".pdf": b"%PDF", ".svg": b"<?xml"}


@pytest.mark.parametrize("suffix", [".png", ".pdf", ".svg"])
def test_cli_writes_the_format_of_the_suffix(bed, tmp_path, suffix):
    out = tmp_path / f"run{suffix}"
    res = CliRunner().invoke(main, ["plot", str(bed), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert res.output.strip() == str(out)
    assert out.read_bytes()[:5].startswith(MAGIC[suffix])
    if suffix == ".png":
        with Image.open(out) as im:
            assert im.width > 1500 and im.height > 900
    if suffix == ".svg":  # the gids become element ids a reader of the SVG can find
        assert 'id="theory:nu:dense"' in out.read_text()
    assert [p.name for p in tmp_path.iterdir()] == [out.name]  # no temporary file left


def test_cli_refuses_to_overwrite_without_the_flag(bed, tmp_path):
    out = tmp_path / "run.png"
    out.write_bytes(b"old picture")
    res = CliRunner().invoke(main, ["plot", str(bed), "-o", str(out)])
    assert res.exit_code == 1
    assert res.output.strip() == f"Error: {out}: exists; pass --overwrite (overwrite=True) to replace it"
    assert out.read_bytes() == b"old picture"
    with pytest.raises(run_plot.PlotExists):
        run_plot.plot(bed, out)
    res = CliRunner().invoke(main, ["plot", str(bed), "-o", str(out), "--overwrite"])
    assert res.exit_code == 0, res.output
    assert out.read_bytes()[:4] == MAGIC[".png"]


def _one_error_line(res) -> str:
    assert res.exit_code == 1, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), res.output
    assert "Traceback" not in res.output and "bug in vibrobed" not in res.output
    return lines[0]


def test_cli_bad_files_are_one_clear_line_and_keep_the_old_picture(bed, tmp_path):
    out = tmp_path / "old.png"
    out.write_bytes(b"old picture")
    runner = CliRunner()

    def attempt(path):
        line = _one_error_line(runner.invoke(main, ["plot", str(path), "-o", str(out), "--overwrite"]))
        assert out.read_bytes() == b"old picture"  # a failed plot destroys nothing
        return line

    text = tmp_path / "notes.h5"
    text.write_text("not hdf5")
    assert attempt(text) == f"Error: {text}: not an HDF5 file (vibrobed writes its output as H5MD)"

    no_prof = tmp_path / "no_profiles.h5"
    shutil.copy(bed, no_prof)
    with h5py.File(no_prof, "r+") as f:
        del f["observables/profiles"]
    line = attempt(no_prof)
    assert line.startswith(f"Error: {no_prof}: no profiles (/observables/profiles)")

    part = tmp_path / "part_profiles.h5"
    shutil.copy(bed, part)
    with h5py.File(part, "r+") as f:
        del f["observables/profiles/Tx_err"]
    assert attempt(part).startswith(f"Error: {part}: /observables/profiles has no 'Tx_err'")

    no_T = tmp_path / "no_T.h5"
    shutil.copy(bed, no_T)
    with h5py.File(no_T, "r+") as f:
        del f["observables/T"]
    assert attempt(no_T).startswith(f"Error: {no_T}: no time series /observables/T;")

    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = 1
    assert attempt(foreign) == f"Error: {foreign}: not an H5MD file (no /h5md group)"

    assert "a directory" in attempt(tmp_path)


def test_cli_bad_output_names_are_one_line(bed, tmp_path):
    runner = CliRunner()
    line = _one_error_line(runner.invoke(main, ["plot", str(bed), "-o", str(tmp_path / "run.jpg")]))
    assert line == f"Error: {tmp_path / 'run.jpg'}: the picture must end in .png, .pdf, .svg"
    missing = tmp_path / "nowhere" / "run.png"
    line = _one_error_line(runner.invoke(main, ["plot", str(bed), "-o", str(missing)]))
    assert line == f"Error: {missing}: the directory {missing.parent} does not exist"


def test_a_file_without_summary_is_drawn_without_window_averages(bed, tmp_path):
    """A run still going (or killed) after its first checkpoint in the window has profiles and time
    series but no summary yet: the figure shows them, without the window averages."""
    path = tmp_path / "running.h5"
    shutil.copy(bed, path)
    with h5py.File(path, "r+") as f:
        del f["observables/summary"]
        t, T = f["observables/T/time"][()], f["observables/T/value"][()]
    fig = run_plot.make(path)
    try:
        np.testing.assert_array_equal(artist(fig, "series:T").get_ydata(), T)
        assert not [a for a in artists(fig, "mean:T") + artists(fig, "mean:S")]
        assert [ln for ln in table_text(fig).splitlines() if ln.startswith("T ")][0].split()[1] == "-"
    finally:
        plt.close(fig)


# ------------------------------------------------------------------ a sweep directory (figures.sweep_plot)
SWEEP_SPEC = f"""
[base.system]
kind = "bed"
n_disks = {N_DISKS}
width = {WIDTH}
[base.physics]
e = 0.9
tc = 1e-5
T = 2.0
[base.run]
seed = 5
equilibrate = {EQUILIBRATE}
duration = {DURATION}
sample_every = 1.0
[axes]
"drive.U0" = [0.8, 1.2]
"""


def test_cli_sweep_draws_its_plots_and_plot_dir_redraws_them(tmp_path):
    """`vibrobed sweep` writes DIR/plots/<axis>.png (not with --no-plots); `vibrobed plot DIR [-o OUT]`
    draws them from results.csv; the points in the picture are the table's."""
    from vibrobed.figures import sweep_plot

    spec = tmp_path / "spec.toml"
    spec.write_text(SWEEP_SPEC)
    runner = CliRunner()
    bare = tmp_path / "bare"
    res = runner.invoke(main, ["sweep", str(spec), "-o", str(bare), "--serial", "--no-progress", "--no-plots"])
    assert res.exit_code == 0, res.output
    assert res.stdout.splitlines() == [str(bare / "results.csv"), str(bare / "results.parquet")]
    assert not (bare / "plots").exists()

    res = runner.invoke(main, ["plot", str(bare)])
    assert res.exit_code == 0, res.output
    png = bare / "plots" / "drive.U0.png"
    assert res.stdout.splitlines() == [str(png)]
    assert Image.open(png).format == "PNG"
    assert _one_error_line(runner.invoke(main, ["plot", str(bare), "-o", str(spec)])) == (
        f"Error: {spec}: not a directory; the plots of a sweep go into a directory (one PNG per axis)")

    out = tmp_path / "out"
    res = runner.invoke(main, ["sweep", str(spec), "-o", str(out), "--serial", "--no-progress"])
    assert res.exit_code == 0, res.output
    assert res.stdout.splitlines()[-1] == str(out / "plots" / "drive.U0.png")
    drawn = (out / "plots" / "drive.U0.png").read_bytes()
    (out / "plots" / "drive.U0.png").write_bytes(b"stale")
    res = runner.invoke(main, ["sweep", str(spec), "-o", str(out), "--serial", "--no-progress"])  # all stored
    assert res.exit_code == 0 and "2 ok (2 from the store)" in res.stderr
    assert (out / "plots" / "drive.U0.png").read_bytes() == drawn  # redrawn: the same table, the same picture

    fig = sweep_plot.make(out, curve_points=3)["drive.U0"]
    try:
        table = pd.read_csv(out / "results.csv")
        line = [a for ax in fig.axes for a in ax.get_children() if a.get_gid() == "sim:replicas:T:"][0]
        np.testing.assert_array_equal(line.get_ydata(), table["T"])
    finally:
        plt.close(fig)


def test_cli_plot_of_a_directory_errors_are_one_line(tmp_path):
    runner = CliRunner()
    assert _one_error_line(runner.invoke(main, ["plot", str(tmp_path)])) == (
        f"Error: {tmp_path}: no results.csv; `vibrobed plot DIR` draws a directory of `vibrobed sweep`")
    spec = tmp_path / "spec.toml"
    spec.write_text(SWEEP_SPEC.split("[axes]")[0])
    sweep_dir = tmp_path / "one"
    res = runner.invoke(main, ["sweep", str(spec), "-o", str(sweep_dir), "--serial", "--no-progress"])
    assert res.exit_code == 0 and not (sweep_dir / "plots").exists()  # no axes: nothing to draw against
    assert _one_error_line(runner.invoke(main, ["plot", str(sweep_dir)])) == (
        f"Error: {sweep_dir}: the sweep has no axes; there is nothing to draw against")
    res = runner.invoke(main, ["plot", str(sweep_dir), "--closure", "henderson"])
    assert res.exit_code == 2 and "--closure is for a run file" in res.output


def test_cli_a_run_file_needs_an_output(bed):
    res = CliRunner().invoke(main, ["plot", str(bed)])
    assert res.exit_code == 2 and "-o/--out FILE.png is needed for a run file" in res.output
