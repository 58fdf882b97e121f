"""
The housing body (spec ``housing.kind: body``): spec rules, statics, modes, every integrator,
and the demonstrations on the ER16K at the bundled defaults.

Expected values come from this file: the housing's natural frequencies from the spec's
matrices and masses (and, for the bearing on its pedestal, from the linearised Hertz
contacts at the static start, k = 1.5 Q / delta per contact, Harris & Kotzalas, Essential
Concepts, ch. 7), the fault frequencies from the paper's eq. 11-13 with the raceways' pitch
diameter, and the noise floor from the accelerometer's stated density.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.signal import welch

from reb_ros.analysis import Record, analyze
from reb_ros.errors import ModelError, SpecError
from reb_ros.kernels import layout as L
from reb_ros.kernels.state import scratch
from reb_ros.kernels.stepper import evaluate
from reb_ros.model.build import Defect, build
from reb_ros.model.initial import initial_state
from reb_ros.sim.simulator import RunConfig, Simulator, constant
from reb_ros.spec import load_spec
from reb_ros.spec.schema import Housing
from reb_ros.spec.validate import build_spec

RATE = 10240.0
SPEED = 200.0 * math.pi / 30.0
G = 9.80665


def diag6(values):
    return tuple(tuple(float(values[i]) if i == j else 0.0 for j in range(6)) for i in range(6))


def elastic_fit(spec, k_h=2.0e8):
    """The spec's housing body with the ring on a spring K_h (a body of its own)."""
    h = spec.housing
    k = [k_h] * 3 + [k_h * 0.02 ** 2] * 3
    m_o = build(dataclasses.replace(spec, housing=Housing())).mass[L.B_OUT]
    c = [2 * 0.02 * math.sqrt(kk * mm) for kk, mm in zip(k, [m_o] * 3 + [1e-5] * 3)]
    return dataclasses.replace(spec, housing=dataclasses.replace(
        h, stiffness=diag6(k), damping=diag6(c)))


def spec_data(**housing):
    """The ER16K's YAML data with the housing section ``housing``."""
    from reb_ros.spec.read import read_spec_source, yaml_load
    data = yaml_load(read_spec_source('er16k')[0], 'er16k')
    data['housing'] = housing
    return data


# --------------------------------------------------------------------------- spec rules
def test_bundled_bearings_have_a_housing_body_with_its_modes_in_the_stated_bands():
    """Every bundled bearing: a housing body, ring and pedestal at 3 / 3.5 / 4 kHz, 3 %."""
    from reb_ros.spec import bundled_names
    for name in bundled_names():
        spec = load_spec(name)
        h = spec.housing
        assert h.kind == 'body' and h.stiffness is None, name
        m = build(spec)
        k = np.diag(np.asarray(h.ground_stiffness))
        c = np.diag(np.asarray(h.ground_damping))
        mm = np.concatenate([[m.mass[L.B_OUT]] * 3, m.inertia[L.B_OUT]])
        f = np.sqrt(k / mm) / (2 * math.pi)
        assert np.allclose(f, [3000, 3000, 3500, 4000, 4000, 4000], rtol=2e-3), (name, f)
        zeta = c / (2 * np.sqrt(k * mm))
        assert np.allclose(zeta, 0.03, rtol=2e-3), (name, zeta)
        # The one body carries the pedestal: ring plus housing mass.
        rigid = build(dataclasses.replace(spec, housing=Housing()))
        assert m.mass[L.B_OUT] == pytest.approx(rigid.mass[L.B_OUT] + h.mass)
        assert m.mass.size == rigid.mass.size


def test_the_default_housing_keeps_every_bearings_step():
    """The fitted pedestal is heavy and soft against the contacts: no bundled step changes."""
    from reb_ros.defaults import default_load
    from reb_ros.spec import bundled_names
    for name in bundled_names():
        spec = load_spec(name)
        radial, axial = default_load(spec)
        load = constant([0.0, -radial, axial, 0.0, 0.0, 0.0], 6)
        h_body = Simulator(spec, RunConfig(sensor='housing', load=load)).h
        h_rigid = Simulator(dataclasses.replace(spec, housing=Housing()),
                            RunConfig(sensor='inner_ring', load=load)).h
        assert h_body == h_rigid, (name, h_body, h_rigid)


