"""Enskog's collisions between heights for two component temperatures (theory.enskog_anisotropic).

What is exact:
- A uniform slab, far from its ends, is the local Gaussian production of model hydro-aniso
  (hydro_aniso.gaussian_production, its r-series to 1e-8 at r = 0.5), at any anisotropy.
- Isotropic T(z): the force and the summed production are enskog_nonlocal.Pairs's force and
  dissipation (the same contact circle), and for e = 1 the column's total gain is zero.
- Enskog's collisional transfer: for an isotropic T(z) in a uniform bed the elastic production is
  d/dz(kappa_c dT/dz), kappa_c the nu^2 chi term of transport.py's conductivity, to O(sigma^2/L^2).
- Newton's third law: int n F dz = 0.
- Grad's kernel: an independent evaluation (eigh, product Gauss-Hermite, Gauss-Legendre in t), to 1e-10,
  for the C++ kernel and its numpy reference; the two agree to rounding.
"""

import math

import numpy as np
import pytest

from vibrobed.theory import enskog_nonlocal
from vibrobed.theory.closures import get_closure
from vibrobed.theory.enskog_anisotropic import AnisotropicPairs
from vibrobed.theory.hydro_aniso import gaussian_production
from vibrobed.theory.transport import Coefficients, scales


def slab(nu, dz=0.025, lo=5.0, hi=35.0, top=40.0):
    z = np.arange(0.0, top + 1e-9, dz)
    return z, np.where((z >= lo) & (z <= hi), nu * 4.0 / math.pi, 0.0)


@pytest.mark.parametrize("nu,Tx,Ty,e", [(0.05, 1.0, 1.0, 0.9), (0.3, 2.0, 3.0, 0.9), (0.4, 3.0, 1.0, 0.75),
                                        (0.2, 1.0, 2.5, 1.0)])
def test_uniform_slab_is_the_local_gaussian_production(nu, Tx, Ty, e):
    z, n = slab(nu)
    pr = AnisotropicPairs(z, n, np.full_like(z, Tx), np.full_like(z, Ty), 1.0, "paper", e)
    Px, Py = pr.production()
    inner = (z > 15.0) & (z < 25.0)
    n0, chi = nu * 4.0 / math.pi, float(get_closure("paper").g0(nu))
    Lx, Ly = gaussian_production(Tx, Ty, n0, chi, e)
    np.testing.assert_allclose(Px[inner], Lx, rtol=1e-8, atol=1e-12 * abs(Lx + Ly))
    np.testing.assert_allclose(Py[inner], Ly, rtol=1e-8, atol=1e-12 * abs(Lx + Ly))
    assert np.max(np.abs(pr.force()[inner])) < 1e-12


def bed_profile(z):
    """An isolated layered bed (no floor, whose step the discrete pair sums would not treat
    symmetrically): two dense layers on a smooth envelope in 3 < z < 20, hotter below."""
    env = np.exp(-0.5 * ((z - 9.0) / 3.0) ** 2)
    n = np.where((z > 3.0) & (z < 20.0), 0.9 * env * (1.0 + 0.4 * np.cos(2 * math.pi * z)), 0.0)
    return n, 2.0 + 1.5 * np.exp(-z / 3.0)


def test_isotropic_profiles_are_the_one_temperature_pairs():
    z = np.arange(0.0, 25.0 + 1e-9, 0.02)
    n, T = bed_profile(z)
    e = 0.9
    pr = AnisotropicPairs(z, n, T, T, 1.0, "paper", e)
    one = enskog_nonlocal.Pairs(z, n, T, 1.0, "paper")
    np.testing.assert_allclose(pr.force(), one.force(), rtol=1e-12, atol=1e-14)
    Px, Py = pr.production()
    # summed over the column the transfer between heights cancels: the total is the dissipation
    D_one = math.sqrt(math.pi) * (1.0 - e * e) * np.sum(n * one.dissipation_weight()) * 0.02
    assert -np.sum(Px + Py) * 0.02 == pytest.approx(D_one, rel=2e-5)  # measured 1.7e-6


def test_elastic_collisions_conserve_the_columns_energy_and_momentum():
    z = np.arange(0.0, 25.0 + 1e-9, 0.02)
    n, T = bed_profile(z)
    Tx, Ty = 0.8 * T, 1.2 * T + 0.5
    pr = AnisotropicPairs(z, n, Tx, Ty, 1.0, "paper", 1.0)
    Px, Py = pr.production()
    scale = np.sum(np.abs(Px) + np.abs(Py)) * 0.02
    assert abs(np.sum(Px + Py) * 0.02) < 1e-5 * scale  # measured 6e-7
    assert np.sum(Px) > 0 > np.sum(Py)  # energy flows from the hotter vertical component to x
    f = n * pr.force()
    assert abs(np.sum(f) * 0.02) < 1e-5 * np.sum(np.abs(f)) * 0.02  # measured 8e-8


