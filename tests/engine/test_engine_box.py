"""Box engine: exact two-body events, restitution and TC model, invariants, conservation,
reproducibility, synchronisation and bad input."""

import math

import numpy as np
import pytest

from vibrobed import _engine
from vibrobed.config import ConfigError
from vibrobed.simulation import Simulation, box_length


def box(n=400, phi=0.3, seed=1, e=1.0, tc=0.0):
    return Simulation({"system": {"kind": "box", "n_disks": n, "phi": phi},
                       "physics": {"e": e, "tc": tc}, "run": {"seed": seed}})


def test_head_on_collision_time_and_velocity_exchange(two_disk_box):
    eng = two_disk_box()
    eng.run_until(0.999)
    assert eng.counters()["pair"] == 0
    eng.run_until(1.5)  # contact at t = (3 - 1) / 2 = 1
    assert eng.counters()["pair"] == 1
    np.testing.assert_allclose(eng.velocities(), [[-1.0, 0.0], [1.0, 0.0]], atol=1e-15)
    np.testing.assert_allclose(eng.positions()[:, 0], [2.5, 4.5], rtol=1e-14)
    # They meet again through the periodic boundary: gap 10 - 2 - 1 = 7 closed at speed 2.
    eng.run_until(4.999)
    assert eng.counters()["pair"] == 1
    eng.run_until(5.001)
    assert eng.counters()["pair"] == 2
    assert eng.check_invariants(1e-12) == []


def test_restitution_and_energy_bookkeeping(two_disk_box):
    eng = two_disk_box(e=0.5)
    eng.run_until(2.0)
    v = eng.velocities()[:, 0]
    assert v == pytest.approx([-0.5, 0.5], abs=1e-15)  # relative normal velocity reversed times e
    assert eng.accumulators()["energy_lost_pairs"] == pytest.approx(0.75, rel=1e-14)
    assert eng.kinetic_energy() + eng.accumulators()["energy_lost_pairs"] == pytest.approx(1.0, rel=1e-14)


@pytest.mark.parametrize("tc,lost", [(10.0, 0.75), (0.0, 0.75 + 0.25 * 0.75 * 1.0)])
def test_tc_model_makes_a_quick_second_collision_elastic(two_disk_box, tc, lost):
    # After the first (inelastic) collision at t = 1 they separate at 0.5 each and meet again
    # through the boundary at t = 1 + 8 / 1 = 9: elastic if within tc of the previous one.
    eng = two_disk_box(e=0.5, tc=tc)
    eng.run_until(9.5)
    assert eng.counters()["pair"] == 2
    assert eng.accumulators()["energy_lost_pairs"] == pytest.approx(lost, rel=1e-13)


@pytest.mark.parametrize("phi", [0.01, 0.3, 0.7])
def test_invariants_hold_across_the_fluid_range(phi):
    sim = box(n=600, phi=phi)
    assert sim.check_invariants() == []
    sim.run(collisions=30_000)
    assert sim.check_invariants(1e-10) == []
    c = sim.counters()
    assert c["events"] == c["pair"] + c["cross"] + c["check"] + c["floor"] + c["lid"]
    assert c["pair"] == 30_000


@pytest.mark.parametrize("phi,e", [(0.05, 1.0), (0.3, 0.9), (0.65, 1.0)])
def test_event_queue_stays_consistent_between_synchronisations(phi, e):
    # Without sync the queue is never rebuilt: it then holds lazily deleted entries, buckets
    # whose 14 inline slots overflowed into chain blocks (about 2% of buckets at 8 events per
    # bucket) and the overflow list beyond the horizon. Each disk must still be pending exactly
    # once and the heap must hold the earliest event (check_invariants checks the queue).
    sim = box(n=2000, phi=phi, e=e, tc=1e-6 if e < 1.0 else 0.0)
    for _ in range(12):
        sim.run(until=sim.time + 0.3, sync=False)
        assert sim.check_invariants(1e-10) == []
    assert sim.counters()["events"] > 5 * 2000  # the calendar went through ~1000 buckets


def test_elastic_ten_million_collisions_conserve_energy_and_momentum():
    sim = box(n=1000, phi=0.5, seed=3)
    e0, p0 = sim.kinetic_energy(), np.array(sim.momentum())
    sim.run(collisions=10_000_000)
    assert sim.counters()["pair"] == 10_000_000
    assert abs(sim.kinetic_energy() / e0 - 1.0) < 1e-10
    # Momentum: each collision conserves it to one rounding of the velocities (~1e-16 each).
    assert np.all(np.abs(np.array(sim.momentum()) - p0) < 1e-9)
    assert sim.check_invariants(1e-10) == []


def test_inelastic_energy_balance_closes():
    sim = box(n=500, phi=0.2, e=0.8)
    sim.run(until=20.0)
    assert sim.kinetic_energy() < 0.5 * 500  # it cooled
    assert abs(sim.energy_drift()) < 1e-12


def test_same_seed_same_trajectory_and_different_seed_differs():
    a, b, c = box(seed=7), box(seed=7), box(seed=8)
    for s in (a, b, c):
        s.run(until=5.0)
    assert np.array_equal(a.positions(), b.positions())
    assert np.array_equal(a.velocities(), b.velocities())
    assert a.counters() == b.counters()
    assert not np.array_equal(a.positions(), c.positions())


