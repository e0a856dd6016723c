"""End to end: a bed run killed (SIGKILL) after a checkpoint and resumed with `vibrobed run --resume`
gives bit for bit the file of an uninterrupted run; the killed file is intact up to the kill."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from vibrobed.io import H5MDReader, load_checkpoint, read_h5md

# 200 disks, N = 3.2, e = 0.95: about 2 s of CPU per run. A frame at every sample, so the writer is
# almost always in the middle of an append when the kill arrives.
CONFIG = """
[system]
kind = "bed"
n_disks = 200
width = 62.5
[physics]
e = 0.95
tc = 1e-5
[drive]
waveform = "symmetric-sawtooth"
U0 = 0.5
amplitude = 0.01
[run]
seed = 7
equilibrate = 20.0
duration = 100.0
sample_every = 0.5
checkpoint_every = 5.0
[output]
frame_every = 0.5
"""


def vibrobed_run(*args, **kw):
    return subprocess.run([sys.executable, "-m", "vibrobed", "run", *args], capture_output=True, text=True, **kw)


def last_json(stdout):
    d = json.loads(stdout.strip().splitlines()[-1])
    d.pop("cpu_seconds")  # the only field that depends on the machine
    return d


def assert_same_file(a, b):
    fa, fb = read_h5md(a), read_h5md(b)
    for key in ("steps", "times", "position", "velocity", "radius", "edges"):
        assert np.array_equal(fa[key], fb[key]), key
    assert fa["parameters"] == fb["parameters"] and fa["seed"] == fb["seed"]
    assert sorted(fa["observables"]) == sorted(fb["observables"])
    for name, (step, t, value) in fa["observables"].items():
        s2, t2, v2 = fb["observables"][name]
        assert np.array_equal(step, s2) and np.array_equal(t, t2) and np.array_equal(value, v2), name
    assert sorted(fa["profiles"]) == sorted(fb["profiles"]) and fa["profiles"]
    for key, arr in fa["profiles"].items():
        assert np.array_equal(arr, fb["profiles"][key], equal_nan=True), key
    assert fa["summary"] == fb["summary"] and fa["summary"] is not None


@pytest.mark.slow
def test_killed_and_resumed_run_equals_the_uninterrupted_run(tmp_path):
    cfg = tmp_path / "bed.toml"
    cfg.write_text(CONFIG)
    ref, cut = tmp_path / "ref.h5", tmp_path / "cut.h5"
    done = vibrobed_run(str(cfg), "--out", str(ref), "--json")
    assert done.returncode == 0, done.stderr
    reference = last_json(done.stdout)

    proc = subprocess.Popen([sys.executable, "-m", "vibrobed", "run", str(cfg), "--out", str(cut)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    ck = tmp_path / "cut.h5.ckpt"
    deadline = time.monotonic() + 60
    # kill once a checkpoint past equilibration exists, a little after it (frames beyond it written)
    while time.monotonic() < deadline and proc.poll() is None:
        if ck.exists() and load_checkpoint(ck)[1]["time"] >= 30.0:
            time.sleep(0.3)
            break
        time.sleep(0.02)
    assert proc.poll() is None, "the run finished before it could be killed: make it longer"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    t_ck = load_checkpoint(ck)[1]["time"]

    # what the killed run wrote opens and is the reference up to where it stopped
    with H5MDReader(cut) as r, H5MDReader(ref) as rr:
        n = r.n_frames
        assert n >= 2 * t_ck + 1  # a frame every 0.5 from t = 0 up to the checkpoint at least
        assert n < rr.n_frames and r.summary() is None
        assert np.array_equal(r.times, rr.times[:n])
        for i in (0, n // 2, n - 1):
            assert np.array_equal(r.frame(i).position, rr.frame(i).position)
            assert np.array_equal(r.frame(i).velocity, rr.frame(i).velocity)
        _, t_obs, T_obs = r.observable("T")
        _, _, T_ref = rr.observable("T")
        assert np.array_equal(T_obs, T_ref[: T_obs.size])

    # no silent overwrite: a plain rerun refuses and leaves the file alone
    before = cut.read_bytes()
    again = vibrobed_run(str(cfg), "--out", str(cut))
    assert again.returncode != 0 and "--resume" in again.stderr and "--overwrite" in again.stderr
    assert cut.read_bytes() == before

    resumed = vibrobed_run(str(cfg), "--out", str(cut), "--resume", "--json")
    assert resumed.returncode == 0, resumed.stderr
    assert last_json(resumed.stdout) == reference
    assert_same_file(cut, ref)
