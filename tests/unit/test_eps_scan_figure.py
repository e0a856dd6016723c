"""Figure `eps-scan`: theory models against the eps series; the points are exactly the table's ratios."""

import math

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from matplotlib.container import ErrorbarContainer

from vibrobed.cli import main
from vibrobed.figures import FIGURES, make
from vibrobed.figures.eps_scan import theory_values
from vibrobed.figures.points import EPS_SERIES, eps_parameters
from vibrobed.theory import MODELS, solve

matplotlib.use("Agg")


def test_eps_parameters_invert_the_low_density_relation():
    for eps in (0.03, 0.1, 0.3, 1.0):
        p = eps_parameters(eps)
        assert (p["N"], p["g"], p["U0"]) == (EPS_SERIES["N"], EPS_SERIES["g"], EPS_SERIES["U0"]) == (3.0, 1.0, 6.0)
        assert math.pi * p["N"] * (1 - p["e"] ** 2) / (4 * math.sqrt(2)) == pytest.approx(eps, rel=1e-13)
        # the low-density theory's own epsilon = U0^2/T0 is the caption value
        assert solve(**p, model="dilute").epsilon == pytest.approx(eps, rel=1e-12)
    assert eps_parameters(0.3)["e"] == pytest.approx(0.9055035818640249)  # Fig. 1's bed
    for bad in (0.0, -0.1, 2.0, float("nan")):
        with pytest.raises(ValueError, match="eps"):
            eps_parameters(bad)


def test_theory_only_ratios_to_the_dense_model():
    fig = make("eps-scan", eps_range=(0.02, 1.0), n=6)
    assert "eps-scan" in FIGURES
    t_ax, h_ax = fig.axes[:2]
    lines = {ln.get_label(): ln for ln in t_ax.get_lines() if not ln.get_label().startswith("_")}
    assert set(lines) == set(MODELS)
    eps, dense = lines["dense"].get_data()
    assert np.allclose(dense, 1.0)  # the reference itself
    _, dilute = lines["dilute"].get_data()
    # the two leading-order theories coincide as eps -> 0 (dilute bed, ideal-gas limit)
    assert abs(dilute[0] - 1.0) < 1e-3
    p = eps_parameters(float(eps[2]))
    assert dilute[2] == pytest.approx(solve(**p, model="dilute").T / solve(**p).T, rel=1e-12)
    plt.close(fig)


def test_points_are_the_tables_ratios_with_its_errors():
    rows = []
    for eps, T, h in ((0.03, 1180.0, 1185.0), (0.3, 95.0, 104.0)):
        p = eps_parameters(eps)
        rows.append({"eps": eps, **p, "T": T, "T_err": 0.01 * T, "h": h, "h_err": 0.02 * h,
                     **theory_values(p["N"], p["g"], p["e"], p["U0"], ("dense", "dilute"))})
    sim = pd.DataFrame(rows)
    fig = make("eps-scan", sim=sim, models=("dense", "dilute"))
    for ax, q in zip(fig.axes[:2], ("T", "h")):
        bars = {c.get_label(): c for c in ax.containers if isinstance(c, ErrorbarContainer)}
        assert set(bars) == {"dense", "dilute"}
        for m, c in bars.items():
            x, y = c.lines[0].get_data()
            assert np.array_equal(x, sim["eps"]) and np.allclose(y, sim[q] / sim[f"{q}_{m}"], rtol=1e-15)
            seg = c.lines[2][0].get_segments()
            assert np.allclose([s[1][1] - s[0][1] for s in seg], 2 * sim[f"{q}_err"] / sim[f"{q}_{m}"])
    assert fig._vibrobed_off_scale == []
    plt.close(fig)
    # without the theory columns the figure computes the same theory
    fig = make("eps-scan", sim=sim[["eps", "N", "g", "e", "U0", "T", "T_err", "h", "h_err"]], models=("dense",))
    (c,) = [c for c in fig.axes[0].containers if isinstance(c, ErrorbarContainer)]
    assert np.allclose(c.lines[0].get_data()[1], sim["T"] / sim["T_dense"], rtol=1e-12)
    plt.close(fig)


def test_off_scale_points_are_named_and_bad_models_rejected():
    p = eps_parameters(0.3)
    sim = pd.DataFrame([{"eps": 0.3, **p, "T": 10.0, "T_err": 0.1, "h": 122.0, "h_err": 1.0}])
    fig = make("eps-scan", sim=sim, models=("dense",))
    assert len(fig._vibrobed_off_scale) == 1 and "eps = 0.3" in fig._vibrobed_off_scale[0]
    assert any("Off the axes" in t.get_text() for t in fig.texts)
    plt.close(fig)
    with pytest.raises(ValueError, match="models: unknown"):
        make("eps-scan", models=("dense", "no-such-model"))


def test_a_model_without_a_steady_solution_is_said_not_called_off_scale():
    p = eps_parameters(1.0)  # the hydrodynamic models' Navier-Stokes top diverges there
    sim = pd.DataFrame([{"eps": 1.0, **p, "T": 15.9, "T_err": 0.1, "h": 21.2, "h_err": 0.15}])
    fig = make("eps-scan", sim=sim, models=("dense", "hydro"))
    assert fig._vibrobed_off_scale == []
    assert any("No steady solution (not drawn): hydro at eps = 1." in t.get_text() for t in fig.texts)
    plt.close(fig)


def test_cli_draws_eps_scan(tmp_path):
    r = CliRunner().invoke(main, ["figure", "eps-scan", "-o", str(tmp_path / "e.png")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "e.png").stat().st_size > 10_000