@pytest.mark.parametrize('housing, key', [
    ({'kind': 'body', 'inertia': [1e-3] * 3, 'ground_stiffness': [1e9] * 6}, 'housing.mass'),
    ({'kind': 'body', 'mass': 2.0, 'ground_stiffness': [1e9] * 6}, 'housing.inertia'),
    ({'kind': 'body', 'mass': 2.0, 'inertia': [1e-3] * 3}, 'housing.ground_stiffness'),
    ({'kind': 'body', 'mass': -2.0, 'inertia': [1e-3] * 3, 'ground_stiffness': [1e9] * 6},
     'housing.mass'),
    ({'kind': 'body', 'mass': 2.0, 'inertia': [1e-3, 0.0, 1e-3],
      'ground_stiffness': [1e9] * 6}, 'housing.inertia'),
    ({'kind': 'body', 'mass': 2.0, 'inertia': [1e-3] * 3,
      'ground_stiffness': [1e9, 0.0, 1e9, 1e6, 1e6, 1e6]}, 'housing.ground_stiffness'),
    ({'kind': 'body', 'mass': 2.0, 'inertia': [1e-3] * 3, 'ground_stiffness': [1e9] * 6,
      'damping': [1.0] * 6}, 'housing.damping'),
    ({'kind': 'rigid', 'mass': 2.0}, 'housing.mass'),
    ({'kind': 'flexible', 'stiffness': [1e9] * 6, 'ground_stiffness': [1e9] * 6},
     'housing.ground_stiffness'),
    ({'kind': 'body', 'mass': 2.0, 'inertia': [1e-3] * 2, 'ground_stiffness': [1e9] * 6},
     'housing.inertia'),
    ({'kind': 'pedestal'}, 'housing.kind'),
])
def test_housing_keys_are_checked(housing, key):
    with pytest.raises(SpecError, match=key.replace('.', r'\.')):
        build_spec(spec_data(**housing), 'test.yaml')


def test_diagonal_shorthand_is_the_full_matrix():
    full = [[1e9 if i == j else 0.0 for j in range(6)] for i in range(6)]
    a = build_spec(spec_data(kind='body', mass=2.0, inertia=[1e-3] * 3,
                             ground_stiffness=[1e9] * 6))
    b = build_spec(spec_data(kind='body', mass=2.0, inertia=[1e-3] * 3,
                             ground_stiffness=full))
    assert a.housing == b.housing
    assert a.housing.ground_damping == diag6([0.0] * 6)   # defaults to no damping


def test_housing_body_round_trips_through_the_dumped_spec():
    """A bag stores the spec as YAML: the housing body reads back the same."""
    from reb_ros.spec.load import dump_spec, load_spec_text
    for spec in (load_spec('er16k'), elastic_fit(load_spec('er16k'))):
        assert load_spec_text(dump_spec(spec)).housing == spec.housing


def test_sensor_locations():
    """housing, outer_ring, inner_ring (and the old names inner, outer) name their bodies."""
    spec = load_spec('er16k')
    par = {s: build(spec, sensor=s).par[L.P_SENSOR]
           for s in ('housing', 'outer_ring', 'inner_ring', 'inner', 'outer')}
    assert par['housing'] == par['outer_ring'] == par['outer'] == L.B_OUT   # fitted rigidly
    assert par['inner_ring'] == par['inner'] == L.B_IN
    elastic = build(elastic_fit(spec), sensor='housing')
    assert elastic.par[L.P_SENSOR] == elastic.par[L.P_HOUSING] == elastic.mass.size - 1
    rigid = dataclasses.replace(spec, housing=Housing())
    with pytest.raises(ModelError, match='housing.kind: body'):
        build(rigid, sensor='housing')
    with pytest.raises(ModelError, match='rigid'):
        build(rigid, sensor='outer_ring')
    with pytest.raises(ModelError, match="sensor='middle'"):
        build(spec, sensor='middle')


