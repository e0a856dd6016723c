"""`vibrobed run CONFIG.toml --json` and TOML loading."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from vibrobed.config import ConfigError, load_config

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "box.toml"


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "vibrobed", "run", *args], capture_output=True, text=True)


def test_example_box_config_loads():
    cfg = load_config(EXAMPLE)
    assert cfg.system.kind == "box" and cfg.system.phi == 0.5


def test_run_json_prints_the_box_summary(tmp_path):
    cfg = tmp_path / "box.toml"
    cfg.write_text(
        '[system]\nkind = "box"\nn_disks = 400\nphi = 0.4\n'
        "[run]\nseed = 2\nequilibrate = 5.0\nduration = 20.0\nsample_every = 1.0\n"
    )
    out = run_cli(str(cfg), "--json")
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout.strip().splitlines()[-1])
    for key in ("Z", "collision_rate", "T", "energy_drift", "collisions", "events"):
        assert key in s
    assert s["T"] == pytest.approx(1.0, rel=1e-12)  # elastic: T is conserved exactly
    assert 2.5 < s["Z"] < 3.2 and abs(s["energy_drift"]) < 1e-12
    again = json.loads(run_cli(str(cfg), "--json").stdout.strip().splitlines()[-1])
    assert again["Z"] == s["Z"] and again["collisions"] == s["collisions"]  # same seed, same run


def test_run_rejects_a_bad_config_with_the_field_name(tmp_path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text('[system]\nkind = "box"\nn_disks = 400\nphi = 0.9\n')
    out = run_cli(str(cfg), "--json")
    assert out.returncode != 0
    assert "system.phi" in out.stderr


def test_toml_errors_are_config_errors(tmp_path):
    bad = tmp_path / "x.toml"
    bad.write_text("[system\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(bad)
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "missing.toml")
