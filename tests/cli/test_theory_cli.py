"""The `theory`, `figure` and `reproduce` commands as a user would call them."""

import json
import math

import pytest
from click.testing import CliRunner

from vibrobed.cli import main
from vibrobed.theory import solve

REQUIRED = {"T0", "epsilon", "nu0", "h", "h0", "x", "S", "D", "Cpp"}


def run(*args):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


def test_theory_json_has_the_interface_keys_and_the_solver_values():
    r = run("theory", "--N", "3.2", "--g", "1", "--e", "0.95", "--U0", "1", "--json")
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert REQUIRED <= set(data)
    s = solve(3.2, 1.0, 0.95, 1.0)
    for k in REQUIRED:
        assert data[k] == pytest.approx(getattr(s, k), rel=1e-15)


def test_theory_options_reach_the_solver():
    r = run("theory", "--N", "20", "--g", "20", "--U0", "5", "--mu", "0.1", "--drive", "sine", "--closure",
            "henderson", "--json")
    data = json.loads(r.output)
    s = solve(20, 20, U0=5, mu=0.1, drive="sine", closure="henderson")
    assert data["T0"] == pytest.approx(s.T0) and data["Cpp"] is None and data["closure"] == "henderson"
    d = json.loads(run("theory", "--N", "3.2", "--g", "1", "--e", "0.95", "--U2", "0.5", "--model", "dilute",
                       "--json").output)
    assert d["T0"] == pytest.approx(4 * math.sqrt(2) / math.pi * 0.5 / (3.2 * (1 - 0.95**2)))


def test_theory_table_is_readable():
    r = run("theory", "--N", "0.65", "--g", "1", "--e", "0.95", "--U0", "1")
    assert r.exit_code == 0
    for word in ("T0", "nu0", "Cpp", "centre of mass", "warning"):
        assert word in r.output


def test_theory_reads_a_simulation_config(tmp_path):
    cfg = tmp_path / "run.toml"
    cfg.write_text('[system]\nkind = "bed"\nn_disks = 320\nwidth = 100.0\n[physics]\ng = 1.0\ne = 0.95\n'
                   '[drive]\nwaveform = "sine"\nU0 = 1.0\n')
    data = json.loads(run("theory", "--config", str(cfg), "--json").output)
    assert data["N"] == pytest.approx(3.2) and data["T0"] == pytest.approx(solve(3.2, 1, 0.95, 1.0, drive="sine").T0)


def test_theory_asymmetric_drive_uses_the_rising_floor_source_and_paper_stays_selectable(tmp_path):
    base = ["theory", "--N", "3.2", "--g", "1", "--e", "0.95", "--U0", "1", "--drive", "asymmetric-sawtooth", "--json"]
    auto = json.loads(run(*base).output)
    assert auto["source"] == "rising-floor" and auto["S"] == pytest.approx(3.2, rel=1e-15)
    assert auto["T0"] == pytest.approx(solve(3.2, 1.0, 0.95, 1.0, drive="asymmetric-sawtooth").T0, rel=1e-15)
    paper = json.loads(run(*base, "--source", "paper").output)
    assert paper["source"] == "paper" and paper["T0"] == pytest.approx(solve(3.2, 1.0, 0.95, 1.0).T0, rel=1e-15)
    cfg = tmp_path / "run.toml"
    cfg.write_text('[system]\nkind = "bed"\nn_disks = 320\nwidth = 100.0\n[physics]\ng = 1.0\ne = 0.95\n'
                   '[drive]\nwaveform = "asymmetric-sawtooth"\nU0 = 1.0\n')
    assert json.loads(run("theory", "--config", str(cfg), "--json").output)["T0"] == pytest.approx(auto["T0"], rel=1e-15)
    bad = CliRunner().invoke(main, [*base[:-3], "--drive", "sine", "--source", "rising-floor"])
    assert bad.exit_code != 0 and "source 'rising-floor'" in bad.output


@pytest.mark.parametrize(
    "args,message",
    [
        (["--N", "3.2", "--g", "1", "--e", "1.5", "--U0", "1"], "e (coefficient of restitution) must be in (0, 1]"),
        (["--N", "3.2", "--g", "1", "--e", "0.95", "--U0", "0.1"], "coldest admissible state has T0 = 0.15"),
        (["--N", "3.2", "--g", "1", "--e", "0.95"], "exactly one of U0"),
        (["--g", "1", "--e", "0.95", "--U0", "1"], "missing --N"),
        (["--N", "3.2", "--g", "1", "--e", "0.95", "--U0", "1", "--closure", "vdw"], "Invalid value for '--closure'"),
    ],
)
def test_theory_errors_exit_nonzero_with_a_clear_message(args, message):
    r = CliRunner().invoke(main, ["theory", *args])
    assert r.exit_code != 0
    assert message in r.output