# --------------------------------------------------------------------------- statics
@pytest.mark.parametrize('elastic', [False, True])
def test_static_start_balances_the_housing(elastic):
    """At the static start the housing (and the ring in it) carry the load and their weight."""
    spec = load_spec('er16k')
    if elastic:
        spec = elastic_fit(spec)
    m = build(spec, sensor='housing')
    force = np.array([0.0, -1600.0, 0.0])
    y = initial_state(m, force, SPEED)
    assert y.size == L.NB * m.mass.size
    # The ground carries the load and the weights (the balls' and the cage's, 0.1 % of it,
    # are left to the dynamics).
    k_g = np.diag(np.asarray(spec.housing.ground_stiffness))
    hb = int(m.par[L.P_HOUSING]) or L.B_OUT
    u_h = y[hb * L.NB + 1]
    assert u_h == pytest.approx(-(1600.0 + m.mass.sum() * G) / k_g[1], rel=0.002)
    # Forces on the housing and the outer ring at the start: small against the load.
    z = m.z
    work = scratch(m.mass.size, np.full((L.N_VI, L.n_contacts(z)), 1e-4),
                   np.zeros(L.n_diag(z)))
    from reb_ros.kernels.state import Commands
    cmd = Commands(np.zeros(1), np.array([[SPEED]]), np.zeros(1),
                   np.array([[0.0, -1600.0, 0.0, 0.0, 0.0, 0.0]]))
    dy = np.zeros_like(y)
    evaluate(0.0, y, dy, m.arrays(), cmd, work)
    for b in {hb, L.B_OUT}:
        f = m.mass[b] * dy[b * L.NB + L.S_V:b * L.NB + L.S_V + 3]
        assert np.max(np.abs(f)) < 0.02 * 1600.0, (b, f)


# --------------------------------------------------------------------------- modes
def test_housing_modes_of_the_two_body_system():
    """housing_modes: the ring on K_h to the housing on K_g, the two-mass formula."""
    from reb_ros.model.housing import housing_modes
    spec = elastic_fit(load_spec('er16k'))
    m = build(spec, sensor='housing')
    hb = int(m.par[L.P_HOUSING])
    m1, m2 = m.mass[L.B_OUT], m.mass[hb]
    k1 = spec.housing.stiffness[0][0]
    k2 = spec.housing.ground_stiffness[0][0]
    # det([[k1 - m1 w2, -k1], [-k1, k1 + k2 - m2 w2]]) = 0
    a, b, c = m1 * m2, -(m1 * (k1 + k2) + m2 * k1), k1 * k2
    w2 = np.sort(np.roots([a, b, c]).real)
    got = housing_modes(m)
    for w in np.sqrt(w2):
        assert np.min(np.abs(got / w - 1)) < 1e-9, (w, got)