@pytest.mark.parametrize("nu", [0.1, 0.3])
def test_the_transfer_between_heights_is_enskogs_collisional_conduction(nu):
    z, n = slab(nu, dz=0.02, lo=0.0, hi=80.0, top=80.0)
    T = 2.0 + 0.4 * np.sin(z / 4.0)
    pr = AnisotropicPairs(z, n, T, T, 1.0, "paper", 1.0)
    Px, Py = pr.production()
    n0, c = nu * 4.0 / math.pi, get_closure("paper")
    chi = float(c.g0(nu))
    # transport.py: kappa* = ... + 2^(2d+1)(d-1)/((d+2)^2 pi) nu^2 chi (1+a)(1 + 7 a2/16), a2 = 0 at e = 1
    kappa_c = np.array([scales(n0, t, 1.0)[0] for t in T]) * 32.0 / (16.0 * math.pi) * nu * nu * chi * 2.0
    assert Coefficients(1.0).a2 == 0.0
    div = np.gradient(kappa_c * np.gradient(T, z), z)
    inner = (z > 20.0) & (z < 60.0)
    amp = np.max(np.abs(div[inner]))
    # O((sigma/L)^2) = 1/16 of the gradient expansion's next order
    assert np.max(np.abs((Px + Py)[inner] - div[inner])) < 0.08 * amp


def test_bad_input_is_refused():
    z = np.arange(0.0, 5.0, 0.1)
    with pytest.raises(ValueError, match="e"):
        AnisotropicPairs(z, np.ones_like(z), np.ones_like(z), np.ones_like(z), e=1.5)
    with pytest.raises(ValueError, match="uniform"):
        AnisotropicPairs(z[::-1], np.ones_like(z), np.ones_like(z), np.ones_like(z))


# Grad's heat-flux distribution in the same collisions (grad_kernel, grad_production).
def test_grad_kernel_is_the_monte_carlo_of_the_grad_distribution():
    from vibrobed.theory.enskog_anisotropic import grad_kernel

    th, e = 0.7, 0.9
    c, s = math.cos(th), math.sin(th)
    T1, T2, g1, g2 = (0.8, 1.4), (0.9, 1.2), (0.15, 0.1), (-0.05, 0.2)
    kx, kz = grad_kernel(c, s, T1, T2, g1, g2, e)
    rng = np.random.default_rng(11)
    reps = []
    for _ in range(8):
        v1 = rng.standard_normal((1_000_000, 2)) * np.sqrt(T1)
        v2 = rng.standard_normal((1_000_000, 2)) * np.sqrt(T2)

        def factor(v, T, g):
            ux, uz = v[:, 0] / math.sqrt(T[0]), v[:, 1] / math.sqrt(T[1])
            return 1.0 + g[0] * (uz**3 - 3.0 * uz) + g[1] * (ux * ux - 1.0) * uz

        G = (v1 - v2) @ np.array([c, s])
        kick = 0.5 * (1.0 + e) * G
        w = np.clip(G, 0.0, None) * factor(v1, T1, g1) * factor(v2, T2, g2)
        reps.append([np.mean(w * (-kick * c * v1[:, 0] + 0.5 * kick**2 * c * c)),
                     np.mean(w * (-kick * s * v1[:, 1] + 0.5 * kick**2 * s * s))])
    reps = np.array(reps)
    mean, err = reps.mean(axis=0), reps.std(axis=0, ddof=1) / math.sqrt(len(reps))
    assert abs(kx - mean[0]) < 4.0 * err[0] and abs(kz - mean[1]) < 4.0 * err[1]
    g0x, g0z = grad_kernel(c, s, T1, T2, (0.0, 0.0), (0.0, 0.0), e)
    assert abs(kx - g0x) > 15.0 * err[0]  # the heat flux moves it far beyond the noise


