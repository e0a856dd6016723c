"""BedAccumulator on synthetic sample streams whose averages, rates and errors are known."""

import io
import json
import math

import numpy as np
import pytest

from vibrobed.analysis import BedAccumulator, area_fraction_profile, rest_height
import vibrobed.theory

N_DISKS, WIDTH, SIGMA, G, E, U0 = 8, 4.0, 1.0, 2.0, 0.9, 1.5
RATES = {"energy_in_floor": 3.0, "energy_lost_pairs": 2.0, "energy_lost_floor": 0.25, "pair_collisions": 40.0, "floor_collisions": 10.0}


def configuration(k):
    """Sample k: velocities +-a, +-b about a drift (Tx = a^2, Ty = b^2 exactly), heights with mean h_k."""
    a = 1.0 + 0.5 * (k % 3)
    b = 0.5 + 0.25 * (k % 2)
    signs = np.array([1, -1] * (N_DISKS // 2), dtype=float)
    v = np.column_stack([0.3 + a * signs, -0.2 + b * np.roll(signs, 1)])
    h = 2.0 + 0.1 * math.sin(k)
    z = h + np.linspace(-1.5, 1.5, N_DISKS)
    return z, v, a * a, b * b, h


def counters_at(t, k):
    """Counters growing at RATES (per unit time) plus a bounded wiggle that changes block values."""
    wiggle = 0.05 * math.cos(3 * k)
    return {name: rate * t + wiggle * (name.startswith("energy")) for name, rate in RATES.items()}


def stream(acc, ks, dt=0.5):
    for k in ks:
        z, v, *_ = configuration(k)
        acc.add_sample(k * dt, z, v, counters_at(k * dt, k))


def make(**kw):
    return BedAccumulator(N_DISKS, WIDTH, SIGMA, G, E, U0, z_edges=np.arange(-1.0, 6.0, 0.1), **kw)


def test_rest_height_rows_of_close_packing():
    s3 = math.sqrt(3) / 2
    assert rest_height(1.0, 1.0) == 0.0
    assert rest_height(3.0, 1.0) == pytest.approx(s3)  # rows at 0, s3, 2 s3
    # 2.5 layers: rows 0 and s3 full, half a row at 2 s3
    assert rest_height(2.5, 1.0) == pytest.approx((0 + s3 + 0.5 * 2 * s3) / 2.5)
    assert rest_height(6.4, 0.5) == pytest.approx(rest_height(3.2, 1.0) * 0.5)
    assert rest_height is vibrobed.theory.rest_height  # one h0 for theory and analysis


def test_summary_means_rates_and_block_errors_are_exact():
    m, nb, dt = 32, 4, 0.5
    acc = make(n_blocks=nb)
    stream(acc, range(m + 1), dt)
    s = acc.summary()
    ks = np.arange(1, m + 1)  # sample 0 is the baseline
    tx = np.array([configuration(k)[2] for k in ks])
    ty = np.array([configuration(k)[3] for k in ks])
    h = np.array([configuration(k)[4] for k in ks])
    T = 0.5 * (tx.mean() + ty.mean())
    assert s["Tx"] == pytest.approx(tx.mean(), rel=1e-13)
    assert s["T"] == pytest.approx(T, rel=1e-13)
    assert s["h"] == pytest.approx(h.mean(), rel=1e-13)
    duration = m * dt
    assert s["duration"] == duration and s["n_samples"] == m
    wig = 0.05 * (math.cos(3 * m) - 1.0)
    S = (RATES["energy_in_floor"] * duration + wig) / duration / WIDTH
    D = (RATES["energy_lost_pairs"] * duration + wig) / duration / WIDTH
    assert s["S"] == pytest.approx(S, rel=1e-13)
    assert s["D"] == pytest.approx(D, rel=1e-13)
    assert s["floor_loss"] == pytest.approx((0.25 * duration + wig) / duration / WIDTH, rel=1e-12)
    assert s["collisions"] == 40 * duration and s["floor_collisions"] == 10 * duration
    assert s["collisions_by_kind"] == {"pair": 40 * duration, "floor": 10 * duration}
    assert s["collision_rate"] == pytest.approx(2 * 40.0 / N_DISKS)
    Nn = N_DISKS / WIDTH
    assert s["Cpp"] == pytest.approx(D / ((1 - E) * Nn**2 * SIGMA * G * math.sqrt(T / 2)), rel=1e-13)
    assert s["epsilon"] == pytest.approx(U0**2 / T, rel=1e-13)
    assert s["x"] == pytest.approx(2 * (h.mean() - rest_height(Nn, SIGMA)) / SIGMA, rel=1e-13)
    # block errors: 4 blocks of 8 intervals each
    blocks_T = 0.5 * (tx.reshape(nb, -1).mean(axis=1) + ty.reshape(nb, -1).mean(axis=1))
    assert s["T_err"] == pytest.approx(np.std(blocks_T, ddof=1) / 2, rel=1e-12)
    kb = np.arange(0, m + 1, m // nb)
    wig_b = 0.05 * np.cos(3 * kb)
    D_blocks = (RATES["energy_lost_pairs"] * np.diff(kb) * dt + np.diff(wig_b)) / (np.diff(kb) * dt) / WIDTH
    assert s["D_err"] == pytest.approx(np.std(D_blocks, ddof=1) / 2, rel=1e-10)
    assert s["collisions_err"] == pytest.approx(0.0, abs=1e-9)  # exactly linear counter
    cpp_blocks = D_blocks / ((1 - E) * Nn**2 * SIGMA * G * np.sqrt(blocks_T / 2))
    assert s["Cpp_err"] == pytest.approx(np.std(cpp_blocks, ddof=1) / 2, rel=1e-10)
    # the summary is plain JSON (what `vibrobed run --json` prints): no numpy types, no NaN
    assert json.loads(json.dumps(s, allow_nan=False)) == s
    assert all(type(v) in (float, int, dict, type(None)) for v in s.values())
    for key in ("T", "h", "D", "S", "Cpp", "x", "epsilon", "nu0", "collisions"):
        assert key in s and f"{key}_err" in s


def test_energy_balance_closes_for_consistent_bookkeeping():
    """Counters built from the energy changes themselves: the residual vanishes to round-off."""
    rng = np.random.default_rng(4)
    acc = make(n_blocks=4)
    cum = dict.fromkeys(RATES, 0.0)
    z = rng.uniform(0, 3, N_DISKS)
    v = rng.normal(size=(N_DISKS, 2))
    for k in range(41):
        if k:
            e_old = 0.5 * np.sum(v * v) + G * np.sum(z)
            z = rng.uniform(0, 3, N_DISKS)
            v = rng.normal(size=(N_DISKS, 2))
            gain = 0.5 * np.sum(v * v) + G * np.sum(z) - e_old
            lost_pairs, lost_floor = rng.uniform(0, 2), rng.uniform(0, 0.5)
            cum["energy_in_floor"] += gain + lost_pairs + lost_floor
            cum["energy_lost_pairs"] += lost_pairs
            cum["energy_lost_floor"] += lost_floor
        acc.add_sample(float(k), z, v, cum)
    s = acc.summary()
    assert abs(s["energy_balance"]) < 1e-12 * s["S"]
    assert s["energy_balance_err"] < 1e-12 * s["S"]
    assert s["energy_balance_steady"] == pytest.approx(s["dEdt"], abs=1e-12)


def test_drag_counter_gives_D_drag_and_enters_balance():
    acc = make(n_blocks=2)
    for k in range(5):
        z, v, *_ = configuration(0)
        c = {n: 0.0 for n in RATES}
        c["energy_in_floor"] = 5.0 * k
        c["energy_lost_drag"] = 5.0 * k
        acc.add_sample(float(k), z, v, c)
    s = acc.summary()
    assert s["D_drag"] == pytest.approx(5.0 / WIDTH)
    assert s["energy_balance"] == pytest.approx(0.0, abs=1e-14)
    with pytest.raises(ValueError, match="energy_lost_drag"):
        acc.add_sample(9.0, z, v, dict.fromkeys(RATES, 0.0))


def test_lid_counters_are_reported_and_balanced():
    acc = make(n_blocks=2)
    z, v, *_ = configuration(0)
    for k in range(5):
        c = dict.fromkeys(RATES, 0.0)
        c.update(energy_in_floor=3.0 * k, energy_lost_lid=1.0 * k, energy_lost_pairs=2.0 * k, lid_collisions=7.0 * k)
        acc.add_sample(float(k), z, v, c)
    s = acc.summary()
    assert s["lid_loss"] == pytest.approx(1.0 / WIDTH) and s["collisions_by_kind"]["lid"] == 28
    assert s["energy_balance"] == pytest.approx(0.0, abs=1e-14)


def test_measure_from_excludes_equilibration_but_keeps_time_series():
    acc = make(n_blocks=2, measure_from=2.0)
    stream(acc, range(11), dt=0.5)  # t = 0 .. 5; baseline t = 2
    s = acc.summary()
    assert s["t_start"] == 2.0 and s["t_end"] == 5.0 and s["n_samples"] == 6
    ts = acc.timeseries()
    assert ts["time"].size == 11
    np.testing.assert_allclose(ts["Tx"], [configuration(k)[2] for k in range(11)], rtol=1e-14)
    assert s["Tx"] == pytest.approx(np.mean([configuration(k)[2] for k in range(5, 11)]), rel=1e-13)


def test_profiles_are_time_averages_of_exact_area_profiles():
    acc = make(n_blocks=2)
    stream(acc, range(5))
    p = acc.profiles()
    expected = np.mean([area_fraction_profile(configuration(k)[0], 0.5, WIDTH, acc.z_edges) for k in range(1, 5)], axis=0)
    np.testing.assert_allclose(p["nu"], expected, rtol=1e-12, atol=1e-15)
    dz = np.diff(p["z_edges"])
    np.testing.assert_allclose(np.sum(p["nu"] * dz), N_DISKS * math.pi / 4 / WIDTH, rtol=1e-12)
    np.testing.assert_allclose(np.sum(p["nu_centre"] * dz), N_DISKS * math.pi / 4 / WIDTH, rtol=1e-12)
    np.testing.assert_allclose(np.sum(p["counts"]), N_DISKS)
    assert np.all(np.isfinite(p["nu_err"]))


def test_temperature_profile_uses_time_averaged_local_mean():
    """One bin, velocity +-1 about a mean that is 0 in one sample and 2 in the next: the
    time-averaged local mean is 1, so T_x = <v^2> - 1 = (1 + 5)/2 - 1 = 2."""
    acc = BedAccumulator(2, 1.0, 1.0, 1.0, 0.9, 1.0, z_edges=[0.0, 1.0], n_blocks=2, max_chunks=2)
    z = np.array([0.5, 0.5])
    zero = dict.fromkeys(RATES, 0.0)
    acc.add_sample(0.0, z, [[0, 0], [0, 0]], zero)
    acc.add_sample(1.0, z, [[1, 0], [-1, 0]], zero)
    acc.add_sample(2.0, z, [[3, 0], [1, 0]], zero)
    p = acc.profiles()
    assert p["Tx"][0] == pytest.approx(2.0) and p["Ty"][0] == 0.0


def test_nu0_extrapolates_exponential_profile_exactly():
    """Centres at the quantiles of an exponential density: nu(0) = (pi sigma^2/4) N / l."""
    n, width, ell = 20000, 100.0, 1.3
    q = (np.arange(n) + 0.5) / n
    z = -ell * np.log1p(-q)
    v = np.zeros((n, 2))
    v[::2, 0] = 1.0
    expected = math.pi / 4 * (n / width) / ell
    # coarse bins (b dz / 2 = 0.38): the sinh correction matters at the 2.5 % level
    for fit_height, bins in ((0.25, 5), (3.0, 3)):
        acc = BedAccumulator(n, width, 1.0, 1.0, 0.9, 1.0, z_edges=[-1.0, 40.0], n_blocks=2,
                             nu0_fit_height=fit_height, nu0_fit_bins=bins)
        zero = dict.fromkeys(RATES, 0.0)
        for k in range(3):
            acc.add_sample(float(k), z, v, zero)
        assert acc.summary()["nu0"] == pytest.approx(expected, rel=3e-3)


def test_nu0_counts_centres_below_floor_in_first_bin():
    acc = BedAccumulator(4, 2.0, 1.0, 1.0, 0.9, 1.0, z_edges=[-1.0, 5.0], n_blocks=2, nu0_fit_height=0.5, nu0_fit_bins=1)
    z = np.array([-0.01, 0.2, 0.4, 3.0])
    zero = dict.fromkeys(RATES, 0.0)
    v = np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]])
    for k in range(3):
        acc.add_sample(float(k), z, v, zero)
    assert acc.summary()["nu0"] == pytest.approx(3 * math.pi / 4 / (2.0 * 0.5))