def pedestal_modes(sim):
    """
    The coupled vertical modes (Hz) of the inner ring on its contacts and the pedestal.

    At the simulator's state (the static start of a new one).
    Two masses along y: the inner ring (m_i) on the loaded balls, each the series of its
    two Hertz contacts (k = 1.5 Q / delta at the static start) projected on y (sin^2 of the
    ball's azimuth), the pedestal (ring and housing, m_o) on the ground's k_g,yy.
    """
    m = sim.model
    z = m.z
    nc = L.n_contacts(z)
    work = scratch(m.mass.size, sim.vimp.copy(), np.zeros(L.n_diag(z)))
    y = sim.y.copy()
    evaluate(0.0, y, np.zeros_like(y), m.arrays(), sim._commands(), work)
    delta = work.diag[:2 * z].reshape(2, z)
    q = work.diag[2 * nc:2 * nc + 2 * z].reshape(2, z)
    k = np.where(delta > 0, 1.5 * q / np.maximum(delta, 1e-30), 0.0)
    kb = np.where((k[0] > 0) & (k[1] > 0), k[0] * k[1] / np.maximum(k[0] + k[1], 1e-30), 0)
    pos = np.array([y[(L.B_BALL0 + j) * L.NB:(L.B_BALL0 + j) * L.NB + 2] for j in range(z)])
    k_c = float((kb * np.sin(np.arctan2(pos[:, 1], pos[:, 0])) ** 2).sum())
    k_g = sim.spec.housing.ground_stiffness[1][1]
    mass = np.diag([m.mass[L.B_IN], m.mass[L.B_OUT]])
    stiff = np.array([[k_c, -k_c], [-k_c, k_c + k_g]])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(mass, stiff)).real)
    return np.sqrt(w2) / (2 * math.pi)


def psd_mode(x, f_expected, fs=RATE, half_width=0.15):
    """
    The PSD around f_expected: its maximum's and its centroid's frequency (Hz) within
    +-half_width, and the band's maximum over the median of the flanks (0.7-0.8 and 1.2-1.3
    f_expected).
    """
    f, p = welch(x, fs=fs, nperseg=2048)
    sel = (f > (1.0 - half_width) * f_expected) & (f < (1.0 + half_width) * f_expected)
    flanks = ((f > 0.7 * f_expected) & (f < 0.8 * f_expected)) | (
        (f > 1.2 * f_expected) & (f < 1.3 * f_expected))
    centroid = float((f[sel] * p[sel]).sum() / p[sel].sum())
    return f[sel][np.argmax(p[sel])], centroid, float(np.max(p[sel]) / np.median(p[flanks]))


# --------------------------------------------------------------------------- integrators
def short_run(spec, method, duration=0.02, sensor='housing', fidelity='full', defects=()):
    spec = dataclasses.replace(spec, accelerometer=dataclasses.replace(spec.accelerometer,
                                                                       ideal=True))
    if method in ('rk4', 'imex'):
        spec = dataclasses.replace(spec, solver=dataclasses.replace(spec.solver,
                                                                    method=method))
    sim = Simulator(spec, RunConfig(speed=constant(SPEED), sensor=sensor, fidelity=fidelity,
                                    defects=tuple(defects)))
    n = int(round(duration * RATE))
    blocks = [sim.advance(min(1024, n - k)) for k in range(0, n, 1024)]
    assert sim.status == 'running'
    return sim, np.concatenate([b.acceleration for b in blocks])


@pytest.mark.parametrize('name, method, elastic', [
    ('er16k', 'rk4', False), ('er16k', 'imex', False), ('er16k', 'reduced', False),
    ('er16k', 'rk4', True), ('er16k', 'imex', True), ('er16k', 'reduced', True),
    ('nj305', 'imex', False), ('nj305', 'imex', True),
])
def test_every_integrator_steps_the_housing(name, method, elastic):
    """
    A spall's impacts ring the housing: the housing moves, about its static offset.

    Each integrator (RK4, ball imex, roller imex, reduced) with the ring fitted rigidly and on
    a ring-housing spring; the housing's mean vertical position stays at K_g^-1 of the load
    and the weights (2 %), and its acceleration is not zero.
    """
    spec = load_spec(name)
    if elastic:
        spec = elastic_fit(spec)
    fid = 'reduced' if method == 'reduced' else 'full'
    sim, acc = short_run(spec, method, duration=0.1, fidelity=fid,
                         defects=(Defect('outer', 0.0847, 0.13e-3, position=-0.5 * math.pi,
                                         entry='eq10'),))
    assert np.all(np.isfinite(acc)) and np.std(acc[:, 1]) > 1e-3
    hb = int(sim.model.par[L.P_HOUSING])
    if fid == 'reduced':
        u_h = sim.y[L.R_HOUS + 1] if hb else sim.y[L.R_OUT + 1]
    else:
        u_h = sim.y[(hb or L.B_OUT) * L.NB + 1]
    k_g = spec.housing.ground_stiffness[1][1]
    expected = -(1600.0 + sim.model.mass.sum() * G) / k_g
    assert u_h == pytest.approx(expected, rel=0.05), (u_h, expected)


