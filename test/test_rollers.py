"""
Roller bearings (issue 4, started): specs, Table 2 rules and kinematics; no contact model yet.

NJ 305 at 1000 rpm (paper 4.2): the fault frequencies of the model's own geometry, pitch
diameter (34 + 54) / 2 = 44 mm (the paper's "theoretical" values use the catalogue 43.5 mm).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from reb_ros.errors import ModelError
from reb_ros.model.build import build
from reb_ros.spec import fault_frequencies, load_spec

REPO = Path(__file__).resolve().parents[1]


def test_nj305_is_table_4_and_has_its_own_kinematics():
    spec = load_spec('nj305')
    re_ = spec.rolling_element
    assert (re_.kind, re_.count, re_.diameter) == ('cylindrical', 11, 10e-3)
    n = 1000 / 60
    g = 10 / 44
    ff = fault_frequencies(spec, 1000 * 3.141592653589793 / 30)
    assert ff.bpfo_hz == pytest.approx(11 * n / 2 * (1 - g), rel=1e-9)
    assert ff.bpfi_hz == pytest.approx(11 * n / 2 * (1 + g), rel=1e-9)
    # The paper's Table 7 "theoretical" BPFO (70.59 Hz) uses a 43.5 mm pitch: ours differs.
    assert ff.bpfo_hz == pytest.approx(70.83, abs=0.01)


def test_rollers_are_not_simulated_yet_and_say_so():
    with pytest.raises(ModelError, match='no roller contacts yet'):
        build(load_spec('nj305'))
    env = dict(os.environ, PYTHONPATH=str(REPO))
    res = subprocess.run([sys.executable, '-m', 'reb_ros.cli', 'frequencies', 'nj305',
                          '--speed-rpm', '1000', '--json'], capture_output=True, text=True,
                         env=env, timeout=60)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)['bpfo_hz'] == pytest.approx(70.83, abs=0.01)
