"""
Thrust ball bearing (issue 4, paper 3.2, Table 3: contact angle 90 deg).

Under a centred axial load every ball carries F_a / Z (Harris & Kotzalas, Essential Concepts,
ch. 7: Q = F_a / (Z sin a) with a = 90 deg), and the cage turns at half the shaft-washer speed
(eq. 13 with cos a = 0).
"""

import dataclasses
import math

import numpy as np
import pytest

from reb_ros.sim.simulator import RunConfig, Simulator, constant
from reb_ros.spec import fault_frequencies, load_spec

FA = 1000.0
OMEGA = 600 * math.pi / 30


@pytest.fixture(scope='module')
def run():
    spec = dataclasses.replace(load_spec('skf51105'), gravity=False)
    sim = Simulator(spec, RunConfig(speed=constant(OMEGA),
                                    load=constant([0.0, 0.0, FA, 0.0, 0.0, 0.0], 6)))
    blocks = [sim.advance(1024) for _ in range(6)]
    tail = blocks[2:]
    return spec, np.concatenate([b.load_inner for b in tail]), \
        np.concatenate([b.cage_speed for b in tail]), np.concatenate([b.load_outer for b in tail])


def test_kinematics_of_a_thrust_bearing():
    spec = load_spec('skf51105')
    ff = fault_frequencies(spec, OMEGA)
    assert math.degrees(ff.contact_angle) == pytest.approx(90.0)
    assert ff.ftf_hz == pytest.approx(0.5 * OMEGA / (2 * math.pi))
    assert ff.bpfo_hz == pytest.approx(ff.bpfi_hz)


def test_balls_share_a_centred_axial_load_equally(run):
    _, q_in, _, q_out = run
    mean_per_ball = q_in.mean(axis=0)
    assert mean_per_ball == pytest.approx(np.full(14, FA / 14), rel=0.01)
    assert q_out.mean(axis=0) == pytest.approx(np.full(14, FA / 14), rel=0.01)


def test_cage_follows_the_thrust_kinematics(run):
    spec, _, cage, _ = run
    expected = 2 * math.pi * fault_frequencies(spec, OMEGA).ftf_hz
    assert cage.mean() == pytest.approx(expected, rel=0.01)
    assert cage.mean() < expected * 1.002


def test_reb_simulate_loads_a_thrust_bearing_axially_by_default(tmp_path):
    from reb_ros.cli import main
    from reb_ros.io import read_bag

    out = tmp_path / 'bag'
    assert main(['simulate', 'skf51105', '--duration', '0.02', '--out', str(out),
                 '--quiet']) == 0
    loads = read_bag(out).load_inner[-1]
    assert loads == pytest.approx(np.full(14, 1600.0 / 14), rel=0.01)
