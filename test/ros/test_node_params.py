"""
The bearing node's parameters in this process: declaration, start-up checks, run-time validation.

No second process: the node is built in a private rclpy context and its callbacks are called
directly (commands as serialised bytes, as its raw subscriptions receive them).
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import math
from pathlib import Path
import time

import pytest
import yaml

pytestmark = pytest.mark.ros

rclpy = pytest.importorskip('rclpy')

from geometry_msgs.msg import WrenchStamped  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from reb_ros.cli import build_parser  # noqa: E402
from reb_ros.cli.node import ros_arguments  # noqa: E402
from reb_ros.node import diagnostics as diag  # noqa: E402
from reb_ros.node import params as P  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
PARAMS_FILE = REPO / 'config' / 'bearing.params.yaml'


class FakeRunner:
    """Stands in for the RealtimeRunner after start-up: records the commands it is given."""

    def __init__(self, real) -> None:
        self.real = real
        self.commands = []

    def command_speed(self, omega, max_accel):
        self.commands.append(('speed', omega, max_accel))

    def command_load(self, force, moment, max_rate):
        self.commands.append(('load', tuple(force), tuple(moment), max_rate))

    def command_defects(self, defects):
        self.commands.append(('defects', tuple(defects)))

    def stats(self):
        return self.real.stats()

    def take_due(self):
        return []

    def stop(self, timeout=2.0):
        pass


def make_node(*ros_args: str):
    """Build a BearingNode in its own context from ``--ros-args`` arguments."""
    from rclpy.signals import SignalHandlerOptions

    from reb_ros.node.bearing_node import BearingNode

    context = rclpy.Context()
    rclpy.init(args=['test', '--ros-args', *ros_args], context=context,
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = BearingNode(context=context)
    except BaseException:
        rclpy.try_shutdown(context=context)
        raise
    return node, context


def close_node(node, context) -> None:
    node.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)


@pytest.fixture(scope='module')
def node(ros_env):
    """Yield a node at the reduced fidelity whose runner is replaced by a FakeRunner."""
    n, context = make_node('-p', 'fidelity:=reduced')
    real = n.runner
    real.stop()
    n.runner = FakeRunner(real)
    try:
        yield n
    finally:
        n.runner = real
        close_node(n, context)


@pytest.fixture
def fresh(node):
    """Return the module's node with its command list emptied."""
    node.runner.commands.clear()
    return node


# ------------------------------------------------------------------ the table and the file

def test_params_file_documents_every_parameter_with_its_default():
    text = PARAMS_FILE.read_text(encoding='utf-8')
    values = yaml.safe_load(text)['/**']['ros__parameters']
    assert list(values) == [p.name for p in P.PARAMETERS]
    for spec in P.PARAMETERS:
        value = values[spec.name]
        assert type(value) is type(spec.default), spec.name
        if isinstance(value, float):
            assert value == pytest.approx(spec.default, rel=1e-12), spec.name
        else:
            assert value == spec.default, spec.name
    lines = text.splitlines()
    for i, line in enumerate(lines):
        key = line.strip().split(':')[0]
        if key in P.BY_NAME and line.startswith('    ' + key + ':'):
            assert lines[i - 1].strip().startswith('#'), f'{key} has no comment above it'


def test_descriptors_carry_ranges_and_read_only():
    d = P.BY_NAME['sample_rate_hz'].descriptor()
    assert d.read_only and d.integer_range[0].from_value == 100
    d = P.BY_NAME['shaft_speed'].descriptor()
    assert not d.read_only and d.floating_point_range[0].to_value == pytest.approx(1e4)
    assert 'full' in P.BY_NAME['fidelity'].descriptor().additional_constraints
    for name in ('bearing', 'fidelity', 'record', 'record_dir', 'clock_mode'):
        assert P.BY_NAME[name].read_only, name
    for name in ('shaft_speed', 'radial_load', 'max_shaft_speed', 'publish_period_s', 'damage'):
        assert not P.BY_NAME[name].read_only, name