def test_figure_writes_png_and_pdf(tmp_path):
    for name, ext in (("fig2", "png"), ("fig4", "pdf")):
        out = tmp_path / f"{name}.{ext}"
        r = run("figure", name, "-o", str(out))
        assert r.exit_code == 0 and out.stat().st_size > 10_000
    assert out.read_bytes()[:4] == b"%PDF"
    bad = CliRunner().invoke(main, ["figure", "fig9", "-o", str(tmp_path / "x.png")])
    assert bad.exit_code != 0 and "fig9" in bad.output
    bad = CliRunner().invoke(main, ["figure", "fig1", "-o", str(tmp_path / "x.jpg")])
    assert bad.exit_code != 0 and ".png" in bad.output


def test_reproduce_writes_figures_and_summary(tmp_path):
    r = run("reproduce", "-o", str(tmp_path / "out"), "--quick", "--theory-only")  # simulations: test_reproduce.py
    assert r.exit_code == 0, r.output
    out = tmp_path / "out"
    for f in ("fig1.png", "fig2.png", "fig3.png", "fig4.png", "summary.json", "theory_family.csv"):
        assert (out / f).stat().st_size > 0, f
    summary = json.loads((out / "summary.json").read_text())
    assert summary["profiles"]["fig2"]["dense"]["T0"] == pytest.approx(solve(**_fig2()).T0, rel=1e-15)
    assert set(summary["family"]) == {"central", "N+", "N-", "g+", "g-", "e+", "e-"}


def _fig2():
    from vibrobed.figures import fig2

    return fig2.parameters()


def test_cli_choices_are_the_names_the_theory_accepts():
    from vibrobed import cli
    from vibrobed.theory import CLOSURES, DRIVES, MODELS, SOURCES

    assert sorted(cli.CLOSURE_NAMES) == sorted(CLOSURES)
    assert sorted(cli.DRIVE_NAMES) == sorted(DRIVES)
    assert sorted(cli.MODEL_NAMES) == sorted(MODELS)
    assert sorted(cli.SOURCE_NAMES) == sorted(SOURCES)


def test_theory_hydro_json_has_the_stable_keys_and_takes_the_hydro_options():
    args = ["theory", "--N", "3", "--g", "1", "--e", "0.905504", "--U0", "6", "--model", "hydro", "--json"]
    data = json.loads(run(*args).output)
    for key in ("T", "T0", "T_floor", "h", "h0", "x", "Cpp", "D", "S", "nu0", "epsilon"):
        assert data[key] is not None, key
    s = solve(3.0, 1.0, 0.905504, 6.0, model="hydro")
    assert data["T"] == pytest.approx(s.T, rel=1e-12) and data["floor"] == "leading"
    kin = json.loads(run(*args, "--floor", "kinetic", "--top", "knudsen", "--transport", "dilute").output)
    s = solve(3.0, 1.0, 0.905504, 6.0, model="hydro", floor="kinetic", top="knudsen", transport="dilute")
    assert kin["T"] == pytest.approx(s.T, rel=1e-12) and kin["floor"] == "kinetic" and kin["top"] == "knudsen"
    drag = json.loads(run("theory", "--N", "20", "--g", "20", "--U0", "5", "--mu", "0.1", "--drive", "sine",
                          "--model", "hydro", "--json").output)
    assert drag["D_drag"] == pytest.approx(2 * 0.1 * 20 * drag["T"], rel=1e-7) and drag["Cpp"] is None


def test_theory_hydro_options_are_refused_for_the_leading_order_models(tmp_path):
    r = CliRunner().invoke(main, ["theory", "--N", "3", "--g", "1", "--e", "0.9", "--U0", "1", "--floor", "leading"])
    assert r.exit_code != 0 and "floor" in r.output and "hydro" in r.output
    cfg = tmp_path / "t.toml"
    cfg.write_text('[theory]\nN = 3.0\ng = 1.0\ne = 0.905504\nU0 = 6.0\nmodel = "hydro"\nfloor = "kinetic"\n')
    data = json.loads(run("theory", "--config", str(cfg), "--json").output)
    assert data["floor"] == "kinetic"