@pytest.mark.parametrize('elastic', [False, True])
def test_imex_and_rk4_agree_on_a_knock_on_the_housing(elastic):
    """
    A knock on the housing (1 mm/s at the static start): imex against RK4, within 5 %.

    The housing's acceleration over the first 5 ms (the pedestal ringing on the bearing's
    contacts, before the runs' chaos separates them), RMS of the difference against RMS.
    """
    spec = load_spec('er16k')
    if elastic:
        spec = elastic_fit(spec)
    traces = [knock(spec, method, lambda m: [int(m.par[L.P_HOUSING]) or L.B_OUT])
              for method in ('rk4', 'imex')]
    a_rk4, a_imex = traces
    rms = np.sqrt(np.mean(a_rk4 ** 2))
    err = np.sqrt(np.mean((a_imex - a_rk4) ** 2))
    print(f'knock: RMS {rms:.4g} m/s^2, imex - rk4 {err:.3g}')
    assert rms > 1.0 and err < 0.05 * rms


def knock(spec, method, bodies, n=51, dv=1e-3):
    """The housing's vertical acceleration after a knock dv (m/s) on ``bodies`` at rest."""
    s = dataclasses.replace(
        spec, accelerometer=dataclasses.replace(spec.accelerometer, ideal=True),
        solver=dataclasses.replace(spec.solver, method=method))
    m = build(s, sensor='housing')
    y0 = initial_state(m, np.array([0.0, -1600.0, 0.0]), SPEED)
    for b in bodies(m):
        y0[b * L.NB + L.S_V + 1] += dv
    sim = Simulator(s, RunConfig(speed=constant(SPEED), sensor='housing'), model=m, y0=y0)
    return sim.advance(n).acceleration[:, 1]


def test_a_stiff_ring_housing_spring_tends_to_the_rigid_fit():
    """
    The limit K_h -> oo: the ring on a spring moves with its housing, the error as 1 / K_h.

    A knock on ring and housing together; the housing's acceleration over 5 ms on the
    spring (two bodies, RK4) against the rigid fit (one body): within 2 % RMS at 1e11 N/m,
    and ten times closer than at 1e10 N/m (measured 0.46 % and 4.5 %).
    """
    spec = load_spec('er16k')
    fitted = knock(spec, 'rk4', lambda m: [L.B_OUT])
    rms = np.sqrt(np.mean(fitted ** 2))
    err = {}
    for k_h in (1.0e10, 1.0e11):
        on_spring = knock(elastic_fit(spec, k_h=k_h), 'rk4',
                          lambda m: [L.B_OUT, int(m.par[L.P_HOUSING])])
        err[k_h] = np.sqrt(np.mean((on_spring - fitted) ** 2)) / rms
    print(f'K_h 1e10: {100 * err[1e10]:.2f} %, 1e11: {100 * err[1e11]:.2f} % of RMS {rms:.3g}')
    assert rms > 1.0 and err[1e11] < 0.02
    assert 0.05 < err[1e11] / err[1e10] < 0.2