@pytest.mark.parametrize('name, value, words', [
    ('shaft_speed', math.nan, ['shaft_speed', 'nan', 'finite']),
    ('shaft_speed', math.inf, ['shaft_speed', 'inf']),
    ('shaft_speed', 2000.0, ['shaft_speed', '2000', 'max_shaft_speed']),
    ('shaft_speed', -1.0, ['shaft_speed', '-1', 'outside']),
    ('fidelity', 'fast', ['fidelity', "'fast'", 'full']),
    ('radial_load', 60000.0, ['radial_load', '60000', 'max_load']),
    ('max_shaft_speed', 10.0, ['max_shaft_speed', 'below', 'shaft_speed']),
    ('damage', ['outer:width=0.1'], ['damage', 'depth']),
    ('damage', ['rim:width=0.1,depth=1e-4'], ['damage', 'rim']),
    ('publish_period_s', 0.5, ['publish_period_s', '0.5', 'outside']),
])
def test_check_names_parameter_value_and_reason(name, value, words):
    values = {p.name: p.default for p in P.PARAMETERS}
    reason = P.check(name, value, values)
    assert reason is not None
    for word in words:
        assert word in reason, (word, reason)


def test_check_accepts_defaults_and_settings_parse_damage():
    values = {p.name: p.default for p in P.PARAMETERS}
    assert P.check_all(values) == []
    s = P.Settings.from_values({'damage': ['', ' outer:width=0.0847,depth=0.13e-3 ']})
    assert s.damage == ('outer:width=0.0847,depth=0.13e-3',)
    assert P.Settings.from_values({'damage': None}).damage == ()
    with pytest.raises(P.ParameterError, match='sample_rate_hz=50'):
        P.Settings.from_values({'sample_rate_hz': 50})


def test_bag_directory_parent_or_exact():
    now = datetime.datetime(2024, 5, 6, 7, 8, 9)
    assert P.bag_directory('bags/', 'bearing', now) == Path('bags/bearing_20240506_070809')
    assert P.bag_directory('/tmp/x/run1', 'bearing', now) == Path('/tmp/x/run1')


def test_two_rigs_get_their_own_bag_directories(tmp_path):
    now = datetime.datetime(2024, 5, 6, 7, 8, 9)
    parent = f'{tmp_path}/'
    one = P.bag_directory(parent, '/rig1/bearing', now)
    two = P.bag_directory(parent, '/rig2/bearing', now)
    assert one.name == 'rig1_bearing_20240506_070809' and two != one
    one.mkdir()                           # a node of the same name, started the same second
    assert P.bag_directory(parent, '/rig1/bearing', now).name == one.name + '_2'


# ------------------------------------------------------------------ start-up

def test_params_file_and_overrides_at_start(ros_env):
    n, context = make_node('--params-file', str(PARAMS_FILE), '-p', 'fidelity:=reduced',
                           '-p', 'radial_load:=2000.0', '-r', '__node:=brg',
                           '-r', '__ns:=/line1')
    try:
        assert n.get_fully_qualified_name() == '/line1/brg'
        assert n.get_parameter('radial_load').value == 2000.0
        assert n.get_parameter('bearing').value == 'er16k'
        assert n.settings.damage == ()
        assert n.fidelity == 'reduced'
        assert n.describe_parameter('bearing').read_only
        assert n._command_topics['cmd/shaft_speed'] == '/line1/cmd/shaft_speed'
        assert n._pubs['vibration'].topic_name == '/line1/vibration'
    finally:
        close_node(n, context)


@pytest.mark.parametrize('override, words', [
    ('sample_rate_hz:=10240.0', ['sample_rate_hz', 'whole number', 'sample_rate_hz:=10240']),
    ('shaft_speed:=20', ['shaft_speed', 'decimal point', 'shaft_speed:=20.94']),
    ('damage:=outer:width=0.1,depth=1e-4', ['damage', 'list of strings', '"damage:=[']),
    ('fidelity:=turbo', ['fidelity', 'turbo']),
    ('damage:=["outer:width=0.1,depth=-1e-4"]', ['damage', 'depth']),
    ('damage:=["ball12:width=0.1,depth=1e-4"]', ['damage', 'ball12']),
    ('max_shaft_speed:=5.0', ['max_shaft_speed', 'shaft_speed']),
    ('bearing:=/nonexistent/spec.yaml', ['nonexistent']),
])
def test_bad_start_values_raise_a_reb_error_naming_them(ros_env, override, words):
    from reb_ros.errors import RebError

    with pytest.raises(RebError) as info:
        n, context = make_node('-p', 'fidelity:=reduced', '-p', override)
        close_node(n, context)
    for word in words:
        assert word in str(info.value), (word, str(info.value))


