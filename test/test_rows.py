"""
Multi-row ball bearings (paper 3.3, Fig. 5): SKF 3205 A, two angular-contact rows back to back.

Rigid coupling: the rows share one-piece rings and cage, each row's grooves at its own axial
position z_r = -+ row_spacing / 2 with the mirrored contact angle of the arrangement. What a
wrong implementation gets wrong, and these tests check:

* rows at one axial position, or not mirrored: a tilting moment is not carried as a couple of
  the rows, and an axial load loads both rows (or neither);
* a row reading the other row's race-table rows: the radial load is not shared equally;
* a static start without the inner ring's tilt: the rows' loads under a combined load differ
  from the equilibrium computed independently below.

The independent quasi-static solution (Harris & Kotzalas, Advanced Concepts, ch. 1: five-DOF
inner-ring equilibrium) is written here from the catalogue-derived numbers of
config/bearings/skf3205a.yaml, with its own Hertz constants (exact ellipticity).
"""

import copy
import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import fsolve
from test_angular_contact import hertz_k  # Hertz constant, exact ellipticity (E, nu alike)
import yaml

from reb_ros.errors import ModelError, SpecError
from reb_ros.kernels import layout as L
from reb_ros.sim.simulator import RunConfig, Simulator, constant
from reb_ros.spec import (
    fault_frequencies,
    load_spec,
    load_spec_text,
    row_fault_frequencies,
    spec_to_dict,
)

D, Z_ROW, S_ROW = 7.144e-3, 12, 10.0e-3
RI, RO = 3.71488e-3, 3.78632e-3
DI, DO = 31.30814e-3, 45.69186e-3


@pytest.fixture(scope='module')
def spec():
    return dataclasses.replace(load_spec('skf3205a'), gravity=False)


def _settle(spec, load, n=192):
    """Run at rest from the static start; return the simulator and the last samples' loads."""
    sim = Simulator(spec, RunConfig(speed=constant(0.0), load=constant(load, 6)))
    block = sim.advance(n)
    return sim, block


def _row_sums(q):
    """Per-row sums of loads (..., z) -> (..., 2)."""
    return np.stack([q[..., :Z_ROW].sum(axis=-1), q[..., Z_ROW:].sum(axis=-1)], axis=-1)


# ------------------------------------------------------------------------- spec and layout

def test_bundled_3205a_has_two_mirrored_rows_in_its_race_table(spec):
    assert (spec.rows, spec.n_elements, spec.arrangement) == (2, 24, 'back_to_back')
    ff = fault_frequencies(spec, 1800 * math.pi / 30)
    assert math.degrees(ff.contact_angle) == pytest.approx(30.0, abs=0.01)
    rows = row_fault_frequencies(spec, 1800 * math.pi / 30)
    assert len(rows) == 2 and rows[0] == rows[1] == ff
    # BPFO of one row: Z_row FTF (eq. 11), not 24 balls.
    assert ff.bpfo_hz == pytest.approx(Z_ROW * ff.ftf_hz, rel=1e-12)
    from reb_ros.model.build import build
    m = build(spec)
    assert (m.z, m.n_row, m.n_race) == (24, 2, 2)
    rt = m.par[int(m.par[L.P_RACE_BASE]):].reshape(-1, L.N_RT)
    assert rt.shape[0] == 4                       # (inner, outer) per row
    zc = rt[:, L.RT_ZC]
    # Row 0 at -s/2 with the inner centre on +z of the outer (carries +z on the inner ring),
    # row 1 at +s/2 mirrored.
    assert 0.5 * (zc[0] + zc[1]) == pytest.approx(-0.5 * S_ROW, abs=1e-15)
    assert 0.5 * (zc[2] + zc[3]) == pytest.approx(0.5 * S_ROW, abs=1e-15)
    assert zc[0] > zc[1] and zc[2] < zc[3]
    assert zc[0] - zc[1] == pytest.approx(zc[3] - zc[2], rel=1e-12)
    # Mirrored windows: inner [-pi/2, 0] -> [0, pi/2].
    assert (rt[0, L.RT_WLO], rt[0, L.RT_WHI]) == (-1.0, 0.0)
    assert (rt[2, L.RT_WLO], rt[2, L.RT_WHI]) == (0.0, 1.0)
    pockets = m.par[int(m.par[L.P_ROW_BASE]):int(m.par[L.P_ROW_BASE]) + 2]
    assert pockets.tolist() == pytest.approx([-0.5 * S_ROW, 0.5 * S_ROW])


