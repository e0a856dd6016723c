"""`vibrobed sweep SPEC.toml -o DIR`: the run, the files, resume, failures, --dry-run, errors, progress."""

import io
import re
import subprocess
import sys

import pandas as pd
import pytest
from click.testing import CliRunner
from rich.console import Console

import vibrobed.runner
from vibrobed.cli import main
from vibrobed.progress import SweepProgress
from vibrobed.sweep import load_spec, replica_seed

SPEC = """
[base.system]
kind = "bed"
n_disks = 32
width = 10.0
[base.physics]
e = 0.9
tc = 1e-5
T = 2.0
[base.run]
seed = 5
equilibrate = 2.0
duration = 4.0
sample_every = 1.0
[axes]
"drive.U0" = [0.5, 2.0]
[sweep]
replicas = 2
"""


def sweep(*args):
    return CliRunner().invoke(main, ["sweep", *map(str, args)])


@pytest.fixture
def spec_file(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(SPEC)
    return path


def test_a_sweep_writes_the_tables_and_a_second_run_reuses_every_point(spec_file, tmp_path, monkeypatch):
    out = tmp_path / "out"
    first = sweep(spec_file, "-o", out, "--serial", "--no-progress")
    assert first.exit_code == 0, first.output
    assert first.stdout.splitlines() == [str(out / "results.csv"), str(out / "results.parquet"),
                                         str(out / "plots" / "drive.U0.png")]
    lines = first.stderr.splitlines()
    assert [re.sub(r"ok \d+\.\d s$", "ok", line) for line in lines[:-1]] == [  # one line per point, in order
        "[1/4] drive.U0=0.5 replica=0: ok", "[2/4] drive.U0=0.5 replica=1: ok",
        "[3/4] drive.U0=2.0 replica=0: ok", "[4/4] drive.U0=2.0 replica=1: ok"]
    assert lines[-1].startswith("4 runs: 4 ok (0 from the store), 0 failed")
    table = pd.read_csv(out / "results.csv")
    assert table[["drive.U0", "replica"]].values.tolist() == [[0.5, 0], [0.5, 1], [2.0, 0], [2.0, 1]]
    assert table["seed"].tolist() == [5, replica_seed(5, 1), 5, replica_seed(5, 1)]
    assert (table["status"] == "ok").all() and table["T"].notna().all() and table["theory_dense_T"].notna().all()
    csv_bytes = (out / "results.csv").read_bytes()

    monkeypatch.setattr(vibrobed.runner, "run", lambda *a, **k: pytest.fail("a finished point ran again"))
    second = sweep(spec_file, "-o", out, "--serial", "--no-progress")
    assert second.exit_code == 0, second.output
    assert second.stderr.splitlines()[-1].startswith("4 runs: 4 ok (4 from the store), 0 failed")
    assert all(line.endswith(": ok stored") for line in second.stderr.splitlines()[:-1])
    assert (out / "results.csv").read_bytes() == csv_bytes


def test_a_failed_point_is_an_error_naming_it_and_is_run_again_next_time(spec_file, tmp_path, monkeypatch):
    out = tmp_path / "out"
    real = vibrobed.runner.run

    def broken(config, *a, **k):
        if config["drive"]["U0"] == 2.0 and config["run"]["seed"] == 5:
            raise RuntimeError("stuck at U0 = 2")
        return real(config, *a, **k)

    monkeypatch.setattr(vibrobed.runner, "run", broken)
    res = sweep(spec_file, "-o", out, "--serial", "--no-progress")
    assert res.exit_code == 1
    errors = [line for line in res.stderr.splitlines() if line.startswith("Error:")]
    assert errors == [f"Error: 1 point(s) failed (they are run again by the next sweep into {out}): "
                      "drive.U0=2.0 replica=0: RuntimeError: stuck at U0 = 2"]
    assert "[3/4] drive.U0=2.0 replica=0: failed" in res.stderr
    table = pd.read_csv(out / "results.csv")
    assert table["status"].tolist() == ["ok", "ok", "failed", "ok"]
    monkeypatch.setattr(vibrobed.runner, "run", real)
    again = sweep(spec_file, "-o", out, "--serial", "--no-progress")
    assert again.exit_code == 0, again.output
    assert "4 runs: 4 ok (3 from the store), 0 failed" in again.stderr
    assert (pd.read_csv(out / "results.csv")["status"] == "ok").all()


def test_ctrl_c_keeps_the_finished_points_and_says_how_to_continue(spec_file, tmp_path, monkeypatch):
    out = tmp_path / "out"
    real = vibrobed.runner.run

    def interrupted_at_U0_2(config, *a, **k):
        if config["drive"]["U0"] == 2.0:
            raise KeyboardInterrupt
        return real(config, *a, **k)

    monkeypatch.setattr(vibrobed.runner, "run", interrupted_at_U0_2)
    res = sweep(spec_file, "-o", out, "--serial", "--no-progress")
    assert res.exit_code == 1
    assert f"interrupted: the finished points are kept in {out / 'store'}" in res.stderr
    assert pd.read_csv(out / "results.csv")["status"].tolist() == ["ok", "ok", "pending", "pending"]
    assert len(list((out / "store").glob("*.json"))) == 2


def test_an_output_that_cannot_be_a_directory_fails_before_anything_runs(spec_file, tmp_path, monkeypatch):
    monkeypatch.setattr(vibrobed.runner, "run", lambda *a, **k: pytest.fail("a point ran"))
    target = tmp_path / "file"
    target.write_text("x")
    res = sweep(spec_file, "-o", target, "--serial")
    assert res.exit_code == 2 and "is a file" in res.stderr
    res = sweep(spec_file, "-o", target / "sub", "--serial")
    assert res.exit_code == 1 and res.stderr == f"Error: -o/--output {target / 'sub'}: Not a directory\n"


def test_dry_run_lists_the_points_and_seeds_and_runs_nothing(spec_file, tmp_path):
    out = tmp_path / "out"
    res = sweep(spec_file, "-o", out, "--dry-run")
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert lines[0] == f"{spec_file}: 2 point(s) x 2 replica(s) = 4 run(s) (mode grid)"
    assert lines[1].split() == ["point", "drive.U0", "replica", "seed"]
    assert [line.split() for line in lines[2:]] == [["1", "0.5", "0", "5"], ["1", "0.5", "1", str(replica_seed(5, 1))],
                                                    ["2", "2.0", "0", "5"], ["2", "2.0", "1", str(replica_seed(5, 1))]]
    assert not out.exists()


@pytest.mark.parametrize("edit, message", [
    (('"drive.U0"', '"drive.U00"'), "axes.drive.U00: unknown field 'U00' of [drive]"),
    (("[0.5, 2.0]", "[0.5, -2.0]"), "point 2 of 2 (drive.U0 = -2.0): invalid configuration: drive.U0: "),
    (("replicas = 2", "replicas = 2\nrepeats = 3"), "sweep.repeats: unknown key (allowed: mode, replicas)"),
    (("replicas = 2", 'replicas = 2\nmode = "zip"\n[axes.physics]\ne = [0.9]'),
     "sweep.mode = 'zip' takes the axes together, so they need equal lengths; got drive.U0: 2, physics.e: 1"),
    (("e = 0.9", "ee = 0.9"), "base.physics.ee: unknown key"),
    (("[sweep]", "[sweeps]"), "sweeps: unknown table (allowed: base, axes, sweep)"),
])
def test_a_bad_spec_is_one_error_line_naming_the_field(spec_file, tmp_path, edit, message):
    spec_file.write_text(SPEC.replace(*edit))
    res = sweep(spec_file, "-o", tmp_path / "out", "--serial")
    assert res.exit_code == 1
    assert res.stderr.splitlines() == [res.stderr.splitlines()[0]] and res.stderr.startswith(f"Error: {spec_file}: ")
    assert message in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "out").exists()  # nothing ran