# ------------------------------------------------------------------ run time

def test_read_only_parameters_cannot_change(fresh):
    for param in (Parameter('bearing', value='skf6205'),
                  Parameter('sample_rate_hz', value=20480),
                  Parameter('record', value=True)):
        result = fresh.set_parameters([param])[0]
        assert not result.successful
        assert param.name in result.reason
    assert fresh.runner.commands == []


def test_runtime_values_validated_with_a_reason(fresh):
    rejected_before = fresh._rejected
    cases = [
        (Parameter('shaft_speed', value=5000.0), 'max_shaft_speed'),
        (Parameter('shaft_speed', value=math.nan), 'nan'),
        (Parameter('radial_load', value=1.0e5), 'max_load'),
        (Parameter('shaft_speed', value=10), 'type'),
        (Parameter('publish_period_s', value=2.0), 'range'),
    ]
    for param, word in cases:
        result = fresh.set_parameters([param])[0]
        assert not result.successful, param.name
        assert word in result.reason, result.reason
        assert param.name in result.reason or word in ('type', 'range'), result.reason
    assert fresh.runner.commands == []
    assert fresh._rejected > rejected_before
    assert fresh.get_parameter('shaft_speed').value == pytest.approx(200 * math.pi / 30)


def test_runtime_changes_become_commands(fresh):
    assert fresh.set_parameters([Parameter('max_shaft_acceleration', value=20.0)])[0].successful
    assert fresh.set_parameters([Parameter('shaft_speed', value=30.0)])[0].successful
    assert fresh.runner.commands[-1] == ('speed', 30.0, 20.0)
    assert fresh.set_parameters([Parameter('radial_load', value=2500.0)])[0].successful
    assert fresh.runner.commands[-1] == ('load', (0.0, -2500.0, 0.0), (0.0, 0.0, 0.0),
                                         fresh.get_parameter('max_load_rate').value)
    # Both in one atomic change: the check sees the new limit.
    result = fresh.set_parameters_atomically([Parameter('max_shaft_speed', value=2000.0),
                                              Parameter('shaft_speed', value=1500.0)])
    assert result.successful
    assert fresh.runner.commands[-1][:2] == ('speed', 1500.0)
    assert fresh.set_parameters([Parameter('publish_period_s', value=0.02)])[0].successful
    assert fresh._publish_timer.timer_period_ns == 20_000_000
    fresh.set_parameters([Parameter('shaft_speed', value=200 * math.pi / 30),
                          Parameter('publish_period_s', value=0.01),
                          Parameter('max_shaft_speed', value=1000.0),
                          Parameter('radial_load', value=1600.0)])


def _speed(value: float) -> bytes:
    return serialize_message(Float64(data=value))


def _wrench(fx: float, fy: float, fz: float, frame: str = 'bearing', tz: float = 0.0) -> bytes:
    msg = WrenchStamped()
    msg.header.frame_id = frame
    msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = fx, fy, fz
    msg.wrench.torque.z = tz
    return serialize_message(msg)


def test_bad_commands_rejected_and_counted(fresh):
    accepted, rejected = fresh._accepted, fresh._rejected
    for data in (_speed(math.nan), _speed(math.inf), _speed(-3.0), _speed(1.0e6)):
        fresh._on_speed(data)
    for data in (_wrench(0.0, math.nan, 0.0), _wrench(0.0, -1.0e6, 0.0),
                 _wrench(0.0, -100.0, 0.0, frame='map'), _wrench(0.0, -100.0, 0.0, tz=1e4)):
        fresh._on_load(data)
    fresh._on_speed(b'\x00\x01\x00\x00\x01')      # truncated CDR
    assert fresh.runner.commands == []
    assert fresh._rejected - rejected == 9
    assert fresh._accepted == accepted
    health = fresh.health()
    assert health.rejected_recently >= 9
    level, message = diag.assess(health)
    assert level == diag.WARN and 'rejected' in message
    fresh._on_diagnostics()                          # publishes and resets the period count
    assert fresh.health().rejected_recently == 0


