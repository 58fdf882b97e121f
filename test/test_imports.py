"""
The import layers hold: kernels -> model -> sim -> io / analysis -> node / cli / sweep.

A module imports only from its own layer or the layers below it; the foundation (errors,
defaults, samples, the spec and the package paths) is shared by every layer above the kernels
and imports nothing above itself. Besides the order: the kernels are reached only through the
model and the simulator (io, analysis and the tools consume SampleBlocks, not kernel tables);
in the top layer only the command line reaches into the others (the node, the sweep and the
topic tools do not import cli/, nor each other); ROS packages only in node/ and topic_tools/;
bag libraries only in io/; the kernels import only math, numpy, numba and typing.
"""

from __future__ import annotations

import ast
import pathlib

import reb_ros

FOUNDATION = ('reb_ros', 'reb_ros.errors', 'reb_ros.defaults', 'reb_ros.samples',
              'reb_ros._paths', 'reb_ros.spec')
LAYERS = (('kernels',), ('model',), ('sim',), ('io', 'analysis'),
          ('node', 'cli', 'sweep', 'dataset', 'topic_tools'))
# Top-layer parts that may import the others of their layer.
ENTRY_POINTS = ('cli',)
ALLOWED_SIBLINGS = {'dataset': ('sweep',)}    # a data set is exported from a sweep's index
KERNEL_USERS = ('kernels', 'model', 'sim')
ROS_USERS = ('node', 'topic_tools')
ROS_PREFIXES = ('rclpy', 'rcl_interfaces', 'builtin_interfaces', 'rosidl', 'rmw', 'rosgraph')
BAG_LIBRARIES = ('rosbags', 'mcap', 'mcap_ros2')
# typing: the NamedTuples of kernels/state.py that group the kernels' arguments.
KERNEL_IMPORTS = ('math', 'numpy', 'numba', 'typing', '__future__')
# _jit.py configures numba's cache directory from a hash of the kernel sources.
JIT_SETUP_IMPORTS = ('hashlib', 'os', 'pathlib')


def _within(name: str, package: str) -> bool:
    return name == package or name.startswith(package + '.')


def part_of(module: str) -> str | None:
    """Return the layer part ('kernels', 'io', ...) of a reb_ros module, None: foundation."""
    if any(module == f or (f != 'reb_ros' and _within(module, f)) for f in FOUNDATION):
        return None
    if module.split('.')[1].startswith('__'):        # from .. import __version__
        return None
    return module.split('.')[1]


def rank(part: str | None) -> int:
    """Return the layer number of a part (0: the foundation)."""
    if part is None:
        return 0
    for n, layer in enumerate(LAYERS, 1):
        if part in layer:
            return n
    raise AssertionError(f'reb_ros.{part} is in no layer: add it to LAYERS')


def imported_names(source: str, module: str, is_package: bool) -> list[str]:
    """Return the absolute names that the code of ``module`` imports."""
    package = module.split('.') if is_package else module.split('.')[:-1]
    names = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            if node.module:
                names.append('.'.join(base + [node.module]))
            else:                           # from .. import defaults: the names are modules
                names += ['.'.join(base + [alias.name]) for alias in node.names]
    return names


def violations(source: str, module: str, is_package: bool = False) -> list[str]:
    """Return one line per import of ``module`` that breaks the layering."""
    bad = []
    here = part_of(module)
    for name in imported_names(source, module, is_package):
        top = name.split('.')[0]
        ros = top.startswith(ROS_PREFIXES) or top.endswith(('_msgs', '_srvs'))
        if ros and here not in ROS_USERS:
            bad.append(f'{module}: {name} (ROS outside node/ and topic_tools/)')
        if top in BAG_LIBRARIES and here != 'io':
            bad.append(f'{module}: {name} (bag library outside io/)')
        if here == 'kernels' and top != 'reb_ros' and top not in KERNEL_IMPORTS and not (
                module == 'reb_ros.kernels._jit' and top in JIT_SETUP_IMPORTS):
            bad.append(f'{module}: {name} (kernels/ import only math, numpy, numba)')
        if top != 'reb_ros' or name == '__future__':
            continue
        there = part_of(name)
        if here == 'kernels' and there != 'kernels':
            bad.append(f'{module}: {name} (kernels/ import only kernels/)')
        elif rank(there) > rank(here):
            bad.append(f'{module}: {name} (up the layers: {here or "foundation"} -> {there})')
        elif there == 'kernels' and here not in KERNEL_USERS:
            bad.append(f'{module}: {name} (past the simulator into the kernels)')
        elif (here != there and rank(here) == rank(there) == len(LAYERS)
              and here not in ENTRY_POINTS and there not in ALLOWED_SIBLINGS.get(here, ())):
            bad.append(f'{module}: {name} ({here}/ may not import {there}/)')
    return bad


def modules():
    """Yield (module name, is package, source) of every module of the package."""
    root = pathlib.Path(reb_ros.__file__).parent
    for path in sorted(root.rglob('*.py')):
        parts = ('reb_ros',) + path.relative_to(root).with_suffix('').parts
        is_package = parts[-1] == '__init__'
        yield ('.'.join(parts[:-1] if is_package else parts), is_package,
               path.read_text(encoding='utf-8'))


def test_layering_of_every_module():
    bad = []
    for module, is_package, source in modules():
        bad += violations(source, module, is_package)
    assert not bad, '\n'.join(bad)


def test_every_part_is_in_a_layer():
    for module, _, _ in modules():
        rank(part_of(module))


def test_checker_flags_forbidden_imports():
    assert violations('import rclpy', 'reb_ros.sim.simulator')
    assert violations('from sensor_msgs.msg import Imu', 'reb_ros.analysis.spectra')
    assert violations('from rcl_interfaces.msg import Parameter', 'reb_ros.cli.node')
    assert not violations('import rclpy', 'reb_ros.topic_tools.echo')
    assert violations('def f():\n    import mcap_ros2.reader', 'reb_ros.cli.analyze')
    assert violations('from .. import samples', 'reb_ros.kernels.hertz')
    assert violations('import scipy', 'reb_ros.kernels.rhs')
    # Up the layers, past the simulator, and sideways in the top layer.
    assert violations('from ..cli.simulate import parse_damage', 'reb_ros.node.params')
    assert violations('from ..kernels import layout', 'reb_ros.io.messages')
    assert violations('from ..io import BagWriter', 'reb_ros.sim.loop')
    assert violations('from ..sim import simulator', 'reb_ros.model.build')
    assert violations('from ..sweep import run_case', 'reb_ros.spec.load')
    assert violations('from ..node import qos', 'reb_ros.topic_tools.echo')
    assert violations('from ..topic_tools import echo', 'reb_ros.node.bearing_node')
    assert violations('from .. import sweep', 'reb_ros.node.bearing_node')
    # What the layers allow.
    assert not violations('from ..node.bearing_node import main', 'reb_ros.cli.node')
    assert not violations('from .sweep import read_index', 'reb_ros.dataset')
    assert not violations('from ..kernels import layout as L', 'reb_ros.model.build')
    assert not violations('from ..samples import SampleBlock', 'reb_ros.io.encoder')
    assert not violations('from .. import defaults as D', 'reb_ros.cli.simulate')
    assert not violations('from .layout import NB', 'reb_ros.kernels.rhs')