def test_debug_shows_the_traceback_of_a_bad_spec(spec_file, tmp_path):
    spec_file.write_text(SPEC.replace('"drive.U0"', '"drive.U00"'))
    res = subprocess.run([sys.executable, "-m", "vibrobed", "--debug", "sweep", str(spec_file), "-o",
                          str(tmp_path / "o")], capture_output=True, text=True)
    assert res.returncode == 1 and "Traceback (most recent call last)" in res.stderr
    assert "SpecError" in res.stderr and "vibrobed/sweep/spec.py" in res.stderr


def test_a_missing_spec_and_conflicting_options(tmp_path, spec_file):
    res = sweep(tmp_path / "nope.toml", "-o", tmp_path / "out")
    assert res.exit_code == 1 and "config file not found" in res.stderr
    res = sweep(spec_file, "-o", tmp_path / "out", "--serial", "--workers", "2")
    assert res.exit_code == 2 and "give at most one of --serial, --scheduler, --workers" in res.stderr
    res = sweep(spec_file, "-o", tmp_path / "out", "--worker-timeout", "5")
    assert res.exit_code == 2 and "--worker-timeout needs --scheduler" in res.stderr
    res = sweep(spec_file)
    assert res.exit_code == 2 and "-o" in res.stderr
    res = sweep(spec_file, "-o", tmp_path / "out", "--scheduler", "myhost")  # Dask answers this one at once
    assert res.exit_code == 1
    assert res.stderr.startswith("Error: --scheduler: scheduler address 'myhost': missing port number")


def test_the_example_spec_is_the_central_set_over_U0_with_two_replicas():
    from pathlib import Path

    from vibrobed.theory import CENTRAL

    spec = load_spec(Path(__file__).parents[2] / "examples" / "sweep_ml_U0.toml")
    assert spec.replicas == 2 and "drive.U0" in spec.axes and spec.n_points >= 3
    for p in spec.points:
        c = p.config
        assert c["system"]["n_disks"] / c["system"]["width"] == CENTRAL["N"]
        assert (c["physics"]["e"], c["physics"]["g"]) == (CENTRAL["e"], CENTRAL["g"])


def test_the_progress_bar_counts_done_failed_and_cached_points():
    ticks = iter([0.0, 10.0, 20.0, 20.0, 20.0])
    out = io.StringIO()
    console = Console(file=out, force_terminal=True, width=150, color_system=None)
    with SweepProgress(4, console=console, clock=lambda: next(ticks)) as bar:
        assert bar.eta_text() == "-"  # nothing run yet
        bar.advance(ok=True, cached=True)
        bar.advance(ok=True, cached=False)  # at t = 10: one point run in 10 s, two left
        assert bar.eta_seconds() == pytest.approx(20.0 / 1 * 2)
        bar.advance(ok=False, cached=False)
    assert (bar.ok, bar.failed, bar.cached, bar.done) == (2, 1, 1, 3)
    text = out.getvalue()
    assert "3/4" in text and "ok 2 · failed 1 · cached 1" in text
    assert not SweepProgress(3, enabled=False).enabled
