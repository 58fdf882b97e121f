"""Kinematic fault frequencies (reb_ros.spec.kinematics) against independent references."""

import dataclasses
from fractions import Fraction
import math

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from reb_ros.errors import ModelError
from reb_ros.spec import FaultFrequencies, fault_frequencies, load_spec
from reb_ros.spec.kinematics import free_contact_angle

RPM = math.pi / 30.0


def test_er16k_at_200_rpm_matches_the_hand_calculation():
    """
    Reference: paper eqs. 11-13, by hand (BPFO 11.97 Hz, BPFI 18.03 Hz, cage 8.357 rad/s).

    Computed here with exact fractions from the Table 4 numbers; alpha = 0 (zero clearance).
    """
    z = 9
    d_ball = Fraction('7.94')
    d_pitch = (Fraction('31.38') + Fraction('47.26')) / 2
    n = Fraction(200, 60)
    ftf = n / 2 * (1 - d_ball / d_pitch)
    bpfi = z * n / 2 * (1 + d_ball / d_pitch)
    bsf = d_pitch / (2 * d_ball) * n * (1 - (d_ball / d_pitch) ** 2)

    got = fault_frequencies(load_spec('er16k'), 200 * RPM)
    assert got.contact_angle == 0.0
    assert got.d_pitch == pytest.approx(39.32e-3, rel=1e-12)
    assert got.shaft_hz == pytest.approx(float(n), rel=1e-12)
    assert got.ftf_hz == pytest.approx(float(ftf), rel=1e-12)
    assert got.bpfo_hz == pytest.approx(float(z * ftf), rel=1e-12)
    assert got.bpfi_hz == pytest.approx(float(bpfi), rel=1e-12)
    assert got.bsf_hz == pytest.approx(float(bsf), rel=1e-12)
    assert got.bsf2_hz == pytest.approx(float(2 * bsf), rel=1e-12)
    # The rounded values of the hand calculation.
    assert got.bpfo_hz == pytest.approx(11.97, abs=0.005)
    assert got.bpfi_hz == pytest.approx(18.03, abs=0.005)
    assert 2 * math.pi * got.ftf_hz == pytest.approx(8.357, abs=5e-4)


def test_not_the_catalogue_pitch_diameter():
    # The paper's theoretical values use the catalogue 38.5 mm: BPFO would be 11.91 Hz.
    got = fault_frequencies(load_spec('er16k'), 200 * RPM)
    catalogue = 9 * (10 / 3) / 2 * (1 - 7.94 / 38.5)
    assert abs(got.bpfo_hz - catalogue) > 0.05


@pytest.mark.parametrize('name,bpfi,bpfo,ftf,bsf', [
    # CWRU Bearing Data Center, defect frequencies as multiples of shaft speed; BSF from
    # Smith & Randall (2015), who quote the true spin (CWRU's table gives 2 x BSF).
    ('skf6205', 5.4152, 3.5848, 0.39828, 2.357),
    ('skf6203', 4.9469, 3.0530, 0.3817, 1.994),
])
def test_cwru_published_orders_at_zero_contact_angle(name, bpfi, bpfo, ftf, bsf):
    got = fault_frequencies(load_spec(name), 1797 * RPM, contact_angle=0.0)
    shaft = got.shaft_hz
    assert shaft == pytest.approx(1797 / 60)
    assert got.bpfi_hz / shaft == pytest.approx(bpfi, abs=5e-4)
    assert got.bpfo_hz / shaft == pytest.approx(bpfo, abs=5e-4)
    assert got.ftf_hz / shaft == pytest.approx(ftf, abs=2e-4)
    assert got.bsf_hz / shaft == pytest.approx(bsf, abs=1e-3)


def _contact_angle_by_construction(spec):
    """Free contact angle from the groove curvature centres (no use of eq. 2.10)."""
    d_ball = spec.rolling_element.diameter
    centre_i = spec.inner_ring.raceway_diameter / 2 + spec.inner_ring.groove_radius
    centre_o = spec.outer_ring.raceway_diameter / 2 - spec.outer_ring.groove_radius
    gap = centre_i - centre_o  # radial distance between the centres, rings concentric
    reach = spec.inner_ring.groove_radius + spec.outer_ring.groove_radius - d_ball
    axial = math.sqrt(reach ** 2 - gap ** 2)  # axial shift that closes both contacts
    return math.atan2(axial, gap)


