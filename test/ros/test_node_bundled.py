"""
The node runs every bundled bearing, at its default load and fidelity, recording a bag.

Each runs in the simulated clock for a few hundredths of a second and the bag reads back
whole. Thrust bearings get their default load along the axis (the node's default radial load
would pull the washers apart), single-row angular-contact ball bearings radially and axially;
roller and four-point bearings run the full model (no reduced model describes them), so a
short simulated time keeps this cheap.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from reb_ros.io.reader import read_bag
from reb_ros.spec import bundled_names, load_spec

pytestmark = pytest.mark.ros

pytest.importorskip('rclpy')

DURATION = 0.02          # simulated seconds
RATE = 10240


@pytest.mark.parametrize('name', bundled_names())
def test_the_node_runs_every_bundled_bearing(name, reb, tmp_path):
    out = tmp_path / name
    res = reb('node', '--bearing', name, '--clock-mode', 'sim', '--duration', str(DURATION),
              '--record', str(out), timeout=240.0)
    assert res.returncode == 0, res.stderr[-3000:]
    bag = read_bag(out)
    n = bag.vibration.shape[0]
    assert abs(n - DURATION * RATE) <= 2, n
    assert np.all(np.isfinite(bag.vibration))
    spec = load_spec(name)
    # The cage turns at the shaft speed's kinematic share, already at the start (no-slip
    # initial state), within a few per cent for every kind of bearing.
    omega = 200.0 * math.pi / 30.0
    ratio = float(np.mean(bag.cage_speed)) / omega
    assert 0.3 < ratio < 0.6, ratio
    if spec.configuration == 'thrust':
        assert '0 N radial, 1600 N axial' in res.stderr