def test_good_commands_reach_the_runner(fresh):
    fresh._on_speed(_speed(41.0))
    fresh._on_load(_wrench(0.0, -3000.0, 100.0, frame=''))
    assert fresh.runner.commands == [
        ('speed', 41.0, fresh.get_parameter('max_shaft_acceleration').value),
        ('load', (0.0, -3000.0, 100.0), (0.0, 0.0, 0.0),
         fresh.get_parameter('max_load_rate').value),
    ]


# ------------------------------------------------------------------ diagnostics levels

def test_diagnostic_levels():
    assert diag.assess(diag.Health())[0] == diag.OK
    assert diag.assess(diag.Health(behind=True, rtf=0.3, fidelity='full'))[0] == diag.WARN
    assert diag.assess(diag.Health(behind=True, clock_mode='sim'))[0] == diag.OK
    assert diag.assess(diag.Health(record_error='disk full'))[0] == diag.WARN
    level, message = diag.assess(diag.Health(error='ball 3 penetrates', record_error='x'))
    assert level == diag.ERROR and 'ball 3' in message
    status = diag.to_status(diag.Health(rtf=1.25, recording=True, record_path='b'),
                            'bearing: simulator', 'ER16K')
    keys = {kv.key: kv.value for kv in status.values}
    assert status.name == 'bearing: simulator' and status.hardware_id == 'ER16K'
    assert keys['real-time factor'] == '1.250' and keys['recording'] == 'recording'
    for key in ('buffer lead (s)', 'late samples', 'accepted commands', 'rejected commands',
                'fidelity', 'sim time (s)', 'record path', 'record messages', 'record failure'):
        assert key in keys


# ------------------------------------------------------------------ reb node flags

def test_reb_node_flags_become_parameters():
    parser = build_parser()
    args = parser.parse_args(['node', '--damage', 'outer:width=0.0847,depth=0.13e-3',
                              '--damage', 'ball2:width=0.2,depth=1e-5', '--speed-rpm', '300',
                              '--radial-load', '1600', '--record', 'bags/x y', '--duration',
                              '2', '--status', '--fidelity', 'reduced', '--ros-args', '-r',
                              '__ns:=/line1'])
    out = ros_arguments(args)
    assert out[0] == '--ros-args' and out[-2:] == ['-r', '__ns:=/line1']
    params = dict(a.split(':=', 1) for a in out[1:-2] if a != '-p')
    assert yaml.safe_load(params['damage']) == ['outer:width=0.0847,depth=0.13e-3',
                                               'ball2:width=0.2,depth=1e-5']
    assert float(params['shaft_speed']) == pytest.approx(300 * math.pi / 30)
    assert '.' in params['radial_load']
    assert params['record'] == 'true' and yaml.safe_load(params['record_dir']) == 'bags/x y'
    assert params['duration_s'] == '2.0' and params['status_line'] == 'true'
    assert params['fidelity'] == 'reduced'


def test_reb_node_rejects_bad_numbers():
    from reb_ros.errors import ModelError

    for flags in (['--speed-rpm', 'nan'], ['--speed-rpm', '-5'], ['--duration', '0']):
        args = build_parser().parse_args(['node', *flags])
        with pytest.raises(ModelError, match=flags[0]):
            ros_arguments(args)
    # The value in the unit it was given in, not converted to rad/s under the rpm label.
    with pytest.raises(ModelError, match=r'--speed-rpm=-5\.0 must be a finite number >= 0'):
        ros_arguments(build_parser().parse_args(['node', '--speed-rpm', '-5']))
    assert isinstance(build_parser().parse_args(['node']), argparse.Namespace)


def _run_main(ros_env, *argv: str):
    """Run the node's main() with ``argv`` in a child; return the finished process."""
    import subprocess
    import sys
    code = ('import sys; from reb_ros.node.bearing_node import main; '
            "sys.exit(main(['reb_node', *sys.argv[1:]]))")
    return subprocess.run([sys.executable, '-c', code, *argv], env=ros_env,
                          capture_output=True, text=True, timeout=60)


def test_reb_node_help_and_arguments_that_are_not_ros_arguments(ros_env):
    proc = _run_main(ros_env, '--help')                 # printed help, nothing started
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith('usage: reb_node [--ros-args')
    for spec in P.PARAMETERS:
        assert f'  {spec.name} = ' in proc.stdout
    proc = _run_main(ros_env, '--duration', '2', '--ros-args', '-p', 'fidelity:=reduced')
    assert proc.returncode == 2
    assert 'unrecognized arguments: --duration 2' in proc.stderr