@pytest.mark.parametrize('name', ['skf6205', 'skf6203'])
def test_free_contact_angle_matches_the_geometric_construction(name):
    spec = load_spec(name)
    alpha = free_contact_angle(spec)
    assert alpha == pytest.approx(_contact_angle_by_construction(spec), rel=1e-9)
    assert 5.0 < math.degrees(alpha) < 20.0
    assert fault_frequencies(spec, 100.0).contact_angle == alpha


def test_free_contact_angle_is_zero_without_clearance_or_with_interference():
    spec = load_spec('er16k')
    assert free_contact_angle(spec) == 0.0
    outer = dataclasses.replace(spec.outer_ring, raceway_diameter=47.20e-3)
    preloaded = dataclasses.replace(spec, outer_ring=outer, allow_interference=True)
    assert free_contact_angle(preloaded) == 0.0


def test_larger_contact_angle_raises_bpfo_and_lowers_bpfi():
    spec = load_spec('skf6205')
    flat = fault_frequencies(spec, 100.0, contact_angle=0.0)
    tilted = fault_frequencies(spec, 100.0, contact_angle=math.radians(30.0))
    assert tilted.bpfo_hz > flat.bpfo_hz  # gamma falls as cos(alpha) falls
    assert tilted.bpfi_hz < flat.bpfi_hz
    assert tilted.contact_angle == pytest.approx(math.radians(30.0))


def test_invalid_arguments():
    spec = load_spec('er16k')
    for speed in (-1.0, math.nan, math.inf):
        with pytest.raises(ModelError, match='shaft_speed'):
            fault_frequencies(spec, speed)
    for angle in (-0.1, math.pi / 2, math.nan):
        with pytest.raises(ModelError, match='contact_angle'):
            fault_frequencies(spec, 10.0, contact_angle=angle)


def test_as_dict_has_every_field():
    got = fault_frequencies(load_spec('er16k'), 10.0)
    d = got.as_dict()
    assert list(d) == [f.name for f in dataclasses.fields(FaultFrequencies)]
    assert d['bpfo_hz'] == got.bpfo_hz


@settings(deadline=None, max_examples=200)
@given(z=st.integers(3, 40),
       d_ball=st.floats(1e-3, 30e-3),
       bore_ratio=st.floats(1.0, 20.0),
       clearance=st.floats(0.0, 50e-6),
       speed=st.floats(0.0, 2000.0),
       angle_deg=st.one_of(st.none(), st.floats(0.0, 45.0)))
def test_bpfo_plus_bpfi_is_z_times_shaft(z, d_ball, bore_ratio, clearance, speed, angle_deg):
    base = load_spec('er16k')
    d_i = bore_ratio * d_ball
    d_o = d_i + 2 * d_ball + clearance
    spec = dataclasses.replace(
        base,
        rolling_element=dataclasses.replace(base.rolling_element, count=z, diameter=d_ball),
        inner_ring=dataclasses.replace(base.inner_ring, raceway_diameter=d_i,
                                       groove_radius=0.52 * d_ball, rim_diameter=None),
        outer_ring=dataclasses.replace(base.outer_ring, raceway_diameter=d_o,
                                       groove_radius=0.53 * d_ball, rim_diameter=None))
    angle = None if angle_deg is None else math.radians(angle_deg)
    got = fault_frequencies(spec, speed, angle)
    n = speed / (2 * math.pi)
    assert got.shaft_hz == pytest.approx(n, rel=1e-12, abs=1e-300)
    assert got.bpfo_hz + got.bpfi_hz == pytest.approx(z * n, rel=1e-9, abs=1e-12)
    assert 0.0 <= got.ftf_hz <= 0.5 * n
    assert got.bpfo_hz <= got.bpfi_hz
    assert got.bsf2_hz == pytest.approx(2 * got.bsf_hz, rel=1e-12, abs=1e-300)
    assert 0.0 <= got.contact_angle < math.pi / 2
