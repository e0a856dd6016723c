"""Exact disk-area profiles, centre densities and temperature profiles on known configurations."""

import numpy as np
import pytest

from vibrobed.analysis import (
    area_fraction_profile,
    centre_area_fraction_profile,
    disk_area_in_bins,
    temperature,
    temperature_components,
    temperature_profile,
    centre_of_mass,
    bed_energy,
)


def cap_area(r, height):
    """Circular cap of the given height, textbook formula (independent of the code's)."""
    d = r - height
    return r * r * np.arccos(d / r) - d * np.sqrt(r * r - d * d)


def test_single_disk_matches_cap_and_band_areas():
    r, y0 = 0.5, 2.3
    edges = np.array([y0 - r - 0.2, y0 - r + 0.15, y0 - 0.1, y0 + 0.1, y0 + r - 0.3, y0 + r + 1.0])
    area = disk_area_in_bins([y0], r, edges)
    bottom_cap = cap_area(r, 0.15)
    top_cap = cap_area(r, 0.3)
    band = np.pi * r * r - cap_area(r, r - 0.1) * 2  # central band |y - y0| < 0.1
    lower_mid = np.pi * r * r - bottom_cap - band - top_cap
    expected = [bottom_cap, (np.pi * r * r - band) / 2 - bottom_cap, band, lower_mid - ((np.pi * r * r - band) / 2 - bottom_cap), top_cap]
    np.testing.assert_allclose(area, expected, rtol=1e-13, atol=1e-15)


def test_single_disk_against_raster_integration():
    r, y0 = 0.7, 0.123
    edges = np.linspace(-1.0, 1.0, 9)
    ys = np.linspace(-1.0, 1.0, 2_000_001)  # midpoint chord-length integration
    mid = 0.5 * (ys[:-1] + ys[1:])
    chord = 2 * np.sqrt(np.clip(r * r - (mid - y0) ** 2, 0, None))
    expected = np.array([chord[(mid >= a) & (mid < b)].sum() * (ys[1] - ys[0]) for a, b in zip(edges[:-1], edges[1:])])
    np.testing.assert_allclose(disk_area_in_bins([y0], r, edges), expected, atol=1e-9)


def test_total_area_accounted_for_with_per_disk_radii_and_uneven_bins():
    rng = np.random.default_rng(7)
    n, width = 500, 20.0
    y = rng.uniform(0.0, 15.0, n)
    r = rng.uniform(0.3, 0.6, n)
    edges = np.cumsum(np.r_[-1.0, rng.uniform(0.01, 0.2, 200)])
    assert edges[-1] > 16.0
    nu = area_fraction_profile(y, r, width, edges)
    np.testing.assert_allclose(np.sum(nu * np.diff(edges)), np.sum(np.pi * r * r) / width, rtol=1e-13)
    assert np.all(nu >= 0)


def test_area_outside_the_edges_is_not_counted():
    # a disk centred on the top edge: exactly half of it lies inside
    area = disk_area_in_bins([1.0], 0.5, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(area.sum(), np.pi * 0.25 / 2, rtol=1e-14)
    assert disk_area_in_bins([10.0], 0.5, [0.0, 1.0]).sum() == 0.0


def test_uniform_random_positions_give_flat_profile():
    rng = np.random.default_rng(3)
    n, width, height, r = 200_000, 50.0, 20.0, 0.5
    y = rng.uniform(0.0, height, n)
    edges = np.linspace(r, height - r, 39)  # bins away from the ends see a uniform density
    nu = area_fraction_profile(y, r, width, edges)
    expected = n * np.pi * r * r / (width * height)
    # each bin holds about n*dz/height centres' worth of area: Poisson relative error
    rel = 1 / np.sqrt(n * (edges[1] - edges[0]) / height)
    assert np.all(np.abs(nu / expected - 1) < 5 * rel)
    assert abs(nu.mean() / expected - 1) < 5 * rel / np.sqrt(edges.size - 1)


def test_centre_area_fraction_counts_centres():
    y = np.array([0.05, 0.15, 0.15, 0.95, 2.0])
    nu = centre_area_fraction_profile(y, 0.5, 4.0, [0.0, 0.1, 0.2, 1.0])
    a = np.pi * 0.25
    np.testing.assert_allclose(nu, [a / (4 * 0.1), 2 * a / (4 * 0.1), a / (4 * 0.8)])


def test_bad_edges_and_width_are_rejected():
    with pytest.raises(ValueError, match="edges"):
        area_fraction_profile([0.0], 0.5, 1.0, [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="width"):
        area_fraction_profile([0.0], 0.5, -1.0, [0.0, 1.0])
    with pytest.raises(ValueError, match="radius"):
        area_fraction_profile([0.0], 0.0, 1.0, [0.0, 1.0])


def test_temperature_profile_about_local_mean_velocity():
    edges = np.array([0.0, 1.0, 2.0])
    # bin 0: vx = 3 +- 1, vy = -2 +- 0.5; bin 1: vx = -1 +- 2, vy = 0 +- 1
    y = np.array([0.5, 0.5, 0.5, 0.5, 1.5, 1.5, 1.5, 1.5])
    v = np.array([[4, -1.5], [2, -2.5], [4, -2.5], [2, -1.5], [1, 1], [-3, -1], [1, -1], [-3, 1]], dtype=float)
    t, tc, counts = temperature_profile(y, v, edges)
    np.testing.assert_allclose(tc, [[1.0, 0.25], [4.0, 1.0]], rtol=1e-14)
    np.testing.assert_allclose(t, [0.625, 2.5])
    np.testing.assert_array_equal(counts, [4, 4])
    empty = temperature_profile([0.5], [[1.0, 1.0]], [0.0, 1.0, 2.0])[0]
    assert empty[0] == 0.0 and np.isnan(empty[1])


def test_global_temperature_centre_of_mass_energy():
    v = np.array([[1.0, 2.0], [3.0, 2.0], [2.0, 0.0], [2.0, 4.0]]) + 10.0  # drift removed
    np.testing.assert_allclose(temperature_components(v), [0.5, 2.0])
    assert temperature(v) == pytest.approx(1.25, rel=1e-14)
    assert centre_of_mass([0.0, 1.0, 5.0]) == 2.0
    assert bed_energy([1.0, 2.0], [[1.0, 0.0], [0.0, 2.0]], g=2.0) == pytest.approx(0.5 + 2.0 + 6.0)


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(
    ys=st.lists(st.floats(-3.0, 3.0), min_size=1, max_size=20),
    r=st.floats(0.05, 1.5),
    cuts=st.lists(st.floats(-2.0, 2.0), min_size=1, max_size=12, unique=True),
)
def test_area_between_any_edges_equals_difference_of_segment_areas(ys, r, cuts):
    """For every disk, the area in [a, b) is A(b - y) - A(a - y) with A the textbook cap area."""
    edges = np.sort(np.r_[cuts, -2.5, 2.5])
    edges = edges[np.r_[True, np.diff(edges) > 1e-9]]

    def below(s):  # area of the disk below offset s, from the cap formula
        s = np.clip(s, -r, r)
        return np.where(s < 0, cap_area(r, r + s), np.pi * r * r - cap_area(r, r - s))

    y = np.array(ys)
    expected = sum(below(edges[1:] - yi) - below(edges[:-1] - yi) for yi in y)
    np.testing.assert_allclose(disk_area_in_bins(y, r, edges), expected, atol=1e-12 * len(ys))