def test_use_sim_time_with_the_realtime_clock_is_refused(ros_env, fresh):
    proc = _run_main(ros_env, '--ros-args', '-p', 'use_sim_time:=true')
    assert proc.returncode == 1
    assert 'use_sim_time=true with clock_mode=realtime' in proc.stderr
    result = fresh.set_parameters([Parameter('use_sim_time', value=True)])[0]
    assert not result.successful and 'clock_mode:=sim' in result.reason


def test_the_shipped_params_file_applies_to_a_namespaced_node(ros_env, tmp_path):
    """The README's reb_node -r __ns:=/line1 --params-file config/bearing.params.yaml."""
    text = PARAMS_FILE.read_text(encoding='utf-8')
    assert 'radial_load: 1600.0' in text
    changed = tmp_path / 'params.yaml'
    changed.write_text(text.replace('radial_load: 1600.0', 'radial_load: 1234.0'))
    n, context = make_node('-r', '__ns:=/line1', '-r', '__node:=brg', '--params-file',
                           str(changed), '-p', 'fidelity:=reduced')
    try:
        assert n.get_fully_qualified_name() == '/line1/brg'
        assert n.get_parameter('radial_load').value == 1234.0
    finally:
        close_node(n, context)


def test_start_up_line_and_a_warning_for_an_unknown_override(ros_env):
    proc = _run_main(ros_env, '--ros-args', '-p', 'fidelity:=reduced', '-p',
                     'radial_laod:=800.0', '-p', 'shaft_speed:=31.4159', '-p',
                     'duration_s:=0.05')
    assert proc.returncode == 0, proc.stderr
    assert ('Parameter radial_laod (command line or parameters file) is not a parameter of '
            'this node: ignored; did you mean radial_load?') in proc.stderr
    assert '300 rpm (31.4159 rad/s), load 1600 N radial, 0 N axial' in proc.stderr
    assert 'set at start-up: duration_s, fidelity, shaft_speed; start-up ' in proc.stderr


def test_a_recording_that_cannot_start_stops_the_node_with_status_1(ros_env, tmp_path):
    taken = tmp_path / 'taken'
    taken.mkdir()
    (taken / 'other.txt').write_text('not a bag')
    for where in (str(taken), '/proc/no_such_dir/bag'):
        proc = _run_main(ros_env, '--ros-args', '-p', 'fidelity:=reduced', '-p', 'record:=true',
                         '-p', f'record_dir:={where}', '-p', 'duration_s:=0.5')
        assert proc.returncode == 1, proc.stderr
        assert 'Recording cannot start' in proc.stderr and where in proc.stderr
    assert [p.name for p in taken.iterdir()] == ['other.txt']      # nothing written there


def test_diagnostics_name_the_rig(ros_env):
    n, context = make_node('-r', '__ns:=/rig1', '-p', 'fidelity:=reduced')
    try:
        status = n.diagnostic_status()
        assert status.name == '/rig1/bearing: simulator'
        assert status.hardware_id == 'ER16K /rig1/bearing'
    finally:
        close_node(n, context)


def test_diagnostics_are_recorded(ros_env, tmp_path):
    from reb_ros.io import read_bag

    bag = tmp_path / 'bag'
    proc = _run_main(ros_env, '--ros-args', '-p', 'fidelity:=reduced', '-p', 'record:=true',
                     '-p', f'record_dir:={bag}', '-p', 'duration_s:=2.5')
    assert proc.returncode == 0, proc.stderr
    data = read_bag(bag)
    msgtype, count = data.topics['/diagnostics'][:2]
    assert msgtype == 'diagnostic_msgs/msg/DiagnosticArray' and count >= 2


