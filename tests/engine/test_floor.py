"""The vibrating floor: waveform conventions (DESIGN.md), validation, static-floor exact bounces."""

import math

import numpy as np
import pytest

from vibrobed import _engine

MOVING = ["symmetric-sawtooth", "asymmetric-sawtooth", "sine"]


def kink_phase(kind, U0, A):
    """A time at which a period starts on a kink (top of the triangle, drop of the asymmetric one)."""
    return A / U0 if kind != "sine" else 0.0


# ---------------------------------------------------------------- waveform conventions


@pytest.mark.parametrize("kind", MOVING)
@pytest.mark.parametrize("U0,A", [(1.0, 0.01), (2.5, 0.3), (0.1, 1e-6)])
def test_period_and_phase_convention(kind, U0, A):
    f = _engine.FloorMotion(kind, U0, A)
    expected = {"symmetric-sawtooth": 4 * A / U0, "asymmetric-sawtooth": 2 * A / U0, "sine": 2 * math.pi * A / U0}
    assert f.period() == pytest.approx(expected[kind], rel=1e-15)
    # y_w(0) = 0 and rising at +U0.
    assert abs(f.height(0.0)) <= 1e-15 * A
    assert f.velocity(0.0) == pytest.approx(U0, rel=1e-15)
    t = np.random.default_rng(1).uniform(-50 * f.period(), 50 * f.period(), 2000)
    h = f.heights(t)
    assert np.all(np.abs(h) <= A * (1 + 1e-14))
    np.testing.assert_allclose(f.heights(t + f.period()), h, rtol=0, atol=1e-9 * A)


@pytest.mark.parametrize("kind", MOVING)
def test_mean_height_zero_and_mean_square_velocity(kind):
    U0, A = 1.7, 0.013
    f = _engine.FloorMotion(kind, U0, A)
    P, n = f.period(), 4096
    # Midpoints of n equal cells starting on a kink: exact for the piecewise-linear waveforms
    # (kinks fall on cell edges), and exact for sin / cos^2 by discrete orthogonality.
    t = kink_phase(kind, U0, A) + 3 * P + (np.arange(n) + 0.5) * P / n
    assert abs(f.heights(t).mean()) <= 1e-12 * A
    assert np.mean(f.velocities(t) ** 2) == pytest.approx(f.mean_square_velocity(), rel=1e-12)
    assert f.mean_square_velocity() == pytest.approx(U0**2 if "sawtooth" in kind else U0**2 / 2, rel=1e-15)


@pytest.mark.parametrize("kind", MOVING)
def test_velocity_is_the_derivative_of_height(kind):
    U0, A = 0.8, 0.05
    f = _engine.FloorMotion(kind, U0, A)
    P = f.period()
    rng = np.random.default_rng(2)
    t = rng.uniform(0, 20 * P, 500)
    dt = 1e-7 * P
    # Stay away from kinks, where the derivative jumps.
    phase = np.mod(t - kink_phase(kind, U0, A), 2 * A / U0 if kind != "sine" else P) / (2 * A / U0 if kind != "sine" else P)
    t = t[(phase > 1e-4) & (phase < 1 - 1e-4)]
    numeric = (f.heights(t + dt) - f.heights(t - dt)) / (2 * dt)
    np.testing.assert_allclose(numeric, f.velocities(t), rtol=0, atol=1e-6 * U0)
    if kind == "sine":
        omega = U0 / A
        np.testing.assert_allclose(f.heights(t), A * np.sin(omega * t), atol=1e-12)
        assert f.acceleration(0.25 * P) == pytest.approx(-A * omega**2, rel=1e-12)


def test_symmetric_sawtooth_is_a_triangle():
    U0, A = 1.0, 0.25
    f = _engine.FloorMotion("symmetric-sawtooth", U0, A)
    assert f.height(A / U0) == pytest.approx(A, abs=1e-15)  # top
    assert f.height(3 * A / U0) == pytest.approx(-A, abs=1e-15)  # bottom
    assert f.velocity(A / U0) == -U0  # right limit at the top kink
    assert f.velocity(3 * A / U0) == U0  # right limit at the bottom kink
    assert f.velocity(2 * A / U0) == -U0


def test_asymmetric_sawtooth_drops_instantly():
    U0, A = 1.0, 0.25
    f = _engine.FloorMotion("asymmetric-sawtooth", U0, A)
    drop = A / U0
    assert f.height(math.nextafter(drop, 0)) == pytest.approx(A, abs=1e-15)
    assert f.height(drop) == pytest.approx(-A, abs=1e-15)  # right-continuous: already at the bottom
    assert f.velocity(drop) == U0
    assert np.all(f.velocities(np.linspace(0, 3, 101)) == U0)


def test_static_floor_ignores_amplitudes():
    f = _engine.FloorMotion(_engine.Waveform.Static, 3.0, 0.5)
    assert f.height(1.234) == 0.0 and f.velocity(1.234) == 0.0
    assert math.isinf(f.period()) and f.mean_square_velocity() == 0.0