def housing_energy(model, y):
    """
    Elastic energy (J) of the housing's springs: ring on housing (K_h), housing on ground.

    u = (R_h^T (r_o - r_h), theta), theta the rotation vector of q_h^-1 q_o, and
    u_h = (r_h, theta_h), each 1/2 u^T K u (scipy's rotations, not the kernel's).
    """
    from scipy.spatial.transform import Rotation

    hb = int(model.par[L.P_HOUSING])
    base = int(model.par[L.P_HOUS_BASE])
    k_h = model.par[base:base + 36].reshape(6, 6)
    k_g = model.par[base + 72:base + 108].reshape(6, 6)
    s = y.reshape(-1, L.NB)

    def rot(b):
        return Rotation.from_quat(s[b, [L.S_Q + 1, L.S_Q + 2, L.S_Q + 3, L.S_Q]])

    r_h, r_o = rot(hb), rot(L.B_OUT)
    u = np.concatenate([r_h.as_matrix().T @ (s[L.B_OUT, :3] - s[hb, :3]),
                        (r_h.inv() * r_o).as_rotvec()])
    u_h = np.concatenate([s[hb, :3], r_h.as_rotvec()])
    return 0.5 * u @ k_h @ u + 0.5 * u_h @ k_g @ u_h


def test_energy_is_conserved_with_the_housing_body():
    """
    A free, frictionless, undamped bearing in its housing body on the ground: energy stays.

    The ER16K of test_conservation (no gravity, no load, the balls and rings given random
    velocities, drive off) with the ring on K_h to the housing and the housing on K_g: the
    kinetic energy of every body, the contacts' Hertz and gap-spring energy and the housing
    springs' (:func:`housing_energy`) sum to a constant within 1e-4 over 20 ms of RK4 at
    0.5 us (measured 3.9e-5), while the housing springs' share swings (by 0.68 of it).
    """
    from test_conservation import CHUNK, DURATION, TIME_STEP, invariants, potential
    spec = elastic_fit(load_spec('er16k'))
    spec = dataclasses.replace(spec, gravity=False, solver=dataclasses.replace(
        spec.solver, method='rk4', time_step=TIME_STEP))
    model = build(spec, frictionless=True, drive='free', sensor='housing')
    assert not np.any(model.par[int(model.par[L.P_HOUS_BASE]) + 36:][:36])   # no damping
    y0 = initial_state(model, np.array([0.0, -500.0, 0.0]), 30.0)
    rng = np.random.default_rng(20261223)
    s = y0.reshape(model.mass.size, L.NB)
    s[:, L.S_V:L.S_V + 3] += rng.normal(0.0, 3e-3, (model.mass.size, 3))
    s[:, L.S_W:L.S_W + 3] += rng.normal(0.0, 3.0, (model.mass.size, 3))
    config = RunConfig(load=constant([0.0] * 6, 6), frictionless=True, drive='free',
                       sensor='housing')
    sim = Simulator(spec, config, model=model, y0=y0)
    states = [sim.y.copy()]
    for _ in range(int(round(DURATION * config.sample_rate)) // CHUNK):
        sim.advance(CHUNK)
        states.append(sim.y.copy())
    kin = np.array([invariants(model, y)[2] for y in states])
    nb = L.NB * (3 + model.z)                    # the bearing's bodies
    contacts = np.array([potential(model, y[:nb])[0] for y in states])
    springs = np.array([housing_energy(model, y) for y in states])
    total = kin + contacts + springs
    print(f"housing springs swing {(springs.max() - springs.min()) / total[0]:.3g}, energy "
          f"drift {np.max(np.abs(total - total[0])) / total[0]:.3g} of the total")
    assert springs.max() - springs.min() > 1e-2 * total[0]
    assert np.max(np.abs(total - total[0])) <= 1e-4 * total[0]


# --------------------------------------------------------------------------- demonstrations
def own_kinematics(omega):
    """Eq. 11-13 with the pitch diameter of the ER16K's raceways (paper Table 4)."""
    z, d, di, do = 9, 7.94e-3, 31.38e-3, 47.26e-3
    d_pw = 0.5 * (di + do)
    n_i = omega / (2 * math.pi)
    g = d / d_pw
    return {'shaft': n_i, 'bpfo': z * 0.5 * n_i * (1 - g), 'bpfi': z * 0.5 * n_i * (1 + g),
            'bsf2': d_pw / d * n_i * (1 - g * g)}


def default_run(defects=(), duration=3.0):
    """The ER16K at the bundled defaults (housing body, sensor on it, the noisy chain)."""
    spec = load_spec('er16k')
    assert spec.housing.kind == 'body' and not spec.accelerometer.ideal
    sim = Simulator(spec, RunConfig(sensor='housing', defects=tuple(defects)))
    blocks = [sim.advance(2048) for _ in range(int(round(duration * RATE / 2048)))]
    return sim, Record.from_blocks(blocks)


@pytest.fixture(scope='module')
def spall():
    return default_run([Defect('outer', 0.0847, 0.13e-3, entry='eq10')])


@pytest.mark.slow
def test_bpfo_on_the_housing_with_sensor_noise(spall):
    """The paper's outer spall, seen on the housing through the noisy accelerometer chain."""
    _, data = spall
    kin = own_kinematics(SPEED)
    rep = analyze(data, {k: kin[k] for k in ('bpfo', 'bpfi', 'bsf2', 'shaft')}, skip=0.3)
    found = rep.estimated_hz['bpfo']
    print(f'BPFO expected {kin["bpfo"]:.4f} Hz, found {found:.4f} Hz')
    assert abs(found / kin['bpfo'] - 1) < 0.01, (found, kin['bpfo'])
    assert rep.detected['bpfo'] and not rep.detected['bpfi']


@pytest.mark.slow
def test_pedestal_modes_show_in_the_housing_psd(spall):
    """
    The spall's impacts ring the pedestal: its coupled modes show in the PSD within 5 %.

    The two vertical modes of the inner ring on its contacts and the pedestal on the ground
    (:func:`pedestal_modes`): each a peak standing 3 times above its flanks, the PSD's
    centroid within +-15 % of it within 5 %. The lower (ring and pedestal in phase) is a
    sharp peak, within 2 %; the upper (in opposition, damped by the contacts' eq. 1
    hysteresis) a broad hump, the Hertz contacts softening in it (measured 2026-12-23: peak
    3220 Hz, centroid 3322 Hz against 3457 Hz).
    """
    _, data = spall
    expected = pedestal_modes(Simulator(load_spec('er16k'), RunConfig(sensor='housing')))
    acc = np.asarray(data.vibration)[int(0.3 * RATE):, 1]
    for k, f_k in enumerate(expected):
        peak, centroid, prominence = psd_mode(acc, f_k)
        print(f'mode {f_k:.0f} Hz: PSD peak {peak:.0f} Hz, centroid {centroid:.0f} Hz, '
              f'{prominence:.1f} x its flanks')
        assert abs(centroid / f_k - 1) < 0.05 and prominence > 3.0, (f_k, centroid, prominence)
        if k == 0:
            # The maximum within +-8 %: in 1 of 6 starts perturbed by 1e-12 an intermittent
            # response at 1855-1880 Hz (-15 %) in half of the record topped the +-15 % band,
            # while the mode stood at 2180-2190 Hz in all six (measured 2026-12-24).
            peak, _, _ = psd_mode(acc, f_k, half_width=0.08)
            assert abs(peak / f_k - 1) < 0.02, (f_k, peak)


@pytest.mark.slow
def test_healthy_noise_floor_at_the_stated_density():
    """
    The healthy record's floor is the accelerometer's: d^2 (1 + f_c / f), within 2 dB.

    In 150-450 Hz the housing's physical vibration lies below the noise (the pedestal's modes
    are kHz away); the median over the band of the Welch PSD over the stated density.
    """
    sim, data = default_run(duration=2.0)
    acc = np.asarray(data.vibration)[int(0.3 * RATE):, 1]
    f, p = welch(acc, fs=RATE, nperseg=4096)
    a = sim.spec.accelerometer
    sel = (f > 150.0) & (f < 450.0)
    stated = a.noise_density ** 2 * (1.0 + a.flicker_corner / f[sel])
    ratio_db = 10 * math.log10(float(np.median(p[sel] / stated)))
    print(f'noise floor {ratio_db:+.2f} dB against the stated density')
    assert abs(ratio_db) < 2.0
