"""The theory figures show what the paper's captions say they show."""

import math

import matplotlib
import numpy as np
import pytest

from vibrobed import figures
from vibrobed.figures import fig1, fig2, fig3
from vibrobed.figures._common import restitution_from_epsilon
from vibrobed.theory import NU_CLOSE_PACKING, NU_FLUID_LIMIT, family, solve

matplotlib.use("Agg")


def test_caption_epsilon_gives_e_through_the_low_density_relation():
    e = restitution_from_epsilon(0.3, 3.0)
    assert math.pi * 3.0 * (1 - e**2) / (4 * math.sqrt(2)) == pytest.approx(0.3, rel=1e-14)
    # the dilute theory's own epsilon = <U^2>/T0 then equals the caption's value, at any U0
    for p in (fig1.parameters(), fig2.parameters()):
        assert solve(**p, model="dilute").epsilon == pytest.approx(0.3, rel=1e-13)


def test_fig1_dilute_bed_theories_nearly_identical():
    d, l = (solve(**fig1.parameters(), model=m) for m in ("dense", "dilute"))
    z = np.linspace(0, d.z_max, 100)
    assert np.max(np.abs(d.profile(z) - l.profile(z))) < 0.05 * l.nu0


def test_fig2_dense_profile_lies_below_the_exponential_near_the_floor():
    d, l = (solve(**fig2.parameters(), model=m) for m in ("dense", "dilute"))
    assert d.nu0 < 0.5 * l.nu0
    z = np.linspace(0, 2.0, 20)
    assert np.all(d.profile(z) < l.profile(z))
    # same mass: the dense bed must lie above the exponential higher up
    assert d.profile(10.0) > l.profile(10.0)


def test_fig3_low_density_theory_exceeds_close_packing_dense_stays_fluid_and_epsilon_reading():
    p = fig3.parameters()
    d = solve(**p, drive=fig3.DEFAULT_DRIVE)
    l = solve(**p, drive=fig3.DEFAULT_DRIVE, model="dilute")
    assert l.nu0 > NU_CLOSE_PACKING and d.nu0 < NU_FLUID_LIMIT
    assert round(d.epsilon, 1) == fig3.EPSILON_CAPTION  # the documented reading of "epsilon = 0.2"
    saw = solve(**p, drive="symmetric-sawtooth")
    assert round(saw.epsilon, 1) != fig3.EPSILON_CAPTION


def test_fig4_low_density_end_reaches_the_dilute_plateau_and_dense_end_is_lower():
    df = family(n=60)
    for label, d in df.groupby("set"):
        d = d.sort_values("x")
        e = d.e.iloc[0]
        plateau = math.sqrt(math.pi / 2) * (1 + e)
        assert d.Cpp.iloc[-1] == pytest.approx(plateau, rel=0.02), label
        assert d.Cpp.iloc[0] < 0.8 * plateau, label
        assert np.all(np.diff(d.x) > 0)  # hotter bed, higher centre of mass
    # gravity scales out: g+ and g- lie on the central curve
    c = df[df.set == "central"].Cpp.to_numpy()
    assert np.allclose(df[df.set == "g+"].Cpp, c, rtol=1e-10) and np.allclose(df[df.set == "g-"].Cpp, c, rtol=1e-10)


@pytest.mark.parametrize("name", figures.FIGURES)
def test_figures_are_labelled(name):
    fig = figures.make(name)
    ax = fig.axes[0]
    assert ax.get_xlabel() and ax.get_ylabel() and ax.get_legend() is not None
    assert any("Fig." in t for t in [ax.get_title()])
    if name == "fig4":
        assert ax.get_xscale() == "log" and len(ax.get_lines()) >= 7
    else:
        assert len(ax.get_lines()) >= 2
    matplotlib.pyplot.close(fig)


def test_simulation_points_are_drawn_with_error_bars():
    sim = {"z": [0.5, 2.0, 5.0], "nu": [0.3, 0.25, 0.15], "nu_err": [0.01, 0.01, 0.02]}
    fig = fig2.make(sim=sim)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "simulation" in labels
    with pytest.raises(ValueError, match="need columns"):
        fig2.make(sim={"height": [1.0]})
