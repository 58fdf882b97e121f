"""
A block that blows up is rerun at a lower step; a tilting single row starts balanced.

The imex step is set at the start from the contact modes there (``imex_step_limit``); loads
above the static ones can pass that limit for a moment. solver.step_halvings lets the
simulator rerun such a block from its start with the step halved, keeping the published step
grid. The SKF 7205 at 2000 N radial and 300 N axial (issue 16's case) needs both: its inner
ring tilts 7.7 mrad at equilibrium, which the start must solve, and its loads then pass the
start's step limit.
"""

import dataclasses
import math

import numpy as np
import pytest
import yaml

from reb_ros.errors import IntegrationError, SpecError
from reb_ros.kernels import layout as L
from reb_ros.sim.simulator import RunConfig, Simulator, constant
from reb_ros.spec import load_spec, load_spec_text, spec_to_dict


def with_solver(spec, **kw):
    return dataclasses.replace(spec, solver=dataclasses.replace(spec.solver, **kw))


def too_coarse(halvings):
    """ER16K on the imex with 2 steps a sample (49 us at 10240 Hz): it blows up in ms."""
    spec = with_solver(load_spec('er16k'), imex_time_step=5e-5, step_halvings=halvings)
    sim = Simulator(spec, RunConfig())
    sim.n_sub, sim.h = 2, sim.sample_dt / 2
    return sim


def run(sim, n_blocks, block=256):
    return np.concatenate([sim.advance(block).acceleration for _ in range(n_blocks)])


def test_a_block_that_blows_up_is_rerun_at_a_lower_step():
    sim = too_coarse(halvings=3)
    acc = run(sim, 20)
    assert sim.lowered_steps, 'the step was never lowered'
    t_fail, h_from, h_to = sim.lowered_steps[0]
    assert h_from == pytest.approx(sim.sample_dt / 2) and h_to == pytest.approx(h_from / 2)
    assert sim.n_sub == 2 * sim.step_divisor and sim.step_divisor <= 8
    assert np.all(np.isfinite(acc))
    # The rescued run carries the same vibration as one at the default step (the model is
    # chaotic: compared by the radial RMS over the last 0.25 s). The horizontal RMS alone
    # still grows through the first second and scatters by +-10 % between starts perturbed
    # by 1e-12 (0.134-0.165 m/s^2, measured 2026-12-24); the radial one by +-5 %.
    ref = run(Simulator(load_spec('er16k'), RunConfig()), 20)
    tail = slice(-2560, None)
    rms, ref_rms = acc[tail].std(axis=0), ref[tail].std(axis=0)
    assert np.hypot(*rms[:2]) == pytest.approx(np.hypot(*ref_rms[:2]), rel=0.25)


def test_without_halvings_the_first_blow_up_is_reported():
    sim = too_coarse(halvings=0)
    with pytest.raises(IntegrationError, match='Integration failed') as err:
        run(sim, 20)
    assert not sim.lowered_steps
    assert 'lowered' not in str(err.value)


def test_halvings_are_bounded_and_named_in_the_error():
    # RK4 at 1e-4 s blows up at every step down to 1.25e-5 s: reported after three halvings.
    spec = with_solver(load_spec('er16k'), method='rk4', time_step=1e-4)
    sim = Simulator(spec, RunConfig())
    with pytest.raises(IntegrationError, match=r'lowered from') as err:
        run(sim, 4, block=64)
    assert len(sim.lowered_steps) == 3 and sim.step_divisor == 8
    assert err.value.partial_block is not None


def start_7205(axial, frictionless=False, method='auto'):
    spec = with_solver(load_spec('skf7205'), method=method)
    return Simulator(spec, RunConfig(speed=constant(1200 * math.pi / 30),
                                     load=constant([0, -2000, axial, 0, 0, 0], 6),
                                     frictionless=frictionless))