def test_behind_real_time_names_the_cause_and_the_recent_late_samples():
    contention = diag.Health(behind=True, rtf=0.8, cpu_rtf=4.2, lead_s=-0.02, late_samples=41571,
                             late_recent=512, fidelity='reduced')
    level, message = diag.assess(contention)
    assert level == diag.WARN
    assert 'CPU contention' in message and '4.20x real time per CPU second' in message
    assert '512 late samples in the last 10 s' in message and '41571' not in message
    slow = diag.Health(behind=True, rtf=0.4, cpu_rtf=0.45, fidelity='full', late_recent=3)
    message = diag.assess(slow)[1]
    assert 'cannot keep real time on this machine' in message and 'contention' not in message
    keys = {kv.key: kv.value for kv in diag.to_status(contention, 'n', 'h').values}
    assert keys['late samples (last 10 s)'] == '512' and keys['late samples'] == '41571'
    assert 'the node used' not in message                  # no CPU figure yet: none given
    loaded = dataclasses.replace(contention, node_cpu=0.60)
    assert ('the node used 0.60 CPU s per simulated s (simulator 0.24, publishing and '
            'recording 0.36)') in diag.assess(loaded)[1]


# ------------------------------------------------------------------ fidelity auto

def _fake_auto(monkeypatch, speeds):
    """Make the node's fidelity auto see these speeds (per CPU s); return its arguments."""
    from reb_ros.sim import fidelity as F

    seen = {}
    real = F.choose_fidelity

    def measure(spec, config, fidelity, *, block, decided=None):
        return F.LevelRate(fidelity, 'x', sim_s=1.0, wall_s=1.0 / speeds[fidelity],
                           cpu_s=1.0 / speeds[fidelity])

    def choose(spec, config, **kwargs):
        seen.update(kwargs)
        # The node's own measurement of its publishing and recording CPU is kept in ``seen``;
        # the choice sees a fixed 0.2 CPU s per simulated s, so that a loaded machine (it
        # measured 0.745 once, beside another live test's node) cannot change the answer.
        return real(spec, config, **{**kwargs, 'cores': 2, 'overhead_cpu': 0.2},
                    measure=measure)

    monkeypatch.setattr(F, 'choose_fidelity', choose)
    return seen


def test_auto_takes_the_measured_level_and_reports_why(ros_env, monkeypatch, tmp_path):
    seen = _fake_auto(monkeypatch, {'full': 0.6, 'reduced': 4.0})
    n, context = make_node('-p', 'record:=true', '-p', f'record_dir:={tmp_path / "bag"}')
    try:
        assert n.fidelity == 'reduced' and n.sim.fidelity == 'reduced'
        # The publishing and recording CPU was measured and the runner's block passed on.
        assert 0.0 < seen['overhead_cpu'] < 1.0 and seen['block'] == n.runner.block
        keys = {kv.key: kv.value for kv in n.diagnostic_status().values}
        assert keys['fidelity'] == 'reduced'
        assert keys['fidelity reason'].startswith(
            'reduced chosen: it keeps real time; full rejected: it reaches 0.60x real time '
            'per CPU s, below the 1.50x needed (')
        assert 'node CPU per simulated s' in keys
    finally:
        close_node(n, context)


def test_a_set_fidelity_says_so_in_the_diagnostics(fresh):
    keys = {kv.key: kv.value for kv in fresh.diagnostic_status().values}
    assert keys['fidelity reason'] == 'fidelity=reduced set as a parameter'


def test_the_node_cpu_per_simulated_second_is_measured_between_reports(fresh):
    fresh._cpu_mark = None
    saved = fresh._sim_time
    try:
        fresh._measure_node_cpu()
        fresh._sim_time += 1.0
        sum(i * i for i in range(200_000))                 # some CPU in this process
        fresh._measure_node_cpu()
        assert 0.0 < fresh._node_cpu < 5.0
        assert fresh.health().node_cpu == fresh._node_cpu
    finally:
        fresh._sim_time = saved


def test_auto_keeps_full_on_a_full_only_bearing_and_says_it_is_behind(ros_env, monkeypatch):
    _fake_auto(monkeypatch, {'full': 0.4})
    n, context = make_node('-p', 'bearing:=qj205')          # four-point: full only
    try:
        assert n.fidelity == 'full' and n.fidelity_choice.behind
        keys = {kv.key: kv.value for kv in n.diagnostic_status().values}
        assert keys['fidelity reason'].startswith(
            'full kept, behind real time: it is the only model of this bearing (')
    finally:
        close_node(n, context)



