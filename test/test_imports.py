"""Keep the import layering: ROS only in node/, bags only in io/, kernels on math/numpy/numba."""

import ast
import pathlib

import reb_ros

# typing: the NamedTuples of kernels/state.py that group the kernels' arguments.
KERNEL_IMPORTS = {'math', 'numpy', 'numba', 'typing', '__future__'}


JIT_SETUP_IMPORTS = {'hashlib', 'os', 'pathlib'}


def _within(name, package):
    return name == package or name.startswith(package + '.')


def violations(source, module, is_package=False):
    """Return one line per forbidden import in ``source``, the code of module ``module``."""
    package = module.split('.') if is_package else module.split('.')[:-1]
    bad = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            names = ['.'.join(base + ([node.module] if node.module else []))]
        else:
            continue
        for name in names:
            top = name.split('.')[0]
            if (top == 'rclpy' or top.endswith('_msgs')) and not _within(module, 'reb_ros.node'):
                bad.append(f'{module}: {name} (ROS outside reb_ros/node/)')
            if top in ('rosbags', 'mcap', 'mcap_ros2') and not _within(module, 'reb_ros.io'):
                bad.append(f'{module}: {name} (bag library outside reb_ros/io/)')
            # _jit.py configures numba (its cache directory is keyed on a hash of the kernel
            # sources, so it reads files); the kernels themselves stay on math/numpy/numba.
            setup_only = module == 'reb_ros.kernels._jit' and top in JIT_SETUP_IMPORTS
            if (_within(module, 'reb_ros.kernels') and top not in KERNEL_IMPORTS
                    and not setup_only and not _within(name, 'reb_ros.kernels')):
                bad.append(f'{module}: {name} (kernels/ imports only math, numpy, numba)')
    return bad


def test_layering_of_every_module():
    root = pathlib.Path(reb_ros.__file__).parent
    bad = []
    for path in sorted(root.rglob('*.py')):
        parts = ('reb_ros',) + path.relative_to(root).with_suffix('').parts
        is_package = parts[-1] == '__init__'
        module = '.'.join(parts[:-1] if is_package else parts)
        bad += violations(path.read_text(encoding='utf-8'), module, is_package)
    assert not bad, '\n'.join(bad)


def test_checker_flags_forbidden_imports():
    assert violations('import rclpy', 'reb_ros.sim.simulator')
    assert violations('from sensor_msgs.msg import Imu', 'reb_ros.analysis.spectra')
    assert violations('def f():\n    import mcap_ros2.reader', 'reb_ros.cli.analyze')
    assert violations('from .. import samples', 'reb_ros.kernels.hertz')
    assert violations('from ..model import layout', 'reb_ros.kernels', is_package=True)
    assert violations('import scipy', 'reb_ros.kernels.hertz')
    assert not violations('import rclpy\nfrom std_msgs.msg import Header', 'reb_ros.node.pub')
    assert not violations('from rosbags.rosbag2 import Writer', 'reb_ros.io', is_package=True)
    assert not violations('import math\nimport numba as nb\nfrom . import _jit\n'
                          'from .hertz import f\nfrom reb_ros.kernels import rhs',
                          'reb_ros.kernels.steppers')
    assert not violations('from . import hertz', 'reb_ros.kernels', is_package=True)
    assert not violations('import hashlib', 'reb_ros.kernels._jit')
    assert violations('import hashlib', 'reb_ros.kernels.rhs')
