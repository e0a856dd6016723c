"""Regression: a cooling bed on a static inelastic floor must never lose a disk through the floor.

Reported on an older engine: static floor, e = 0.9, e_w = 0.8, 320 disks, width 100, seed 3, a
disk fell below the floor near t = 13.7 (check_invariants: 'below the floor'). On the current
engine the bed cools (T from 1 to ~2e-3 by t = 14) with every disk on or above the floor; it goes
on to collapse near t = 20, which the engine reports as SimulationStuck.
"""

import numpy as np

from vibrobed.simulation import Simulation


def test_cooling_bed_on_static_inelastic_floor_keeps_every_disk_above_it():
    sim = Simulation({
        "system": {"kind": "bed", "n_disks": 320, "width": 100.0},
        "physics": {"e": 0.9, "e_wall": 0.8, "tc": 1e-5},
        "drive": {"waveform": "static"},
        "run": {"seed": 3},
    })
    lowest = np.inf
    for t in np.arange(0.5, 14.51, 0.5):
        sim.run(until=float(t))
        assert sim.check_invariants(1e-9) == [], t
        lowest = min(lowest, float(sim.positions()[:, 1].min()) - 0.5)
    assert lowest >= -1e-9  # centres never below the contact height sigma/2 of the floor at y = 0
    assert sim.temperature() < 0.01  # it really went through the dense, cold stage of the report