def test_grad_production_without_flux_is_the_gaussian_one_and_conserves_elastic_energy():
    from vibrobed.theory.enskog_anisotropic import grad_production

    z = np.arange(0.0, 8.0, 0.025)
    n, Tx, Ty = 0.4 * np.exp(-z / 3.0), 1.0 + 0.02 * z, 1.5 - 0.03 * z
    pr = AnisotropicPairs(z, n, Tx, Ty, 1.0, "paper", 0.9)
    zero = np.zeros_like(z)
    for got, want in zip(grad_production(pr, zero, zero), pr.production()):
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12 * np.max(np.abs(want)))
    # elastic pairs: every collision keeps its energy, whatever the (Grad) velocities, so the column
    # gains nothing, up to the grid's first-order error where the floor cuts the partners off
    # (measured 0.2 % of sum |P| here, 0.4 % at twice the step; the Gaussian's 0.015 %)
    el = AnisotropicPairs(z, n, Tx, Ty, 1.0, "paper", 1.0)
    qx, qy = 0.05 * n * Tx * np.sqrt(Ty), 0.1 * n * Ty**1.5
    Px, Py = grad_production(el, qx, qy)
    assert abs(np.sum(Px + Py)) < 4e-3 * np.sum(np.abs(Px) + np.abs(Py))
    assert np.max(np.abs(Px - el.production()[0])) > 0.05 * np.max(np.abs(Px))


def test_the_flux_acts_linearly_only_across_a_density_gradient():
    # Reversing the fluxes reverses the linear terms: in a uniform slab they cancel between the
    # partners above and below (only the flux's square is left); on a decaying profile they do not.
    from vibrobed.theory.enskog_anisotropic import grad_production

    z, n = slab(0.25, dz=0.1, lo=2.0, hi=10.0, top=12.0)
    Tx, Ty = np.full_like(z, 1.0), np.full_like(z, 1.6)
    pr = AnisotropicPairs(z, n, Tx, Ty, 1.0, "paper", 0.9)
    qx, qy = 0.1 * n, 0.3 * n * Ty**1.5
    up, down, none = grad_production(pr, qx, qy)[0], grad_production(pr, -qx, -qy)[0], pr.production()[0]
    inner = (z > 4.5) & (z < 7.5)
    np.testing.assert_allclose(up[inner], down[inner], rtol=1e-9)
    assert np.max(np.abs(up[inner] - none[inner])) > 1e-3 * np.max(np.abs(none[inner]))  # the square is there
    zg = np.arange(0.0, 8.0, 0.1)
    ng = 0.5 * np.exp(-zg / 2.0)
    prg = AnisotropicPairs(zg, ng, np.full_like(zg, 1.0), np.full_like(zg, 1.6), 1.0, "paper", 0.9)
    q = (0.1 * ng, 0.3 * ng * 1.6**1.5)
    odd = grad_production(prg, *q)[0] - grad_production(prg, -q[0], -q[1])[0]
    mid = (zg > 2.0) & (zg < 5.0)
    assert np.max(np.abs(odd[mid])) > 0.02 * np.max(np.abs(prg.production()[0][mid]))


def reference_grad_kernel(c, s, T1, T2, g1, g2, e, correction_only):
    """The Grad kernel by independent rules: conditioned on G = s t, the residual's covariance factor by
    eigh and a product Gauss-Hermite rule with 5 nodes per direction (exact to degree 9 >= 7); in t
    Gauss-Legendre on 0 < t < 12 (40 nodes for a polynomial times t exp(-t^2/2): converged to rounding).
    Returns the two components and the same integrals of |integrand| (their scale)."""
    D = np.stack(np.broadcast_arrays(*(np.asarray(v, float) for v in (*T1, *T2))), -1)
    a1, b1, a2, b2 = (np.broadcast_to(np.asarray(v, float), D.shape[:-1])[:, None, None] for v in (*g1, *g2))
    w = np.array([c, s, -c, -s])
    sd = np.sqrt(D @ (w * w))
    C = D[:, :, None] * np.eye(4) - (D * w)[:, :, None] * (D * w)[:, None, :] / (sd * sd)[:, None, None]
    lam, vec = np.linalg.eigh(C)
    L = vec[:, :, 1:] * np.sqrt(np.maximum(lam[:, None, 1:], 0.0)) / np.sqrt(D)[:, :, None]  # in units of sqrt(T)
    x, wx = np.polynomial.hermite_e.hermegauss(5)
    xi = np.stack(np.meshgrid(x, x, x, indexing="ij"), -1).reshape(-1, 3)
    wxi = np.prod(np.stack(np.meshgrid(wx, wx, wx, indexing="ij"), -1).reshape(-1, 3), axis=1)
    y, wy = np.polynomial.legendre.leggauss(40)
    t = 6.0 * (y + 1.0)
    wt = 6.0 * wy * t * np.exp(-0.5 * t * t) / math.sqrt(2.0 * math.pi)
    u = ((D * w / np.sqrt(D) / sd[:, None])[:, None, None, :] * t[None, :, None, None]
         + np.einsum("mkr,qr->mqk", L, xi)[:, None, :, :])  # (point, t, xi, component)

    def factor(ux, uz, a, b):
        return 1.0 + a * (uz**3 - 3.0 * uz) + b * (ux * ux - 1.0) * uz

    phi = factor(u[..., 0], u[..., 1], a1, b1) * factor(u[..., 2], u[..., 3], a2, b2) - float(correction_only)
    G = sd[:, None, None] * t[None, :, None]
    kick = 0.5 * (1.0 + e) * G
    out = []
    for k, i in ((c, 0), (s, 1)):
        v1 = np.sqrt(D[:, i])[:, None, None] * u[..., i]
        for d, p in ((-kick * k * v1 + 0.5 * kick**2 * k * k, phi),
                     (np.abs(kick * k * v1) + 0.5 * kick**2 * k * k, np.abs(phi))):
            out.append(np.einsum("mtq,t,q->m", sd[:, None, None] * d * p, wt, wxi / wxi.sum()))
    return out


