"""
The start's own solvers (reb_ros/model/solve.py) against scipy's, which they replace on the
path to a run's first sample.
"""

import math

import numpy as np
import pytest
from scipy.optimize import nnls as scipy_nnls
from scipy.optimize import root as scipy_root
from scipy.special import ellipe, ellipk

from reb_ros.model import solve
from reb_ros.sim.accelerometer import flicker_bank

ULP = np.finfo(float).eps


@pytest.mark.parametrize('m, ulps', [(np.linspace(0.0, 0.995, 400), 4),
                                     (1.0 - np.logspace(-3, -15, 60), 24)])
def test_elliptic_integrals_agree_with_scipy(m, ulps):
    # Bearing contacts have kappa 1-15 (m up to 0.996); near m = 1, E = K (1 - sum) cancels.
    k, e = np.array([solve.ellipke(float(v)) for v in m]).T
    assert np.max(np.abs(k / ellipk(m) - 1.0)) <= ulps * ULP
    assert np.max(np.abs(e / ellipe(m) - 1.0)) <= ulps * ULP
    assert solve.ellipke(0.0) == (math.pi / 2, math.pi / 2)
    with pytest.raises(ValueError, match='m=1.0 must be in'):
        solve.ellipke(1.0)


def test_bisect_finds_the_bracketed_root_to_its_tolerance():
    x = solve.bisect(lambda v: v ** 3 - 2.0, 0.0, 2.0, xtol=1e-15, rtol=1e-14)
    assert abs(x - 2.0 ** (1 / 3)) <= 2 * (1e-15 + 1e-14 * x)
    with pytest.raises(ValueError, match='have the same sign'):
        solve.bisect(lambda v: v * v + 1.0, -1.0, 1.0, xtol=1e-12, rtol=0.0)


def test_newton_solves_a_coupled_system_without_scipy():
    def fun(x):
        return np.array([x[0] ** 2 + x[1] - 3.0, x[0] - x[1] ** 3 + 1.0])

    sol = solve.root(fun, [1.0, 1.0], xtol=1e-13)
    assert sol.success and sol.method == 'newton'
    assert np.max(np.abs(fun(sol.x))) < 1e-12
    ref = scipy_root(fun, [1.0, 1.0], method='hybr', options={'xtol': 1e-13}).x
    np.testing.assert_allclose(sol.x, ref, rtol=1e-12)


def test_a_flat_start_is_reported_without_a_fallback():
    # A ring inside its clearance: no ball touches, the residual does not move with x.
    sol = solve.root(lambda x: np.ones(3), np.zeros(3), xtol=1e-13)
    assert not sol.success and sol.flat and sol.method == 'newton'


def test_where_newton_stalls_scipy_hybr_takes_over_from_the_start():
    # x^3 - 2x + 2 from 0: damped Newton descends into the local minimum of |f| at
    # sqrt(2/3) (f = 0.91) and stalls there; the fallback is hybr's own answer from 0.
    def fun(x):
        return np.array([x[0] ** 3 - 2.0 * x[0] + 2.0])

    assert not solve.newton(fun, [0.0], xtol=1e-12).success
    sol = solve.root(fun, [0.0], xtol=1e-12)
    ref = scipy_root(fun, [0.0], method='hybr', options={'xtol': 1e-12})
    assert sol.method == 'hybr' and sol.success == ref.success
    np.testing.assert_array_equal(sol.x, ref.x)


def test_nnls_matches_scipy():
    rng = np.random.default_rng(7)
    for _ in range(100):
        rows, cols = rng.integers(5, 60), rng.integers(2, 15)
        a, b = rng.normal(size=(rows, cols)), rng.normal(size=rows)
        np.testing.assert_allclose(solve.nnls(a, b, 50 * cols), scipy_nnls(a, b)[0],
                                   rtol=1e-10, atol=1e-12)


def test_the_flicker_fit_is_scipy_s():
    rho, sigma = flicker_bank(1e-4, 10.0, 0.25, 102400.0)
    f = np.geomspace(1.0, 0.4 * 102400.0, 400)
    z = np.exp(-2j * math.pi * f / 102400.0)
    basis = 2.0 / 102400.0 / np.abs(1.0 - rho[None, :] * z[:, None]) ** 2
    relative = basis / (1e-8 * 10.0 / f)[:, None]
    norms = np.linalg.norm(relative, axis=0)
    ref = np.sqrt(scipy_nnls(relative / norms, np.ones(f.size), maxiter=50 * rho.size)[0]
                  / norms)
    np.testing.assert_allclose(sigma, ref, rtol=1e-9, atol=1e-15)