def _roundtrip(state):
    buf = io.BytesIO()
    np.savez(buf, **state)
    buf.seek(0)
    return dict(np.load(buf))


def _equal(a, b):
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], np.ndarray):
            np.testing.assert_array_equal(a[k], b[k])
        else:
            assert a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]), k


@pytest.mark.parametrize("split", [1, 7, 40, 77])
def test_state_dict_resume_is_bit_identical(split):
    whole = make(n_blocks=4, max_chunks=4, measure_from=3.0)
    stream(whole, range(120))
    first = make(n_blocks=4, max_chunks=4, measure_from=3.0)
    stream(first, range(split))
    resumed = BedAccumulator.from_state_dict(_roundtrip(first.state_dict()))
    stream(resumed, range(split, 120))
    _equal(whole.summary(), resumed.summary())
    _equal(whole.profiles(), resumed.profiles())
    _equal(whole.timeseries(), resumed.timeseries())


def test_chunk_merging_keeps_totals():
    a = make(n_blocks=4, max_chunks=4)
    b = make(n_blocks=4, max_chunks=1000)
    stream(a, range(100))
    stream(b, range(100))
    pa, pb = a.profiles(), b.profiles()
    assert len(a._chunks) < 8
    np.testing.assert_allclose(pa["nu"], pb["nu"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(pa["T"], pb["T"], rtol=1e-12)


def test_bad_input_is_rejected_with_names():
    acc = make()
    z, v, *_ = configuration(0)
    with pytest.raises(ValueError, match="missing"):
        acc.add_sample(0.0, z, v, {"pair_collisions": 0})
    with pytest.raises(ValueError, match="z: expected shape"):
        acc.add_sample(0.0, z[:3], v, counters_at(0, 0))
    with pytest.raises(ValueError, match="non-finite"):
        acc.add_sample(0.0, np.full_like(z, np.nan), v, counters_at(0, 0))
    with pytest.raises(ValueError, match="non-finite"):
        acc.add_sample(0.0, z, v, dict(counters_at(0, 0), energy_in_floor=np.inf))
    assert acc.n_samples == 0  # rejected samples leave no trace
    acc.add_sample(0.0, z, v, counters_at(0, 0))
    with pytest.raises(ValueError, match="strictly increasing"):
        acc.add_sample(0.0, z, v, counters_at(0, 0))
    with pytest.raises(RuntimeError, match="n_blocks"):
        acc.summary()
    with pytest.raises(ValueError, match="e: pair restitution"):
        BedAccumulator(8, 4.0, 1.0, 1.0, 1.5, 1.0, z_edges=[0, 1])
    with pytest.raises(ValueError, match="z_edges"):
        BedAccumulator(8, 4.0, 1.0, 1.0, 0.5, 1.0)


def test_elastic_bed_has_no_cpp():
    acc = BedAccumulator(N_DISKS, WIDTH, SIGMA, G, 1.0, U0, z_edges=[-1.0, 6.0], n_blocks=2)
    stream(acc, range(5))
    s = acc.summary()
    assert s["Cpp"] is None and s["Cpp_err"] is None and s["T"] > 0


def test_barometric_ideal_gas_samples_recover_T_h_and_profile():
    """Independent samples of the exact ideal-gas equilibrium in gravity (z ~ Exp(T/g), v ~ N(0, T)):
    the accumulator must return T, h = T/g, nu_centre(z) = (pi/4) N g/T exp(-g z/T) and its nu0,
    each within a few of its own error bars."""
    rng = np.random.default_rng(12)
    n, width, g, T = 400, 100.0, 2.0, 1.5
    ell = T / g
    acc = BedAccumulator(n, width, 1.0, g, 0.9, 1.0, z_edges=np.arange(0.0, 8.0, 0.1), n_blocks=10)
    zero = dict.fromkeys(RATES, 0.0)
    for k in range(201):
        acc.add_sample(float(k), rng.exponential(ell, n), rng.normal(0.0, math.sqrt(T), (n, 2)), zero)
    s = acc.summary()
    for key, exact in (("T", T), ("Tx", T), ("Ty", T), ("h", ell), ("nu0", math.pi / 4 * (n / width) / ell)):
        assert abs(s[key] - exact) < 4 * s[f"{key}_err"], (key, s[key], exact, s[f"{key}_err"])
        assert s[f"{key}_err"] < 0.05 * exact
    p = acc.profiles()
    lo, hi = p["z_edges"][:-1], p["z_edges"][1:]
    expected = math.pi / 4 * (n / width) * (np.exp(-lo / ell) - np.exp(-hi / ell)) / (hi - lo)
    ok = p["z"] < 3.0  # well-populated bins
    pull = (p["nu_centre"][ok] - expected[ok]) / p["nu_centre_err"][ok]
    assert np.all(np.abs(pull) < 5) and abs(np.mean(pull)) < 0.5
    np.testing.assert_allclose(p["T"][ok], T, rtol=0.1)
    # independent samples: the blocking check agrees with the block errors
    for key in ("T", "h"):
        assert 0.6 < s[f"{key}_err_fp"] / s[f"{key}_err"] < 1.6


def test_default_z_edges_cover_the_lowest_disk_and_include_zero():
    from vibrobed.analysis import default_z_edges

    e = default_z_edges(1.0, 10.0, amplitude=0.01)
    assert e[0] <= -0.51 < e[1] and e[-1] >= 10.0
    np.testing.assert_allclose(np.diff(e), 0.05)
    assert np.min(np.abs(e)) < 1e-12


def test_last_sample_holds_the_instantaneous_observables():
    acc = make()
    assert acc.last_time is None
    z, v, tx, ty, h = configuration(4)
    acc.add_sample(2.0, z, v, counters_at(2.0, 4))
    last = acc.last_sample()
    assert acc.last_time == 2.0 and "time" not in last
    assert last["Tx"] == pytest.approx(tx) and last["Ty"] == pytest.approx(ty) and last["T"] == pytest.approx((tx + ty) / 2)
    assert last["h"] == pytest.approx(h)
    assert last["E"] == pytest.approx(0.5 * np.sum(v * v) + G * np.sum(z))
    assert last["pair_collisions"] == counters_at(2.0, 4)["pair_collisions"]


def test_engine_counters_maps_the_engine_names():
    from vibrobed.analysis import engine_counters

    c = {"pair": 10, "floor": 3, "lid": 1, "cross": 99, "events": 200}
    a = {"energy_in_floor": 2.5, "energy_lost_pairs": 1.5, "energy_lost_floor": 0.5, "virial": 7.0}
    out = engine_counters(c, a)
    assert out == {"pair_collisions": 10, "floor_collisions": 3, "lid_collisions": 1, "energy_in_floor": 2.5,
                   "energy_lost_pairs": 1.5, "energy_lost_floor": 0.5}
    acc = make(n_blocks=2)
    z, v, *_ = configuration(0)
    acc.add_sample(0.0, z, v, out)
    assert acc.last_sample()["lid_collisions"] == 1