def _variant(**changes):
    data = copy.deepcopy(spec_to_dict(load_spec('skf3205a')))
    for key, value in changes.items():
        if value is None:
            data.pop(key, None)
        else:
            data[key] = value
    return yaml.safe_dump(data)


@pytest.mark.parametrize('changes, match', [
    ({'rows': 0}, r'rows = 0 must be at least 1'),
    ({'row_spacing': 5e-3}, r'row_spacing = 0\.005 m is smaller than the ball diameter'),
    ({'row_spacing': None}, r'row_spacing is required for rows = 2'),
    ({'rows': 1}, r'row_spacing = 0\.01 is only used with rows > 1'),
    ({'rows': 1, 'row_spacing': None}, r"arrangement = 'back_to_back' is only used with rows"),
    ({'arrangement': None}, r'arrangement is required for rows = 2 .*back_to_back'),
    ({'arrangement': 'sideways'}, r"arrangement = 'sideways' is not allowed"),
    ({'rows': 3, 'row_spacing': 7.2e-3}, r"arrangement = 'back_to_back' pairs two rows"),
    ({'row_coupling': 'flexible'}, r"row_stiffness_outer is required when row_coupling = 'fl"),
    ({'row_spacing': 15e-3}, r'inner_ring.width = 0\.0206 m cannot hold 2 rows'),
])
def test_row_keys_are_validated_with_key_value_and_reason(changes, match):
    with pytest.raises(SpecError, match=match):
        load_spec_text(_variant(**changes))


def test_radial_double_row_needs_no_arrangement_and_refuses_one():
    from reb_ros._paths import bundled_bearing

    deep = yaml.safe_load(bundled_bearing('skf6205').read_text())
    deep.update(rows=2, row_spacing=10e-3)
    deep['inner_ring']['width'] = deep['outer_ring']['width'] = 22e-3
    spec = load_spec_text(yaml.safe_dump(deep))
    assert spec.rows == 2 and spec.row_signs() == (1.0, 1.0)
    deep['arrangement'] = 'back_to_back'
    with pytest.raises(SpecError, match=r"arrangement = 'back_to_back' is for angular_contact"):
        load_spec_text(yaml.safe_dump(deep))


def test_round_trip_keeps_the_rows(spec):
    again = load_spec_text(yaml.safe_dump(spec_to_dict(spec)))
    assert again == spec


# ------------------------------------------------------------------------- rigid coupling

def test_axial_load_is_carried_by_one_row_of_the_arrangement(spec):
    _, db = _settle(spec, [0.0, 0.0, 1000.0, 0.0, 0.0, 0.0], n=96)
    rows = _row_sums(db.load_inner[-32:]).mean(axis=0)
    # Back to back: row 0 (inner centre towards +z) carries +z, row 1 unloads.
    assert rows[1] < 1e-6 * rows[0]
    # All row-0 balls alike, and the axial components balance the load.
    q0 = db.load_inner[-1, :Z_ROW]
    assert np.ptp(q0) < 1e-3 * q0.mean()
    alpha = math.asin(min(1.0, 1000.0 / rows[0]))
    assert math.degrees(alpha) > 30.0             # the contact angle grows under axial load
    # Face to face: the other row carries it.
    df = dataclasses.replace(spec, arrangement='face_to_face')
    _, blk = _settle(df, [0.0, 0.0, 1000.0, 0.0, 0.0, 0.0], n=96)
    rows = _row_sums(blk.load_inner[-32:]).mean(axis=0)
    assert rows[0] < 1e-6 * rows[1]
    # Tandem: both rows share it equally.
    dt = dataclasses.replace(spec, arrangement='tandem')
    _, blk = _settle(dt, [0.0, 0.0, 1000.0, 0.0, 0.0, 0.0], n=96)
    rows = _row_sums(blk.load_inner[-32:]).mean(axis=0)
    assert rows[0] == pytest.approx(rows[1], rel=1e-3)