@pytest.mark.parametrize("implementation", ["c++", "numpy"])
@pytest.mark.parametrize("correction_only", [False, True])
def test_grad_kernel_is_exact(correction_only, implementation):
    # random strongly anisotropic temperatures (component ratios up to e^6) and large Grad coefficients,
    # against the independent evaluation above: equal to rounding (measured 1.3e-12)
    from vibrobed.theory.enskog_anisotropic import grad_kernel

    rng = np.random.default_rng(5)
    m = 120
    for size in (0.1, 1.0, 4.0):
        T1, T2 = np.exp(rng.uniform(-3.0, 3.0, (2, 2, m)))
        g1, g2 = size * rng.standard_normal((2, 2, m))
        for th in (0.7, 2.9, -1.2, 0.0, 0.5 * math.pi):
            c, s = math.cos(th), math.sin(th)
            got = grad_kernel(c, s, T1, T2, g1, g2, 0.85, correction_only, implementation)
            want = reference_grad_kernel(c, s, T1, T2, g1, g2, 0.85, correction_only)
            for k, g, ref, scale in zip((c, s), got, want[0::2], want[1::2]):
                # relative, but not where the integrand's two signs cancel to below 1e-3 of its scale
                np.testing.assert_allclose(g, ref, rtol=1e-10, atol=1e-13 * np.max(scale))
                np.testing.assert_array_less(np.abs(g - ref), 1e-10 * np.maximum(np.abs(ref), 1e-3 * scale) + 1e-300)


@pytest.mark.parametrize("correction_only", [False, True])
def test_the_cpp_grad_kernel_is_the_numpy_reference(correction_only):
    # random angles (and the rows c = 0, s = 0), component ratios up to e^6, Grad coefficients up to ~50,
    # one scalar argument broadcast (stride 0 in the C++ kernel): equal to rounding.  Both carry the
    # rounding error of a value that is a near cancellation of its integrand's signs, so: relative to the
    # integrand's scale (the reference's integral of |integrand|) measured 6e-16; relative to the value
    # itself, but not below 1e-3 of that scale, 2.7e-13 (the cancellation amplifies the rounding); where
    # the value is a tenth of the scale or more, 3e-15
    from vibrobed.theory.enskog_anisotropic import grad_kernel

    rng = np.random.default_rng(17)
    m = 400
    th = rng.uniform(-math.pi, math.pi, m)
    c, s = np.cos(th), np.sin(th)
    c[:20], s[:20] = 0.0, np.where(np.arange(20) % 2, 1.0, -1.0)  # vertical contacts: kx = 0
    c[20:40], s[20:40] = np.where(np.arange(20) % 2, 1.0, -1.0), 0.0  # horizontal: kz = 0
    T1, T2 = np.exp(rng.uniform(-3.0, 3.0, (2, 2, m)))
    g1, g2 = rng.choice([0.1, 1.0, 4.0, 12.0], (2, 2, m)) * rng.standard_normal((2, 2, m))
    e = 0.85
    got = grad_kernel(c, s, T1, T2, g1, g2, e, correction_only)
    ref = grad_kernel(c, s, T1, T2, g1, g2, e, correction_only, implementation="numpy")
    assert np.all(got[0][:20] == 0.0) and np.all(got[1][20:40] == 0.0)
    scales = np.array([[x[0] for x in reference_grad_kernel(c[i], s[i], T1[:, i, None], T2[:, i, None], g1[:, i, None],
                                                            g2[:, i, None], e, correction_only)[1::2]]
                       for i in range(m)]).T  # (the reference takes one angle at a time)
    for k, r, scale in zip(got, ref, scales):
        on = scale > 0.0
        assert np.all(k[~on] == 0.0) and np.all(r[~on] == 0.0)
        d = np.abs(k - r)[on]
        np.testing.assert_array_less(d, 1e-14 * scale[on])
        np.testing.assert_array_less(d, 1e-12 * np.maximum(np.abs(r[on]), 1e-3 * scale[on]))
        big = np.abs(r[on]) > 0.1 * scale[on]
        np.testing.assert_array_less(d[big], 1e-13 * np.abs(r[on][big]))
    # a scalar angle broadcast over arrays of temperatures, and 0-d arguments
    one = grad_kernel(0.6, 0.8, (T1[0], T1[1]), (T2[0], T2[1]), (g1[0], g1[1]), (g2[0], g2[1]), e, correction_only)
    two = grad_kernel(0.6, 0.8, (T1[0], T1[1]), (T2[0], T2[1]), (g1[0], g1[1]), (g2[0], g2[1]), e, correction_only,
                      implementation="numpy")
    for k, r in zip(one, two):
        np.testing.assert_allclose(k, r, rtol=1e-11, atol=1e-15 * np.max(np.abs(r)))
    point = grad_kernel(0.6, 0.8, (1.0, 2.0), (1.5, 0.5), (0.2, -0.1), (0.1, 0.3), e, correction_only)
    assert point[0].shape == () and point[1].shape == ()
    assert float(point[0]) == pytest.approx(float(grad_kernel(0.6, 0.8, (1.0, 2.0), (1.5, 0.5), (0.2, -0.1), (0.1, 0.3), e,
                                                              correction_only, "numpy")[0]), rel=1e-13)


