"""
Contact windows (issue 4, paper 3.2, Table 3).

Contact only inside beta_1..beta_2; beyond the limit the ball meets the shoulder edge (a torus
of radius r_e tangent to the groove at the limit), so the deflection is continuous across the
limit and the contact falls off beyond it.
"""

import dataclasses
import math

import numpy as np
import pytest

from reb_ros.kernels import layout as L
from reb_ros.sim.simulator import RunConfig, Simulator, constant
from reb_ros.spec import load_spec


def outer_load(spec, beta, approach):
    """Load on ball 0 at the outer race with its centre at angle beta from the groove centre."""
    sim = Simulator(dataclasses.replace(spec, gravity=False),
                    RunConfig(speed=constant(0.0), load=constant([0.0] * 6, 6),
                              static_start=False))
    m, y = sim.model, sim.y
    z = m.z
    r_psi = m.par[L.P_RGO] - 0.5 * m.par[L.P_D] + approach
    ob = L.B_BALL0 * L.NB
    psi = math.atan2(y[ob + 1], y[ob])
    rho = m.par[L.P_RCO] + r_psi * math.cos(beta)
    y[ob:ob + 3] = [rho * math.cos(psi), rho * math.sin(psi),
                    m.par[L.P_ZCO] + r_psi * math.sin(beta)]
    sim.y = y
    sim.derivative()
    return sim.diag[7 * z], sim.diag[z]


@pytest.fixture(scope='module')
def acbb():
    return load_spec('skf7205')


def test_deflection_is_continuous_at_the_window_limit(acbb):
    (q_in, d_in), (q_out, d_out) = outer_load(acbb, +1e-7, 5e-6), outer_load(acbb, -1e-7, 5e-6)
    assert d_in == pytest.approx(5e-6, rel=1e-6)
    assert d_out == pytest.approx(d_in, rel=1e-4)
    # The sharp edge is a stiffer-curved, less conformal contact: same deflection, lower load.
    assert 0.0 < q_out < q_in


def test_no_groove_contact_far_outside_the_window(acbb):
    # 20 degrees past the limit the groove is cut away: a ball at the groove's own distance
    # touches nothing (in an open window it would carry the full Hertz load).
    assert outer_load(acbb, math.radians(-20.0), 5e-6)[0] == 0.0
    opened = dataclasses.replace(acbb, outer_ring=dataclasses.replace(
        acbb.outer_ring, window_min=-0.5 * math.pi))
    assert outer_load(opened, math.radians(-20.0), 5e-6)[0] == pytest.approx(
        outer_load(opened, math.radians(20.0), 5e-6)[0], rel=1e-9)


def test_radial_bearings_keep_an_open_window():
    spec = load_spec('er16k')
    assert outer_load(spec, math.radians(-30.0), 5e-6)[0] == pytest.approx(
        outer_load(spec, math.radians(30.0), 5e-6)[0], rel=1e-9)
    assert np.isfinite(outer_load(spec, 0.0, 5e-6)[0])


def test_reversed_axial_load_separates_an_angular_contact_bearing(acbb):
    """Table 3: beta_1 = 0 for angular contact, so a reversed axial load has nothing to bear on."""
    from reb_ros.errors import IntegrationError

    # RK4: the inner ring falls 0.2 mm freely onto the balls, an impact too hard for the imex
    # step (a light ring on stiff Hertz contacts, explicit there).
    spec = dataclasses.replace(acbb, gravity=False,
                               solver=dataclasses.replace(acbb.solver, method='rk4'))
    sim = Simulator(spec, RunConfig(speed=constant(0.0), static_start=False,
                                    load=constant([0.0, 0.0, -1000.0, 0.0, 0.0, 0.0], 6)))
    with pytest.raises(IntegrationError, match='rings came apart'):
        for _ in range(40):
            sim.advance(256)
    # With the outer window opened the ball rolls over and the bearing carries the load.
    opened = dataclasses.replace(spec, outer_ring=dataclasses.replace(
        spec.outer_ring, window_min=-0.5 * math.pi), inner_ring=dataclasses.replace(
        spec.inner_ring, window_max=0.5 * math.pi))
    sim = Simulator(opened, RunConfig(speed=constant(0.0), static_start=False,
                                      load=constant([0.0, 0.0, -1000.0, 0.0, 0.0, 0.0], 6)))
    for _ in range(8):
        sim.advance(256)
    assert sim.diag[7 * 13:8 * 13].sum() > 0.0
