"""
Angular-contact ball bearing (issue 4, paper 3.2): the contact angle grows with axial load.

Reference: Harris & Kotzalas, *Essential Concepts*, ch. 7 (thrust-loaded ball bearing,
eq. 7.37-7.40 in the 5th ed.): with A = r_i + r_o - D_w the distance of the groove centres,
a centred axial load F_a on Z balls satisfies

    F_a = Z K_n A^1.5 (cos a0 / cos a - 1)^1.5 sin a,

K_n the series Hertz constant of the two contacts. It is solved here by bisection with
K_n from an independent Hertz calculation (exact ellipticity, curvatures at zero contact angle
as in the model).
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from reb_ros._paths import bundled_bearing
from reb_ros.errors import SpecError
from reb_ros.kernels import layout as L
from reb_ros.sim.simulator import RunConfig, Simulator, constant
from reb_ros.spec import fault_frequencies, load_spec, load_spec_text

D, Z = 7.938e-3, 13
RI, RO = 4.12776e-3, 4.20714e-3
DI, DO = 30.46914e-3, 46.53086e-3
E, NU = 208e9, 0.3


def hertz_k(rho_x, rho_y):
    e_eff = E / (1 - NU ** 2)
    ratio = max(1 / rho_x, 1 / rho_y) / min(1 / rho_x, 1 / rho_y)
    k = brentq(lambda k: (ellipe(1 - k ** -2) / k ** -2 - ellipk(1 - k ** -2))
               / (ellipk(1 - k ** -2) - ellipe(1 - k ** -2)) - ratio, 1.0001, 100.0)
    m = 1 - k ** -2
    r = 1 / (rho_x + rho_y)
    return math.pi * k * e_eff * math.sqrt(2 * ellipe(m) * r / (9 * ellipk(m) ** 3))


def independent_contact_angle(fa):
    k_i = hertz_k(2 / D + 2 / DI, 2 / D - 1 / RI)
    k_o = hertz_k(2 / D - 2 / DO, 2 / D - 1 / RO)
    k_n = (1 / (k_i ** (-2 / 3) + k_o ** (-2 / 3))) ** 1.5
    a_dist = RI + RO - D
    a0 = math.acos(1 - (DO - DI - 2 * D) / (2 * a_dist))

    def g(a):
        return Z * k_n * a_dist ** 1.5 * (math.cos(a0) / math.cos(a) - 1) ** 1.5 * math.sin(a) - fa

    return a0, brentq(g, a0 + 1e-9, 0.5 * math.pi - 1e-6, xtol=1e-14)


def settled_contact_angle(fa):
    # RK4: its softened traction (floor 0.02 m/s) lets the balls creep to the frictionless
    # quasi-static solution at zero speed; with imex's physical traction they stick where the
    # dynamic start left them (measured at 6000 N after 0.2 s: ball loads 370-1285 N).
    base = load_spec('skf7205')
    spec = dataclasses.replace(base, gravity=False,
                               solver=dataclasses.replace(base.solver, method='rk4'))
    sim = Simulator(spec, RunConfig(speed=constant(0.0), static_start=False,
                                    load=constant([0.0, 0.0, fa, 0.0, 0.0, 0.0], 6)))
    for _ in range(8):
        sim.advance(256)
    y = sim.y
    m = sim.model
    angles = []
    for j in range(Z):
        ob = (L.B_BALL0 + j) * L.NB
        p = y[ob:ob + 3]
        rho = math.hypot(p[0], p[1])
        d_rho = rho - m.par[L.P_RCO]
        d_z = p[2] - m.par[L.P_ZCO]
        angles.append(math.atan2(d_z, d_rho))        # outer contact towards +z
    return np.array(angles), sim.diag[7 * Z:8 * Z].copy()


def test_bundled_7205_has_its_40_degree_free_contact_angle():
    spec = load_spec('skf7205')
    ff = fault_frequencies(spec, 2 * math.pi * 50)
    assert math.degrees(ff.contact_angle) == pytest.approx(40.0, abs=0.01)
    # Eq. 13 with the contact angle: FTF = n/2 (1 - D cos a / d_m).
    assert ff.ftf_hz == pytest.approx(25 * (1 - D * math.cos(math.radians(40)) / 38.5e-3),
                                      rel=1e-4)


@pytest.mark.parametrize('fa', [500.0, 2000.0, 6000.0])
def test_contact_angle_under_axial_load_matches_the_quasi_static_solution(fa):
    a0, expected = independent_contact_angle(fa)
    angles, loads = settled_contact_angle(fa)
    assert expected > a0
    assert np.mean(angles) == pytest.approx(expected, rel=0.02)
    # A centred axial load is shared by all balls.
    assert loads.std() < 0.02 * loads.mean()


def test_contact_angle_grows_with_axial_load():
    means = [np.mean(settled_contact_angle(fa)[0]) for fa in (300.0, 3000.0)]
    assert means[1] > means[0] + math.radians(1.0)


def test_contact_angle_must_agree_with_the_geometry():
    text = bundled_bearing('skf7205').read_text()
    bad = text.replace('contact_angle: 0.6981317', 'contact_angle: 0.436')
    with pytest.raises(SpecError) as info:
        load_spec_text(bad)
    assert 'contact_angle' in str(info.value) and 'outer_ring.raceway_diameter' in str(info.value)
    radial = text.replace('configuration: angular_contact', 'configuration: radial')
    with pytest.raises(SpecError, match='only used with configuration: angular_contact'):
        load_spec_text(radial)
