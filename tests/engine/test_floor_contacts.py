"""Earliest disk-floor contact against moving floors, checked by an independent brute-force scan.

A prediction t is accepted when (1) at t the disk bottom is on the floor surface and approaching it,
and (2) a dense scan of the gap y(t') - radius - y_w(t') over [t0, t) (fine grid, the sawtooth kinks,
and local refinement of every sampled minimum) finds no point below the surface: no earlier contact
was skipped. A kNever answer must survive the same scan up to t_max or until the disk has fallen
below the lowest floor position (where a missed contact would show as a negative gap).
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from vibrobed import _engine

MOVING = ["symmetric-sawtooth", "asymmetric-sawtooth", "sine"]
RADIUS = 0.5
DIP_TOL = 1e-11  # deepest penetration the scan may find before the prediction (relative to scale)
SURFACE_TOL = 1e-12  # |gap| at the predicted time (relative to scale)


def disk_bottom(t, t0, y0, vy, g):
    tau = t - t0
    return y0 + vy * tau - 0.5 * g * tau * tau - RADIUS


def gap(f, t, t0, y0, vy, g):
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return disk_bottom(t, t0, y0, vy, g) - f.heights(t)


def height_scale(f, y0, vy, g):
    return 1.0 + abs(y0 - RADIUS) + f.A + vy * vy / g


def below_level_intervals(t0, y0, vy, g, level, t_lo, t_hi):
    """Sub-intervals of [t_lo, t_hi] where the disk bottom is <= level (numpy roots, not the engine's)."""
    c = y0 - RADIUS - level
    roots = np.sort(np.roots([-0.5 * g, vy, c]).real) if vy * vy + 2 * g * c >= 0 else None
    if roots is None:  # always below the level
        return [(t_lo, t_hi)]
    a, b = t0 + roots[0], t0 + roots[1]  # above the level on (a, b)
    out = []
    if t_lo < a:
        out.append((t_lo, min(a, t_hi)))
    if b < t_hi:
        out.append((max(b, t_lo), t_hi))
    return [(lo, hi) for lo, hi in out if hi > lo]


def kink_times(f, lo, hi):
    """Segment ends of a sawtooth in [lo, hi], each with the double just before it (left limits)."""
    if f.name == "sine" or f.name == "static":
        return np.empty(0)
    seg = 2 * f.A / f.U0
    first = math.ceil((lo + f.A / f.U0) / seg)
    last = math.floor((hi + f.A / f.U0) / seg)
    if last - first > 2_000_000:
        raise AssertionError("scan interval spans too many segments")
    k = np.arange(first, last + 1)
    t = k * seg - f.A / f.U0
    t = np.concatenate([t, np.nextafter(t, -np.inf)])
    return t[(t >= lo) & (t <= hi)]


def scanned_min_gap(f, t0, y0, vy, g, lo, hi):
    """Minimum of the gap over [lo, hi]: dense grid + kinks + refinement of sampled local minima."""
    if hi <= lo:
        return math.inf, lo
    periods = (hi - lo) / f.period()
    n = int(min(2_000_000, max(4001, 400 * periods)))
    t = np.concatenate([np.linspace(lo, hi, n), kink_times(f, lo, hi)])
    t.sort()
    G = gap(f, t, t0, y0, vy, g)
    i_min = int(np.argmin(G))
    best, t_best = float(G[i_min]), float(t[i_min])
    if f.name == "sine":
        inner = np.flatnonzero((G[1:-1] <= G[:-2]) & (G[1:-1] <= G[2:])) + 1
        for i in inner[np.argsort(G[inner])][:8]:
            res = minimize_scalar(
                lambda x: float(gap(f, x, t0, y0, vy, g)[0]),
                bounds=(t[i - 1], t[i + 1]),
                method="bounded",
                options={"xatol": 1e-15 * max(1.0, abs(t[i]))},
            )
            if res.fun < best:
                best, t_best = float(res.fun), float(res.x)
    return best, t_best


def check_prediction(f, t0, y0, vy, g, t_max=math.inf):
    """Assert the prediction is a true contact and that no earlier contact exists; return it."""
    t, steps = _engine.floor_contact_search(f, t0, y0, vy, g, RADIUS, t_max)
    assert steps < 2000, "search took too many steps"
    assert t == _engine.floor_contact_time(f, t0, y0, vy, g, RADIUS, t_max)
    scale = height_scale(f, y0, vy, g)
    speed = abs(vy) + g * (0 if math.isinf(t) else t - t0) + f.U0
    if math.isfinite(t):
        assert t0 <= t <= t_max
        g_at = float(gap(f, t, t0, y0, vy, g)[0])
        surface = SURFACE_TOL * scale + 4 * speed * math.ulp(t)
        if t == t0:  # collide now: at or inside the surface
            assert g_at <= surface, f"collided now while above the floor: gap {g_at}"
        else:
            assert abs(g_at) <= surface, f"disk not on the surface: gap {g_at}"
        rel = vy - g * (t - t0) - f.velocity(t)
        assert rel <= 1e-9 * speed, f"disk not approaching the floor at contact: relative velocity {rel}"
        end = t
    else:
        g0 = float(gap(f, t0, t0, y0, vy, g)[0])
        rel0 = vy - f.velocity(t0)
        assert not (g0 <= -DIP_TOL * scale and rel0 < 0), "inside and approaching but not collided"
        # Scan until t_max or until the bottom is clearly below the lowest floor point.
        fallen = below_level_intervals(t0, y0, vy, g, -f.A - 1e-6 * scale, t0, math.inf)
        t_fall = fallen[-1][0] if fallen else math.inf
        end = min(t_max, t_fall)
        assert math.isfinite(end), "kNever with an unbounded scan"
    for lo, hi in below_level_intervals(t0, y0, vy, g, f.A + 1e-9 * scale, t0, end):
        m, tm = scanned_min_gap(f, t0, y0, vy, g, lo, hi)
        assert m >= -DIP_TOL * scale, f"skipped contact: gap {m} at t={tm} before predicted {t}"
    return t


def floor_of(kind, U0, A):
    return _engine.FloorMotion(kind, U0, A)


# ---------------------------------------------------------------- random cases (hypothesis)


@st.composite
def disk_cases(draw, kind):
    A = 10 ** draw(st.floats(-6, 0))
    U0 = 10 ** draw(st.floats(-1, 1))
    g = draw(st.sampled_from([1.0, 9.81, 0.2]))
    f = floor_of(kind, U0, A)
    if kind != "sine" and draw(st.booleans()):  # exactly at a kink (top, bottom or drop)
        seg = 2 * A / U0
        t0 = draw(st.integers(0, 400)) * seg - A / U0
    else:
        t0 = draw(st.floats(0, 200)) * f.period()
    t0 += draw(st.sampled_from([0.0, 1e3]))
    hw, vw = f.height(t0), f.velocity(t0)
    mode = draw(st.sampled_from(["above", "band", "contact", "leaving", "high"]))
    if mode == "above":
        y0 = RADIUS + hw + 10 ** draw(st.floats(-12, 0.5))
        vy = draw(st.floats(-5, 5))
    elif mode == "band":  # bottom somewhere in the band swept by the floor, above the surface
        y0 = RADIUS + hw + draw(st.floats(0, 1)) * (A - hw)
        vy = vw + draw(st.floats(-3, 3)) * U0
    elif mode == "contact":
        y0 = RADIUS + hw
        vy = vw + draw(st.floats(-3, 3)) * U0
    elif mode == "leaving":  # just bounced off the floor
        y0 = RADIUS + hw
        vy = _engine.floor_bounce_velocity(vw - 10 ** draw(st.floats(-6, 1)), vw, draw(st.floats(0.05, 1)))
    else:  # launched high: a long window spanning many periods
        y0 = RADIUS + hw + draw(st.floats(0, 3))
        vy = draw(st.floats(1, 6))
    horizon = draw(st.sampled_from([math.inf, math.inf, 10 ** draw(st.floats(-3, 1))]))
    return f, t0, y0, vy, g, t0 + horizon


CASES = settings(max_examples=250, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize("kind", MOVING)
def test_random_cases_no_earlier_contact(kind):
    @CASES
    @given(disk_cases(kind))
    def run(case):
        check_prediction(*case)

    run()


# ---------------------------------------------------------------- specific situations


@pytest.mark.parametrize("kind", MOVING)
@pytest.mark.parametrize("A", [1e-9, 1e-4, 0.01, 0.5, 3.0])
def test_drop_from_height_all_amplitudes(kind, A):
    f = floor_of(kind, 1.0, A)
    for t0 in [0.0, 0.37 * f.period(), 1e4 * f.period() + 0.11]:
        check_prediction(f, t0, RADIUS + A + 2.0, 0.3, 1.0)


@pytest.mark.parametrize("kind", MOVING)
def test_start_at_contact_approaching_collides_now(kind):
    f = floor_of(kind, 1.0, 0.05)
    for t0 in np.linspace(0.0, 2 * f.period(), 37):
        hw, vw = f.height(t0), f.velocity(t0)
        # At the surface up to the rounding of RADIUS + hw: now or within round-off, except at the
        # instant before an asymmetric drop, where the floor leaves first.
        check_prediction(f, t0, RADIUS + hw, vw - 0.3, 1.0)
        for below in [1e-15, 1e-13, 1e-9]:
            assert _engine.floor_contact_time(f, t0, RADIUS + hw - below, vw - 0.3, 1.0, RADIUS) == t0


@pytest.mark.parametrize("kind", MOVING)
@pytest.mark.parametrize("e_w", [1.0, 0.7, 0.2])
def test_just_bounced_disk_leaves_and_next_contact_is_exact(kind, e_w):
    f = floor_of(kind, 1.0, 0.05)
    for t0 in np.linspace(0.0, 2 * f.period(), 23):
        hw, vw = f.height(t0), f.velocity(t0)
        for offset in [-1e-15, 0.0, 1e-15]:
            vy = _engine.floor_bounce_velocity(vw - 0.4, vw, e_w)
            t = check_prediction(f, t0, RADIUS + hw + offset, vy, 1.0)
            assert t > t0


@pytest.mark.parametrize("kind", MOVING)
@pytest.mark.parametrize("U0,A,e_w", [(1.0, 0.01, 0.9), (1.0, 0.2, 1.0), (0.3, 0.05, 0.6), (2.0, 1e-5, 0.95)])
def test_bounce_sequence_every_contact_exact_and_none_missed(kind, U0, A, e_w):
    """A disk bouncing on the floor: each contact on the surface, approaching, none skipped."""
    f = floor_of(kind, U0, A)
    g = 1.0
    t, y, vy = 0.0, RADIUS + 0.5, 0.0
    n = 60
    for _ in range(n):
        t_next = check_prediction(f, t, y, vy, g, t + 1e3)
        assert math.isfinite(t_next) and t_next >= t
        tau = t_next - t
        y = y + vy * tau - 0.5 * g * tau * tau
        vy = _engine.floor_bounce_velocity(vy - g * tau, f.velocity(t_next), e_w)
        t = t_next
        if vy - f.velocity(t) <= 0:  # collapsed onto the floor (relative velocity 0): stop
            break


def test_collapse_onto_floor_never_hangs():
    """Low driving (Gamma < 1), inelastic floor: bounces shrink geometrically; calls stay bounded."""
    for kind in MOVING:
        f = floor_of(kind, 0.2, 0.1)
        g, e_w = 1.0, 0.3
        t, y, vy = 0.0, RADIUS + 0.2, 0.0
        for _ in range(3000):
            t_next, steps = _engine.floor_contact_search(f, t, y, vy, g, RADIUS, t + 100.0)
            assert steps < 5000
            if not math.isfinite(t_next):
                break
            assert t_next >= t
            tau = t_next - t
            y = y + vy * tau - 0.5 * g * tau * tau
            vy = _engine.floor_bounce_velocity(vy - g * tau, f.velocity(t_next), e_w)
            t = t_next


# ---------------------------------------------------------------- grazing


@pytest.mark.parametrize("phase", [math.pi / 2, math.pi / 2 - 0.6, math.pi / 2 + 0.6, math.asin(1 / 20) + 1e-3])
@pytest.mark.parametrize("delta", [-1e-6, -1e-9, -1e-11, 0.0, 1e-13, 1e-9, 1e-6])
def test_sine_grazing(phase, delta):
    """Disk trajectory tangent to the sine floor (Gamma = 20) at t_g, offset by delta."""
    U0, A, g = 1.0, 0.05, 1.0
    f = floor_of("sine", U0, A)
    omega = U0 / A
    t_g = 7 * f.period() + phase / omega
    p_g, v_g = f.height(t_g) + delta, f.velocity(t_g)
    for back in [0.05, 0.3, 1.0]:
        dt = back * f.period()
        t0 = t_g - dt
        y0 = RADIUS + p_g - v_g * dt - 0.5 * g * dt * dt
        vy0 = v_g + g * dt
        if gap(f, t0, t0, y0, vy0, g)[0] <= 0:
            continue
        t = check_prediction(f, t0, y0, vy0, g, t_g + 2 * f.period())
        if delta <= -1e-9:  # a real penetration around t_g: found there or earlier
            assert t <= t_g


@pytest.mark.parametrize("kind", ["symmetric-sawtooth", "asymmetric-sawtooth"])
@pytest.mark.parametrize("vrel", [0.0, 0.5, -0.9])
@pytest.mark.parametrize("delta", [-1e-8, -1e-12, 0.0, 1e-12, 1e-8])
def test_sawtooth_grazing_the_top(kind, vrel, delta):
    """Disk passing the floor's highest point (top kink, or the instant before the drop) by delta."""
    U0, A, g = 1.0, 0.05, 1.0
    f = floor_of(kind, U0, A)
    t_top = A / U0 + 5 * f.period()
    vy_g = vrel * U0
    for dt in [0.01, 0.05, 0.3]:
        t0 = t_top - dt
        y0 = RADIUS + A + delta - vy_g * dt - 0.5 * g * dt * dt
        vy0 = vy_g + g * dt
        if gap(f, t0, t0, y0, vy0, g)[0] <= 0:
            continue
        t = check_prediction(f, t0, y0, vy0, g, t_top + 3 * f.period())
        if delta <= -1e-8:
            assert t <= t_top


def test_sine_long_window_many_periods():
    f = floor_of("sine", 1.0, 1e-3)  # period 6.3e-3
    t = check_prediction(f, 123.456, RADIUS + 1e-4, 8.0, 1.0)  # flight of ~16 = 2500 periods
    assert t > 123.456 + 15.9


@pytest.mark.parametrize("kind", MOVING)
@pytest.mark.parametrize("dv", [-2e-16, 0.0, 2e-16, 1e-12])
def test_disk_riding_on_the_floor(kind, dv):
    """At the surface and moving with the floor (within round-off): gravity presses it in, so it
    collides at once; on the sine where the floor decelerates faster than g it lifts off instead."""
    f = floor_of(kind, 1.0, 0.1)
    for t0 in np.linspace(0.0, 2 * f.period(), 41):
        hw, vw = f.height(t0), f.velocity(t0)
        t = check_prediction(f, t0, RADIUS + hw, vw + dv, 1.0)
        pressed = -1.0 - f.acceleration(t0) < 0  # gap'' = -g - y_w''
        t_next = math.nextafter(t0, math.inf)
        if pressed and f.velocity(t_next) == vw and abs(f.height(t_next) - hw) < 1e-9:  # no kink/drop now
            # Falling through a round-off gap delta (or the sine skin) takes sqrt(2 delta / g).
            assert t - t0 <= 1e-6


@pytest.mark.parametrize("kind", ["static"] + MOVING)
def test_without_gravity_the_contact_is_the_straight_line_crossing(kind):
    f = floor_of(kind, 1.0, 0.05) if kind != "static" else floor_of("static", 0.0, 0.0)
    # A disk at rest just above the floor's top is reached when the floor gets there; a disk
    # moving down at constant speed from far above meets a static floor at c0 / |vy|.
    if kind == "static":
        assert _engine.floor_contact_time(f, 0.0, 3.5, -2.0, 0.0, 0.5) == pytest.approx(1.5, rel=1e-15)
        assert math.isinf(_engine.floor_contact_time(f, 0.0, 3.5, 2.0, 0.0, 0.5))
        return
    t = _engine.floor_contact_time(f, 0.0, RADIUS + 0.5 * f.A, 0.0, 0.0, RADIUS)
    first_up = {"symmetric-sawtooth": 0.5, "asymmetric-sawtooth": 0.5, "sine": math.asin(0.5) * f.A / f.U0}
    assert t == pytest.approx(first_up[kind] * (f.A / f.U0 if kind != "sine" else 1.0), rel=1e-12)
    for vy in [-3.0, -0.2]:
        t0, y0 = 0.37, RADIUS + 2.0
        t = _engine.floor_contact_time(f, t0, y0, vy, 0.0, RADIUS)
        assert abs(y0 + vy * (t - t0) - RADIUS - f.height(t)) < 1e-14
        assert vy - f.velocity(t) < 0


@st.composite
def bouncing_disks(draw, kind):
    A = 10 ** draw(st.floats(-5, 0))
    U0 = 10 ** draw(st.floats(-1, 0.7))
    g = draw(st.sampled_from([1.0, 9.81, 0.3]))
    e_w = draw(st.floats(0.3, 1.0))
    f = floor_of(kind, U0, A)
    t0 = draw(st.floats(0, 100)) * f.period()
    return f, g, e_w, t0, RADIUS + A + draw(st.floats(0, 3)), draw(st.floats(-2, 2))


@pytest.mark.parametrize("kind", MOVING)
def test_random_bounce_sequences(kind):
    """How the engine uses it: predict, move, bounce with f.velocity(t), predict again."""

    @settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
    @given(bouncing_disks(kind))
    def run(case):
        f, g, e_w, t, y, vy = case
        for _ in range(15):
            t_next = check_prediction(f, t, y, vy, g, t + 1e3)
            if not math.isfinite(t_next):
                break
            tau = t_next - t
            y, vy = y + vy * tau - 0.5 * g * tau * tau, vy - g * tau
            vy = _engine.floor_bounce_velocity(vy, f.velocity(t_next), e_w)
            t = t_next
            if vy - f.velocity(t) <= 0:
                break

    run()