def test_pure_radial_load_is_shared_equally_by_the_rows(spec):
    _, blk = _settle(spec, [0.0, -1600.0, 0.0, 0.0, 0.0, 0.0])
    rows = _row_sums(blk.load_inner[-64:]).mean(axis=0)
    assert rows[0] == pytest.approx(rows[1], rel=0.01)
    # Both rows' loaded zones face the load (-y), ball by ball alike.
    q = blk.load_inner[-1]
    assert np.allclose(q[:Z_ROW], q[Z_ROW:], rtol=0.02, atol=1.0)
    assert q[0] == q.max() or q[Z_ROW] == q.max()


def test_tilting_moment_is_carried_as_a_couple_of_the_rows(spec):
    mx = 30.0
    sim, blk = _settle(spec, [0.0, 0.0, 0.0, mx, 0.0, 0.0])
    y, m = sim.y, sim.model
    sim.derivative()                                       # the loads of the final state
    q = sim.diag[2 * 3 * m.z:2 * 3 * m.z + m.z]            # inner-race loads
    # They are the recorded loads of the settled run (the last sample, 0.1 ms earlier).
    assert np.allclose(q, blk.load_inner[-1], rtol=0.01, atol=0.5)
    # Ball positions in the inner-ring frame and their side of the bearing.
    oi = L.B_IN * L.NB
    rot = _rot(y[oi + L.S_Q:oi + L.S_Q + 4])
    r_in = y[oi:oi + 3]
    balls = np.array([y[(L.B_BALL0 + j) * L.NB:(L.B_BALL0 + j) * L.NB + 3] for j in range(m.z)])
    side = balls[:, 1]
    row0, row1 = slice(0, Z_ROW), slice(Z_ROW, 2 * Z_ROW)
    # M_x > 0 turns +y towards +z: row 0 (carries +z) is loaded on the +y side, row 1 on -y.
    assert q[row0][side[row0] > 0].sum() > 0.2 * mx / (0.5 * DI)
    assert q[row0][side[row0] < 0].sum() < 1e-3 * q[row0].sum()
    assert q[row1][side[row1] < 0].sum() > 0.2 * mx / (0.5 * DI)
    assert q[row1][side[row1] > 0].sum() < 1e-3 * q[row1].sum()
    # Contact forces on the inner ring from the recorded loads and the contact geometry: along
    # the line from the ball centre through its inner groove centre (eq. 3).
    rt = m.par[int(m.par[L.P_RACE_BASE]):].reshape(-1, L.N_RT)
    force, moment, axial = np.zeros(3), np.zeros(3), np.zeros(2)
    for j in range(m.z):
        race = rt[(j // Z_ROW) * 2]
        local = rot.T @ (balls[j] - r_in)
        e = np.array([local[0], local[1], 0.0]) / math.hypot(local[0], local[1])
        centre = r_in + rot @ (race[L.RT_RC] * e + np.array([0.0, 0.0, race[L.RT_ZC]]))
        n = (balls[j] - centre) / np.linalg.norm(balls[j] - centre)
        f = q[j] * n                                  # on the ring
        force += f
        moment += np.cross(centre - r_in, f)
        axial[j // Z_ROW] += f[2]
    assert moment[0] == pytest.approx(-mx, rel=0.02)
    assert abs(moment[1]) < 0.02 * mx
    # A couple: the rows' axial forces are opposite and their sum (the net force) vanishes.
    assert axial[0] * axial[1] < 0.0
    assert np.linalg.norm(force) < 0.02 * abs(axial[0])


def _rot(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


# ------------------------------------------------------------------------- independent solution

def independent_row_loads(fr, fa):
    """
    Ball loads (2, Z_ROW) of the back-to-back pair under -fr along y and fa along z on the ring.

    Unknowns: the inner-ring translation and tilt (about x, y), and each ball's radial and
    axial position in its radial plane at the nominal azimuth. Each contact's deflection is
    the distance from the ball centre to the nearest point of the ring's groove-centre circle
    (a torus, as eq. 3) minus (r - D / 2), with its own Hertz constant; a ball is in
    equilibrium radially and axially (the tangential remainder goes to the cage), the ring in
    force and tilting moment.
    """
    k_i = hertz_k(2 / D + 2 / DI, 2 / D - 1 / RI)
    k_o = hertz_k(2 / D - 2 / DO, 2 / D - 1 / RO)
    a_dist = RI + RO - D
    a0 = math.acos(1 - (DO - DI - 2 * D) / (2 * a_dist))
    r_ci, r_co = DI / 2 + RI, DO / 2 - RO
    psi = np.tile(-0.5 * math.pi + 2 * math.pi * np.arange(Z_ROW) / Z_ROW, 2)
    z_r = np.repeat([-0.5 * S_ROW, 0.5 * S_ROW], Z_ROW)
    sign = np.repeat([1.0, -1.0], Z_ROW)
    half = 0.5 * a_dist * math.sin(a0)
    zi, zo = z_r + sign * half, z_r - sign * half
    e = np.stack([np.cos(psi), np.sin(psi), np.zeros_like(psi)], axis=1)
    ez = np.array([0.0, 0.0, 1.0])
    rho0 = r_co + (RO - D / 2) * math.cos(a0)

    def contact(p_local, r_c, z_c, r_g, k):
        """Force on the ball (local frame) from a groove-centre circle of radius r_c at z_c."""
        er = p_local.copy()
        er[:, 2] = 0.0
        er /= np.linalg.norm(er, axis=1)[:, None]
        sep = p_local - (r_c * er + z_c[:, None] * ez)
        dist = np.linalg.norm(sep, axis=1)
        q = k * np.clip(dist - (r_g - D / 2), 0.0, None) ** 1.5
        return -q[:, None] * sep / dist[:, None], q

    def state(x):
        u = x[:3] * 1e-5
        t = np.array([x[3], x[4], 0.0]) * 1e-4
        ang = np.linalg.norm(t)
        kx = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
        rot = np.eye(3) + (np.sin(ang) / ang * kx + (1 - np.cos(ang)) / ang ** 2 * kx @ kx
                           if ang > 0 else 0.0)
        balls = (rho0 + x[5::2, None] * 1e-5) * e
        balls[:, 2] = 0.5 * (zi + zo) + x[6::2] * 1e-5
        f_in, q_in = contact((balls - u) @ rot, r_ci, zi, RI, k_i)
        f_out, _ = contact(balls, r_co, zo, RO, k_o)
        f_in = f_in @ rot.T                           # to the bearing frame
        return u, rot, balls, f_in, f_out, q_in

    def residual(x):
        u, _, balls, f_in, f_out, _ = state(x)
        f_ball = f_in + f_out
        ring = -f_in.sum(axis=0) + [0.0, -fr, fa]
        mom = np.cross(balls - u, -f_in).sum(axis=0)[:2] / r_ci
        res_b = np.stack([(f_ball * e).sum(axis=1), f_ball[:, 2]], axis=1).ravel()
        return np.concatenate([ring, mom, res_b]) / fr

    x0 = np.zeros(5 + 2 * 2 * Z_ROW)
    x0[:3] = [0.0, -1.0, 1.0]
    # Unloaded balls stay where they start (zero force, any position): fsolve handles the
    # singular rows, and the residual check below is on every equation.
    x = fsolve(residual, x0, xtol=1e-13, full_output=True)[0]
    assert np.max(np.abs(residual(x))) < 1e-9
    return state(x)[5].reshape(2, Z_ROW)


def test_combined_load_matches_an_independent_quasi_static_solution(spec):
    fr, fa = 1600.0, 800.0
    expect = independent_row_loads(fr, fa)
    _, blk = _settle(spec, [0.0, -fr, fa, 0.0, 0.0, 0.0])
    got = blk.load_inner[-64:].mean(axis=0).reshape(2, Z_ROW)
    # Row 0 carries the axial load and more of the radial one; row 1 only near the load line.
    assert expect[0].sum() > 1.5 * expect[1].sum()
    for row in range(2):
        assert got[row].sum() == pytest.approx(expect[row].sum(), rel=0.02)
        assert got[row].max() == pytest.approx(expect[row].max(), rel=0.02)
    assert np.sum(got[1] > 1.0) == np.sum(expect[1] > 1.0)


# ------------------------------------------------------------------------- downstream

def test_reduced_fidelity_refuses_rows_and_auto_chooses_full(spec):
    from reb_ros.sim.fidelity import available_fidelities

    with pytest.raises(ModelError, match='rows=2 with fidelity=reduced'):
        Simulator(spec, RunConfig(fidelity='reduced'))
    assert available_fidelities(spec) == ('full',)


def test_race_defect_sits_on_one_row(spec):
    from reb_ros.model.build import Defect, build

    m = build(spec, (Defect('outer', 0.0847, 0.13e-3, race_row=1),))
    assert m.dmg[0, L.DM_BALL] == 1.0
    with pytest.raises(ModelError, match='row=2 must name one of the bearing rows 0..1'):
        build(spec, (Defect('outer', 0.0847, 0.13e-3, race_row=2),))


def test_bag_records_rows_and_old_bags_read_as_one_row(spec, tmp_path):
    from reb_ros.io import BagWriter, read_bag
    from reb_ros.io import messages as msgs

    sim = Simulator(spec, RunConfig(load=constant([0.0, -1600.0, 0.0, 0, 0, 0], 6)))
    out = tmp_path / 'bag'
    with BagWriter(out, metadata={}, z=spec.n_elements, rows=spec.rows) as writer:
        writer.write_block(sim.advance(256))
    bag = read_bag(out)
    assert bag.rows == 2 and bag.load_inner.shape[1] == 24
    assert bag.metadata['reb.rows'] == '2'
    assert msgs.ball_label(1) == 'ball'           # the label of every earlier bag
    assert msgs.parse_ball_label('ball', 24) == 1
    assert msgs.parse_ball_label(msgs.ball_label(2), 24) == 2


def test_free_frictionless_pair_keeps_linear_and_angular_momentum():
    """
    Rows' contacts and pockets off the bearing plane: every reaction moment has its arm.

    The outer ring free (zero housing stiffness), no gravity, no friction or damping, random
    body velocities: a contact whose moment on a ring or the cage missed the axial offset of
    its row would change the angular momentum at once (paper 3.3 with shared bodies).
    """
    from test_conservation import invariants

    from reb_ros.model.build import build
    from reb_ros.model.initial import initial_state

    base = load_spec('skf3205a')
    zeros = tuple((0.0,) * 6 for _ in range(6))
    spec = dataclasses.replace(
        base, gravity=False, solver=dataclasses.replace(base.solver, method='rk4'),
        housing=dataclasses.replace(base.housing, kind='flexible', stiffness=zeros,
                                    damping=zeros))
    model = build(spec, frictionless=True, drive='free')
    y0 = initial_state(model, np.array([0.0, -500.0, 300.0]), 30.0,
                       moment=np.array([5.0, 0.0, 0.0]))
    rng = np.random.default_rng(20250301)
    s = y0.reshape(3 + model.z, L.NB)
    s[:, L.S_V:L.S_V + 3] += rng.normal(0.0, 3e-3, (3 + model.z, 3))
    s[:, L.S_W:L.S_W + 3] += rng.normal(0.0, 3.0, (3 + model.z, 3))
    config = RunConfig(load=constant([0.0] * 6, 6), frictionless=True, drive='free')
    sim = Simulator(spec, config, model=model, y0=y0)
    p0, h0, _, p_scale, h_scale = invariants(model, sim.y)
    loads = []
    for _ in range(10):
        loads.append(sim.advance(10).load_inner)
        p, h, _, _, _ = invariants(model, sim.y)
        assert np.max(np.abs(p - p0)) <= 1e-9 * p_scale
        assert np.max(np.abs(h - h0)) <= 1e-6 * h_scale
    loads = np.concatenate(loads)
    # Both rows' contacts work during the run.
    assert loads[:, :Z_ROW].max() > 50.0 and loads[:, Z_ROW:].max() > 50.0
