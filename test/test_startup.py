"""
What the node's start imports: the run path leaves out scipy.signal and the bag modules.

scipy.signal cost about 1 s of the node's start-up (``python -X importtime``), the io
package's reader, recovery, writer and metadata modules 0.15-0.3 s more; neither is needed
before the first sample unless the node records. The node module itself needs rclpy, so its
non-ROS imports stand in for it here.
"""

import json
import os
import subprocess
import sys

import pytest

import reb_ros.io as io

HEAVY = ('scipy.signal', 'scipy.stats', 'reb_ros.io.reader', 'reb_ros.io.recovery',
         'reb_ros.io.writer', 'reb_ros.io.metadata', 'mcap')


def test_the_run_path_leaves_out_scipy_signal_and_the_bag_modules():
    code = ('import json, sys; import reb_ros.sim.realtime, reb_ros.io.encoder; '
            f'print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         env=os.environ, check=True)
    assert json.loads(out.stdout) == []


def test_the_io_names_load_on_first_use():
    from reb_ros.io import BagWriter, read_bag
    from reb_ros.io.reader import read_bag as direct
    from reb_ros.io.writer import BagWriter as writer

    assert BagWriter is writer and read_bag is direct
    assert set(io.__all__) <= set(dir(io))
    for name in io.__all__:
        assert getattr(io, name) is not None
    with pytest.raises(AttributeError, match="'reb_ros.io' has no attribute 'no_such_name'"):
        io.no_such_name


def test_the_node_module_leaves_them_out_too():
    pytest.importorskip('rclpy')
    code = ('import json, sys; import reb_ros.node.bearing_node; '
            f'print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         env=os.environ, check=True)
    assert json.loads(out.stdout) == []


def test_a_verb_imports_only_its_own_module():
    # `reb node` paid 1.1 s for the other verbs' imports (analysis, scipy.stats) when the
    # parser imported every verb to list it.
    code = ('import json, sys; from reb_ros.cli import main, VERBS\n'
            'try:\n    main(["node", "--help"])\nexcept SystemExit:\n    pass\n'
            'print(json.dumps([v for v in VERBS if "reb_ros.cli." + v in sys.modules] + '
            '[m for m in ("scipy", "numba", "reb_ros.analysis") if m in sys.modules]))')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         env=os.environ, check=True)
    assert json.loads(out.stdout.splitlines()[-1]) == ['node']


def test_the_verb_list_comes_from_the_sources():
    from reb_ros.cli import VERBS, build_parser

    listed = build_parser(['--help']).format_help()
    loaded = build_parser().format_help()
    assert listed == loaded
    for verb in VERBS:
        assert verb in listed


def test_a_start_loads_no_scipy_solver():
    # scipy.optimize, .special and .spatial took 0.4-0.6 s of every start; the model's own
    # solvers (reb_ros/model/solve.py) replace them on the path to the first sample (numba
    # imports the bare scipy package to check its version, and scipy.linalg.cython_blas for
    # its BLAS when it loads the first kernel: 0.18 s).
    code = ('import json, sys\n'
            'from reb_ros.sim.simulator import RunConfig, Simulator, constant\n'
            'from reb_ros.spec import load_spec\n'
            'for name, fidelity, axial in (("er16k", "full", 0), ("er16k", "reduced", 0),'
            ' ("nj305", "full", 0), ("qj205", "full", 0), ("skf7205", "full", 1600)):\n'
            '    load = constant([0, -1600, axial, 0, 0, 0], 6)\n'
            '    Simulator(load_spec(name), RunConfig(fidelity=fidelity, load=load)).advance(2)\n'
            'print(json.dumps([m for m in ("scipy.optimize", "scipy.special", "scipy.spatial")'
            ' if m in sys.modules]))')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         env=os.environ, check=True)
    assert json.loads(out.stdout.splitlines()[-1]) == []