# ---------------------------------------------------------------- validation


@pytest.mark.parametrize(
    "kind,U0,A,field",
    [
        ("sine", 0.0, 0.01, "U0"),
        ("sine", -1.0, 0.01, "U0"),
        ("symmetric-sawtooth", 1.0, 0.0, "A"),
        ("asymmetric-sawtooth", 1.0, -0.1, "A"),
        ("sine", float("nan"), 0.01, "U0"),
        ("sine", 1.0, float("inf"), "A"),
        ("static", -1.0, 0.0, "U0"),
    ],
)
def test_bad_floor_parameters_name_the_field(kind, U0, A, field):
    with pytest.raises(ValueError, match=rf"^{field} "):
        _engine.FloorMotion(kind, U0, A)


def test_unknown_waveform_lists_the_allowed_names():
    with pytest.raises(ValueError, match="allowed: static, symmetric-sawtooth, asymmetric-sawtooth, sine"):
        _engine.make_floor("square", 1.0, 0.1)


@pytest.mark.parametrize(
    "kwargs,field",
    [
        (dict(g=-1.0), "g"),
        (dict(g=float("nan")), "g"),
        (dict(radius=-0.5), "radius"),
        (dict(y0=float("inf")), "y0"),
        (dict(vy=float("nan")), "vy"),
        (dict(t_max=-1.0), "t_max"),
    ],
)
def test_bad_disk_parameters_name_the_field(kwargs, field):
    f = _engine.FloorMotion("sine", 1.0, 0.01)
    args = dict(floor=f, t0=0.0, y0=2.0, vy=0.0, g=1.0, radius=0.5, t_max=10.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=rf"^{field} "):
        _engine.floor_contact_time(**args)


# ---------------------------------------------------------------- collision rule


@pytest.mark.parametrize("e_w", [0.0, 0.5, 0.9, 1.0])
def test_bounce_reverses_and_scales_the_relative_velocity(e_w):
    for vy, vw in [(-3.0, 0.0), (-0.2, 1.0), (0.5, 1.0), (-1.0, -0.3)]:
        after = _engine.floor_bounce_velocity(vy, vw, e_w)
        assert after - vw == pytest.approx(-e_w * (vy - vw), abs=1e-15)


# ---------------------------------------------------------------- static floor: exact parabolas


@pytest.mark.parametrize("h,vy,g", [(1.0, 0.0, 1.0), (3.7, 2.0, 9.81), (1e-9, -1e-3, 1.0), (2.0, -5.0, 0.3)])
def test_static_floor_first_contact_is_the_ballistic_time(h, vy, g):
    f = _engine.FloorMotion("static", 0.0, 0.0)
    radius = 0.5
    t = _engine.floor_contact_time(f, 0.0, radius + h, vy, g, radius, math.inf)
    assert t == pytest.approx((vy + math.sqrt(vy * vy + 2 * g * h)) / g, rel=1e-14)


@pytest.mark.parametrize("e_w", [1.0, 0.9, 0.5])
def test_static_floor_bounce_sequence_is_the_exact_parabolic_sequence(e_w):
    f = _engine.FloorMotion("static", 0.0, 0.0)
    g, radius, h = 1.0, 0.5, 2.0
    t, y, vy = 0.0, radius + h, 0.0
    v_impact = math.sqrt(2 * g * h)
    expected_t = math.sqrt(2 * h / g)
    for k in range(40):
        t_next = _engine.floor_contact_time(f, t, y, vy, g, radius, math.inf)
        assert t_next == pytest.approx(expected_t, rel=1e-12)
        vy_in = vy - g * (t_next - t)
        y = y + vy * (t_next - t) - 0.5 * g * (t_next - t) ** 2
        assert y - radius == pytest.approx(0.0, abs=1e-12)
        assert vy_in == pytest.approx(-v_impact, rel=1e-12)
        vy = _engine.floor_bounce_velocity(vy_in, 0.0, e_w)
        t = t_next
        v_impact *= e_w
        expected_t += 2 * v_impact / g


def test_static_floor_just_bounced_disk_is_not_collided_again():
    f = _engine.FloorMotion("static", 0.0, 0.0)
    for y in [0.5 - 1e-16, 0.5, 0.5 + 1e-16]:
        assert _engine.floor_contact_time(f, 1.0, y, 2.0, 1.0, 0.5) == pytest.approx(1.0 + 4.0, rel=1e-14)
        assert _engine.floor_contact_time(f, 1.0, y, -2.0, 1.0, 0.5) == pytest.approx(1.0, abs=1e-15)


def test_t_max_bounds_the_search():
    f = _engine.FloorMotion("static", 0.0, 0.0)
    assert math.isinf(_engine.floor_contact_time(f, 0.0, 2.5, 0.0, 1.0, 0.5, 1.99))
    assert _engine.floor_contact_time(f, 0.0, 2.5, 0.0, 1.0, 0.5, 2.01) == pytest.approx(2.0, rel=1e-15)