def test_a_tilting_single_row_starts_at_its_equilibrium():
    sim = start_7205(300, frictionless=True)
    y, dy, m = sim.y, sim.derivative(), sim.model
    oi = L.B_IN * L.NB
    q = y[oi + L.S_Q:oi + L.S_Q + 4]
    assert 2.0 * math.hypot(q[1], q[2]) > 5e-3          # the ring tilts (7.7 mrad here)
    # The moment on the ring and the radial and axial force on every ball a race loads vanish
    # at the start (without the tilt the ring starts with the whole moment; with the balls it
    # leaves touching one race unsolved, two of them are pushed inwards with about 1.7 kN).
    # The tangential forces, and the unloaded balls, are the cage's to hold.
    moment = m.inertia[L.B_IN, :2] * dy[oi + L.S_W:oi + L.S_W + 2]
    assert np.abs(moment).max() < 1e-3 * 2000 * 0.5 * m.d_pitch
    nc = L.n_contacts(m.z, m.n_race)
    race_load = sim.diag[L.DG_LOAD * nc:L.DG_LOAD * nc + m.n_race * m.z].reshape(m.n_race, m.z)
    loaded = np.flatnonzero(race_load.max(axis=0) > 0.0)
    assert loaded.size >= 5
    for j in loaded:
        ob = (L.B_BALL0 + j) * L.NB
        force = m.mass[L.B_BALL0 + j] * dy[ob + L.S_V:ob + L.S_V + 3]
        e_rho = y[ob:ob + 2] / np.linalg.norm(y[ob:ob + 2])
        assert abs(force[:2] @ e_rho) < 1.0 and abs(force[2]) < 1.0, (j, force)


def test_the_issue_case_runs_past_its_old_failure():
    # It stopped at t = 31 us with 'the inner ring (component 0) became non-finite'. Run
    # 12.5 ms, 400 times as long. When the default step blows up on it (then rerun at half
    # the step) and when the ring, which cannot carry this load, walks apart are chaotic
    # times: 0.4 ms and 67 ms, or 13.7 ms and 19.7 ms, for two starts 3e-12 apart.
    sim = start_7205(300)
    acc = run(sim, 2, block=64)
    assert np.all(np.isfinite(acc)) and sim.status == 'running'


@pytest.mark.parametrize('value', [-1, 11, 1.5, True])
def test_a_bad_step_halvings_is_refused_by_name(value):
    d = spec_to_dict(load_spec('er16k'))
    d['solver']['step_halvings'] = value
    with pytest.raises(SpecError, match=r'solver\.step_halvings'):
        load_spec_text(yaml.safe_dump(d))


@pytest.mark.parametrize('name,method', [('er16k', 'imex'), ('er16k', 'rk4'), ('nj305', 'imex')])
def test_a_rerun_block_repeats_the_first_attempt_bit_for_bit(name, method):
    # What a rerun starts from: the state and every work array the kernel changes (a failed
    # attempt leaves non-finite Newton starts behind: SKF 7205 at 2000 N radial and 150 N
    # axial then failed at its first step at every lower step).
    sim = Simulator(with_solver(load_spec(name), method=method), RunConfig())
    sim.advance(32)
    y0, snap = sim.y.copy(), sim.stepper.snapshot()
    first = sim.stepper.advance(sim.y, sim.t, 32, sim._commands())
    out, y1 = first.out.copy(), sim.y.copy()
    sim.y[:] = y0
    sim.stepper.restore(snap)
    again = sim.stepper.advance(sim.y, sim.t, 32, sim._commands())
    assert np.array_equal(again.out, out) and np.array_equal(sim.y, y1)


def test_coming_apart_names_the_short_axial_load():
    from reb_ros.model.build import build
    from reb_ros.sim.simulator import axial_load_hint

    spec = load_spec('skf7205')
    alpha0 = build(spec, ()).alpha0
    hint = axial_load_hint(spec, alpha0, [0.0, -2000.0, 300.0])
    need = 2000.0 * math.tan(alpha0)
    assert '300 N axial' in hint and f'{need:.0f} N' in hint
    assert axial_load_hint(spec, alpha0, [0.0, -1600.0, 1600.0]) == ''   # 1600 > 1343 N
    assert axial_load_hint(load_spec('skf6205'), 0.0, [0.0, -2000.0, 0.0]) == ''