def test_clipping_and_joint_states_reach_the_diagnostics_and_the_bag(ros_env, tmp_path):
    """A sensor range below the signal: clipped samples counted, WARN; joint_states recorded."""
    from dataclasses import replace

    import numpy as np
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    from reb_ros.io import read_bag
    from reb_ros.spec import dump_spec, load_spec

    base = load_spec('er16k')
    tiny = replace(base, accelerometer=replace(base.accelerometer, range=1e-4,
                                               adc_full_scale=1e-4))
    spec_path = tmp_path / 'tiny_range.yaml'
    spec_path.write_text(dump_spec(tiny))
    bag = tmp_path / 'bag'
    proc = _run_main(ros_env, '--ros-args', '-p', f'bearing:={spec_path}', '-p',
                     'fidelity:=reduced', '-p', 'record:=true', '-p', f'record_dir:={bag}',
                     '-p', 'duration_s:=2.5')
    assert proc.returncode == 0, proc.stderr
    data = read_bag(bag)
    assert data.joint_t.size > 100
    slope = np.polyfit(data.joint_t, data.shaft_angle, 1)[0]
    assert slope == pytest.approx(np.mean(data.shaft_speed), rel=1e-3)
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.topic == '/diagnostics']
        statuses = [reader.deserialize(raw, c.msgtype).status[0]
                    for c, _, raw in reader.messages(connections=conns)]
    last = {kv.key: kv.value for kv in statuses[-1].values}
    assert int(last['clipped samples (sensor range)']) > 0
    assert 'mounted resonance' in last['accelerometer']
    assert any(s.level == diag.WARN and 'clipped' in s.message for s in statuses)


def test_accelerometer_parameters_override_the_spec_chain(ros_env):
    n, context = make_node('-p', 'fidelity:=reduced', '-p', 'accelerometer_range:=100.0',
                           '-p', 'accelerometer_seed:=7',
                           '-p', 'accelerometer_noise_density:=1e-4')
    try:
        chain = n.sim.chain.spec
        assert (chain.range, chain.seed, chain.noise_density) == (100.0, 7, 1e-4)
        assert chain.resonance_frequency == 25e3            # the spec's, not overridden
        keys = {kv.key: kv.value for kv in n.diagnostic_status().values}
        assert 'range +-100 m/s^2' in keys['accelerometer'] and 'seed 7' in keys['accelerometer']
    finally:
        close_node(n, context)
    n, context = make_node('-p', 'fidelity:=reduced', '-p', 'accelerometer_ideal:=true')
    try:
        assert n.sim.accelerometer.startswith('ideal')
    finally:
        close_node(n, context)


def test_damage_at_run_time_commands_the_defects_and_updates_fault_state(fresh, ros_env):
    """Set, change and clear damage while running; a bad set keeps the defects in use."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    from reb_ros.model.defect import Defect

    spall = 'outer:width=0.0847,depth=0.13e-3'
    assert fresh.set_parameters([Parameter('damage', value=[spall])])[0].successful
    assert fresh.runner.commands[-1] == ('defects', (Defect.parse(spall),))
    bad = fresh.set_parameters([Parameter('damage', value=['ball99:width=0.1,depth=1e-5'])])[0]
    assert not bad.successful and 'ball99' in bad.reason
    assert fresh.runner.commands[-1] == ('defects', (Defect.parse(spall),))
    assert fresh.get_parameter('damage').value == [spall]
    # A late subscriber gets the latched ground truth.
    got = []
    sub = fresh.create_subscription(
        DiagnosticArray, 'fault_state', got.append,
        QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL))
    executor = SingleThreadedExecutor(context=fresh.context)
    executor.add_node(fresh)
    try:
        deadline = time.monotonic() + 10.0
        while not got and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.remove_node(fresh)
        fresh.destroy_subscription(sub)
    assert got, 'no fault_state'
    status = got[-1].status
    assert len(status) == 1 and status[0].message == spall
    values = {kv.key: kv.value for kv in status[0].values}
    assert values['site'] == 'outer' and float(values['width_rad']) == 0.0847
    assert float(values['depth_m']) == 0.13e-3 and values['kind'] == 'spall'
    healthy = Parameter('damage', Parameter.Type.STRING_ARRAY, [])
    assert fresh.set_parameters([healthy])[0].successful
    assert fresh.runner.commands[-1] == ('defects', ())