@pytest.mark.parametrize("correction_only", [False, True])
def test_the_cpp_grad_production_is_the_numpy_one(correction_only):
    # the rows' weighted sums in C++ against grad_kernel's numpy reference on the gathered points (the
    # same sums in the same order): a layered bed with a floor (partners cut off) and a dilute top
    from vibrobed.theory.enskog_anisotropic import grad_production

    z = np.arange(0.0, 12.0, 0.025)
    n = np.where(z < 9.0, 0.9 * np.exp(-z / 3.0) * (1.0 + 0.3 * np.cos(2 * math.pi * z)), 0.0)
    Tx, Ty = 1.0 + 0.05 * z, 1.8 - 0.06 * z
    pr = AnisotropicPairs(z, n, Tx, Ty, 1.0, "paper", 0.9)
    qx, qy = 0.2 * n * Tx * np.sqrt(Ty), -0.3 * n * Ty**1.5
    got = grad_production(pr, qx, qy, correction_only=correction_only)
    want = grad_production(pr, qx, qy, correction_only=correction_only, implementation="numpy")
    for g, w in zip(got, want):
        assert np.all(g[n == 0.0] == 0.0)
        np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-15 * np.max(np.abs(w)))


def test_grad_kernel_refuses_unknown_implementations_and_mismatched_lengths():
    from vibrobed import _engine
    from vibrobed.theory.enskog_anisotropic import grad_kernel

    with pytest.raises(ValueError, match="implementation"):
        grad_kernel(1.0, 0.0, (1.0, 1.0), (1.0, 1.0), (0.0, 0.0), (0.0, 0.0), 0.9, implementation="fortran")
    a = np.ones(3)
    with pytest.raises(ValueError, match="s has 2 values, c has 3"):
        _engine.grad_kernel(a, np.ones(2), a, a, a, a, a, a, a, a, 0.9, False)
    grid = np.ones((3, 4))
    with pytest.raises(ValueError, match="c has 4 values, w has 3 rows"):
        _engine.grad_production_rows(np.ones(4), a, *[np.ones(4)] * 4, *[grid] * 5, 0.9, False)


def test_the_kernels_xi_rule_is_exact_to_degree_7():
    from vibrobed.theory.enskog_anisotropic import _XI, _XI_W

    assert _XI.shape == (27, 3) and np.all(_XI_W > 0.0)
    moment = lambda k: 0.0 if k % 2 else float(math.prod(range(k - 1, 0, -2)))  # noqa: E731  E[x^k], x ~ N(0, 1)
    for p in np.ndindex(8, 8, 8):
        if sum(p) <= 7:
            got = np.sum(_XI_W * np.prod(_XI ** np.array(p), axis=1))
            assert got == pytest.approx(math.prod(moment(k) for k in p), abs=1e-13)