def test_run_until_synchronises_and_run_collisions_counts_exactly():
    sim = box()
    sim.run(until=3.25)
    assert sim.time == 3.25
    state = sim.get_state()
    assert state["time"] == 3.25
    n0 = sim.counters()["pair"]
    sim.run(collisions=1234)
    assert sim.counters()["pair"] == n0 + 1234
    with pytest.raises(ValueError, match="until"):
        sim.run(until=1.0)
    with pytest.raises(ValueError, match="exactly one"):
        sim.run()


def test_initial_state_has_zero_momentum_exact_temperature_and_target_density():
    sim = Simulation({"system": {"kind": "box", "n_disks": 900, "phi": 0.45}, "physics": {"T": 2.5}})
    assert sim.temperature() == pytest.approx(2.5, rel=1e-13)
    assert np.allclose(sim.momentum(), 0.0, atol=1e-11)
    L = box_length(900, 0.45)
    assert 900 * math.pi / 4 / L**2 == pytest.approx(0.45, rel=1e-14)
    assert sim.width == pytest.approx(L)


@pytest.mark.parametrize("tc", [1e-4, 0.05])  # 0.05: the TC model acts often, so its clocks matter
def test_restart_from_state_is_bit_for_bit(tc):
    ref = box(n=500, phi=0.4, e=0.7, tc=tc)
    ref.run(until=4.0)
    state = ref.get_state()
    ref.run(until=9.0)
    resumed = box(n=500, phi=0.4, e=0.7, tc=tc)
    resumed.set_state(state)
    again = resumed.get_state()
    for key in ("x", "y", "vx", "vy", "last_collision", "count"):
        assert np.array_equal(again[key], state[key]), key
    resumed.run(until=9.0)
    assert np.array_equal(ref.positions(), resumed.positions())
    assert np.array_equal(ref.velocities(), resumed.velocities())
    assert ref.counters() == resumed.counters()
    assert ref.accumulators() == resumed.accumulators()


def _engine_args(x, y, vx=None, vy=None, r=None, L=10.0, **kw):
    n = len(x)
    return dict(geometry="box", width=L, height=L, g=0.0, e=kw.get("e", 1.0), e_wall=1.0,
                tc=kw.get("tc", 0.0), x=np.array(x, float), y=np.array(y, float),
                vx=np.zeros(n) if vx is None else np.array(vx, float),
                vy=np.zeros(n) if vy is None else np.array(vy, float),
                r=np.full(n, 0.5) if r is None else np.array(r, float))


@pytest.mark.parametrize(
    "args,match",
    [
        (_engine_args([1.0, 1.5], [1.0, 1.0]), "overlap"),
        (_engine_args([0.2, 9.9], [1.0, 1.0]), "overlap"),  # across the periodic boundary
        (_engine_args([11.0], [1.0]), "outside"),
        (_engine_args([float("nan")], [1.0]), "non-finite"),
        (_engine_args([1.0], [1.0], vx=[float("inf")]), "non-finite"),
        (_engine_args([1.0], [1.0], e=0.0), "e:"),
        (_engine_args([1.0], [1.0], e=1.2), "e:"),
        (_engine_args([1.0], [1.0], tc=-1.0), "tc:"),
        (_engine_args([1.0], [1.0], L=2.0), "too small"),
    ],
)
def test_bad_engine_input_is_rejected_with_a_named_reason(args, match):
    with pytest.raises(ValueError, match=match):
        _engine.Engine(**args)


@pytest.mark.parametrize(
    "cfg,match",
    [
        ({"system": {"kind": "box", "n_disks": 100, "phi": 0.75}}, "system.phi"),
        ({"system": {"kind": "box", "n_disks": 100, "phi": 0.005}}, "system.phi"),
        ({"system": {"kind": "box", "n_disks": 100}}, "system.phi"),
        ({"system": {"kind": "box", "n_disks": 100, "phi": 0.3}, "physics": {"e": 0.0}}, "physics.e"),
        ({"system": {"kind": "box", "n_disks": 100, "phi": 0.3}, "physics": {"tc": -1e-3}}, "physics.tc"),
        ({"system": {"kind": "box", "n_disks": 100, "phi": 0.3}, "physics": {"T": float("nan")}}, "physics.T"),
        ({"system": {"kind": "box", "n_disks": 100, "phi": 0.3, "wdith": 3}}, "system.wdith"),
        ({"system": {"kind": "box", "n_disks": 100, "phi": 0.3}, "drive": {"U0": 1.0}}, "drive"),
        ({"system": {"kind": "bed", "n_disks": 100}}, "system.width"),
    ],
)
def test_bad_config_is_rejected_naming_the_field(cfg, match):
    with pytest.raises(ConfigError, match=match):
        Simulation(cfg)


def test_state_with_a_pair_at_contact_restores_and_an_overlap_is_refused(two_disk_box):
    ref = two_disk_box()
    ref.run_until(1.0)  # stops exactly at the contact time: the pair touches (up to round-off)
    state = ref.get_state()
    fresh = two_disk_box()
    fresh.set_state(state)
    ref.run_until(7.0)
    fresh.run_until(7.0)
    assert np.array_equal(ref.positions(), fresh.positions())
    assert ref.counters() == fresh.counters()
    bad = dict(state)
    bad["x"] = np.array([3.0, 3.9])  # overlapping by 0.1
    with pytest.raises(ValueError, match="overlap"):
        two_disk_box().set_state(bad)
