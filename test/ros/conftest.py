"""
Fixtures of the ROS tests: a private DDS domain on loopback, real processes, a test listener.

Every process these tests start (and this test process itself) runs with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (all DDS traffic on 127.0.0.1 and shared
memory), a ``ROS_LOG_DIR`` inside the checkout or a temporary folder, and a
``ROS_DOMAIN_ID`` drawn per test run from ``REB_ROS_TEST_DOMAINS`` (default 140-169),
different for each pytest-xdist worker of a run. A Fast DDS profile that only shortens the
discovery announcements makes late joiners match in well under a second; tests still wait
for matches by polling (publisher/subscription counts, first message), never by sleeping.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
import hashlib
import os
from pathlib import Path
import secrets
import signal
import subprocess
import sys
import threading
import time
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[2]

#: Fast DDS profile: the default participant announces itself ten times 50 ms apart and then
#: every 0.25 s (instead of 5 announcements 100 ms apart, then every 3 s), so a participant
#: that starts after another is discovered within ~0.3 s. Transports are untouched, so
#: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST still keeps all traffic on 127.0.0.1.
FAST_DISCOVERY_XML = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <participant profile_name="reb_ros_tests_fast_discovery" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
"""


def _domain_range() -> tuple[int, int]:
    text = os.environ.get('REB_ROS_TEST_DOMAINS', '140-169')
    lo, _, hi = text.partition('-')
    lo_i, hi_i = int(lo), int(hi or lo)
    if not 0 <= lo_i <= hi_i <= 232:
        raise pytest.UsageError(f'REB_ROS_TEST_DOMAINS={text!r} is not a range within 0-232')
    return lo_i, hi_i


def domain_id() -> int:
    """
    Return this worker's ROS domain id: random per test run, distinct per xdist worker.

    All workers of one run share ``PYTEST_XDIST_TESTRUNUID``: it picks a random block of
    ``n_workers`` consecutive ids in the range, and each worker takes its own id in it.

    Returns
    -------
    int
        The domain id.

    """
    lo, hi = _domain_range()
    span = hi - lo + 1
    worker = os.environ.get('PYTEST_XDIST_WORKER', 'gw0')
    index = int(worker[2:]) if worker[2:].isdigit() else 0
    workers = max(1, int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1')))
    run_id = os.environ.get('PYTEST_XDIST_TESTRUNUID') or secrets.token_hex(8)
    blocks = max(1, span // workers)
    block = int(hashlib.sha256(run_id.encode()).hexdigest(), 16) % blocks
    return lo + (block * workers + index) % span


def wait_until(predicate: Callable[[], Any], timeout: float, what: str,
               interval: float = 0.01) -> Any:
    """
    Poll ``predicate`` until it returns something truthy; fail the test after ``timeout``.

    Parameters
    ----------
    predicate : callable
        Called without arguments.
    timeout : float
        Seconds.
    what : str
        What is awaited, for the failure message.
    interval : float
        Poll period (s).

    Returns
    -------
    object
        The predicate's first truthy value.

    """
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() >= deadline:
            pytest.fail(f'timed out after {timeout:g} s waiting for {what}')
        time.sleep(interval)


@pytest.fixture(scope='session')
def wait_for() -> Callable[..., Any]:
    """Return :func:`wait_until` (``wait_for(predicate, timeout, what)``)."""
    return wait_until


@pytest.fixture(scope='session')
def ros_env(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, str]]:
    """
    Set up the ROS environment of this test process and return the one for child processes.

    Yields
    ------
    dict
        Environment for :func:`subprocess.Popen`: this process's, with the ROS settings, the
        checkout first on ``PYTHONPATH`` unless the installed package is under test, and
        unbuffered output.

    """
    pytest.importorskip('rclpy')
    root = tmp_path_factory.mktemp('ros')
    profile = root / 'fast_discovery.xml'
    profile.write_text(FAST_DISCOVERY_XML, encoding='utf-8')
    log_dir = os.environ.get('ROS_LOG_DIR') or str(root / 'roslog')
    settings = {
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
        'ROS_DOMAIN_ID': str(domain_id()),
        'ROS_LOG_DIR': log_dir,
        'FASTRTPS_DEFAULT_PROFILES_FILE': str(profile),
    }
    saved = {key: os.environ.get(key) for key in settings}
    os.environ.update(settings)
    env = dict(os.environ)
    env['PYTHONUNBUFFERED'] = '1'
    env.pop('ROS_LOCALHOST_ONLY', None)
    if not os.environ.get('REB_ROS_TEST_INSTALLED'):
        # The children import the same reb_ros as this process: the checkout.
        env['PYTHONPATH'] = os.pathsep.join(
            p for p in (str(REPO), env.get('PYTHONPATH', '')) if p)
    try:
        yield env
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
        fastdds = Path(sys.executable).with_name('fastdds')
        if fastdds.exists():
            # Removes only segments no live process holds (left by SIGKILLed children).
            subprocess.run([str(fastdds), 'shm', 'clean'], env=env, capture_output=True,
                           timeout=30, check=False)


@pytest.fixture(autouse=True)
def _ros_marker(request: pytest.FixtureRequest) -> None:
    """Fail early if a test under test/ros forgets its ``ros`` mark."""
    assert request.node.get_closest_marker('ros') is not None, 'mark ROS tests with ros'


def _default_sigint() -> None:
    """
    Let SIGINT reach the child's Python (run in the child before exec).

    A test run started in the background of a non-interactive shell ignores SIGINT, and an
    ignored signal stays ignored across exec: the SIGINT tests would then see no shutdown.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


class RebProcess:
    """
    A ``reb`` command run as a child process; stdout and stderr go to two files.

    Parameters
    ----------
    args : sequence of str
        Arguments after ``python -m reb_ros.cli``.
    env : dict
        Environment.
    log : Path
        Output file stem: ``<log>.out`` and ``<log>.err``.

    """

    def __init__(self, args: Sequence[str], env: dict[str, str], log: Path) -> None:
        self.args = list(args)
        self.out_path = log.with_suffix('.out')
        self.err_path = log.with_suffix('.err')
        self._files = [open(self.out_path, 'wb'), open(self.err_path, 'wb')]
        self.popen = subprocess.Popen([sys.executable, '-m', 'reb_ros.cli', *self.args],
                                      env=env, stdout=self._files[0], stderr=self._files[1],
                                      stdin=subprocess.DEVNULL, cwd=str(REPO),
                                      preexec_fn=_default_sigint)
        self.pid = self.popen.pid

    def _read(self, path: Path) -> str:
        return path.read_text(encoding='utf-8', errors='replace')

    def stdout(self) -> str:
        """Return what the process printed on stdout so far."""
        return self._read(self.out_path)

    def stderr(self) -> str:
        """Return what the process printed on stderr so far."""
        return self._read(self.err_path)

    def output(self) -> str:
        """Return stdout and stderr so far (for failure messages)."""
        return (f'$ reb {" ".join(self.args)}\n--- stdout\n{self.stdout()[-4000:]}'
                f'\n--- stderr\n{self.stderr()[-4000:]}')

    def alive(self) -> bool:
        """Return whether the process is still running."""
        return self.popen.poll() is None

    def signal(self, sig: int) -> None:
        """Send a signal if the process is still running."""
        if self.alive():
            self.popen.send_signal(sig)

    def _close(self) -> None:
        for f in self._files:
            f.close()

    def wait(self, timeout: float) -> int:
        """Wait for the exit status; fail the test with the output after ``timeout``."""
        try:
            status = self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            pytest.fail(f'still running after {timeout:g} s:\n{self.output()}')
        self._close()
        return status

    def stop(self, timeout: float = 5.0) -> int | None:
        """SIGINT, then SIGKILL after ``timeout``; return the exit status."""
        if self.alive():
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait(timeout)
        self._close()
        return self.popen.returncode


@pytest.fixture
def spawn(ros_env: dict[str, str], tmp_path: Path) -> Iterator[Callable[..., RebProcess]]:
    """
    Start ``reb`` commands as child processes; stop every one still running at teardown.

    Yields
    ------
    callable
        ``spawn(*args, env=None) -> RebProcess``; ``env`` adds or overrides variables.

    """
    started: list[RebProcess] = []

    def start(*args: str, env: dict[str, str] | None = None) -> RebProcess:
        log = tmp_path / f'proc{len(started)}_{"_".join(args[:2])}'
        proc = RebProcess(args, {**ros_env, **(env or {})}, log)
        started.append(proc)
        return proc

    yield start
    for proc in started:
        proc.stop()


@pytest.fixture
def reb(ros_env: dict[str, str]) -> Callable[..., subprocess.CompletedProcess]:
    """
    Run a ``reb`` command to completion and return its result (stdout and stderr as text).

    Returns
    -------
    callable
        ``reb(*args, timeout=60) -> subprocess.CompletedProcess``.

    """
    def run(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, '-m', 'reb_ros.cli', *args], env=ros_env,
                              capture_output=True, text=True, timeout=timeout, check=False,
                              stdin=subprocess.DEVNULL, cwd=str(REPO))

    return run


class Inbox:
    """Messages of one subscription with their receipt times (``time.monotonic_ns``)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.messages: list[Any] = []
        self.receipt_ns: list[int] = []

    def __call__(self, msg: Any) -> None:
        now = time.monotonic_ns()
        with self.lock:
            self.messages.append(msg)
            self.receipt_ns.append(now)

    def __len__(self) -> int:
        return len(self.messages)

    def snapshot(self) -> tuple[list[Any], list[int]]:
        """Return copies of the messages and receipt times so far."""
        with self.lock:
            return list(self.messages), list(self.receipt_ns)

    def clear(self) -> None:
        """Forget what arrived so far."""
        with self.lock:
            self.messages.clear()
            self.receipt_ns.clear()

    def wait(self, n: int = 1, timeout: float = 10.0) -> list[Any]:
        """Wait until ``n`` messages have arrived; return them."""
        wait_until(lambda: len(self.messages) >= n, timeout, f'{n} message(s)')
        return self.snapshot()[0]


class Listener:
    """
    An rclpy node in this test process, spun by an EventsExecutor in a background thread.

    Creating an entity while the events executor spins in another thread hangs, so the
    thread is paused (``spin_once`` in a loop, at most 50 ms to stop) while a subscription
    or publisher is created; the same executor then serves the new entity.
    """

    def __init__(self) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node(f'reb_test_listener_{os.getpid()}', context=self.context,
                         enable_rosout=False, start_parameter_services=False)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._running = threading.Event()
        self._thread: threading.Thread | None = None
        self._resume()

    def _spin(self) -> None:
        from rclpy.executors import ExternalShutdownException

        try:
            while self._running.is_set() and self.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except ExternalShutdownException:
            pass

    def _resume(self) -> None:
        self._running.set()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _pause(self) -> None:
        self._running.clear()
        if self._thread is not None:
            self._thread.join(5.0)
            self._thread = None

    def subscribe(self, topic: str, msg_type: type, qos: Any = None, *,
                  raw: bool = False) -> Inbox:
        """
        Subscribe and return the :class:`Inbox` the messages go to.

        Parameters
        ----------
        topic : str
            Topic name.
        msg_type : type
            Message class.
        qos : QoSProfile, optional
            Default: best effort, keep last 10240 (matches any publisher; holds 1 s of 10 kHz
            messages, so that this process's executor may run late for a while without loss).
        raw : bool
            Receive serialised bytes.

        Returns
        -------
        Inbox
            The collector.

        """
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        if qos is None:
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10240,
                             reliability=ReliabilityPolicy.BEST_EFFORT)
        inbox = Inbox()
        self._pause()
        try:
            self.node.create_subscription(msg_type, topic, inbox, qos, raw=raw)
        finally:
            self._resume()
        return inbox

    def publisher(self, topic: str, msg_type: type, qos: Any = 10) -> Any:
        """Create a publisher (reliable, depth 10 by default)."""
        self._pause()
        try:
            return self.node.create_publisher(msg_type, topic, qos)
        finally:
            self._resume()

    def wait_for_publishers(self, topic: str, n: int = 1, timeout: float = 15.0) -> None:
        """Wait until ``topic`` has ``n`` publishers in the graph."""
        wait_until(lambda: self.node.count_publishers(topic) >= n, timeout,
                   f'{n} publisher(s) of {topic}')

    def wait_for_subscribers(self, publisher: Any, n: int = 1, timeout: float = 15.0) -> None:
        """Wait until ``publisher`` has matched ``n`` subscriptions."""
        wait_until(lambda: publisher.get_subscription_count() >= n, timeout,
                   f'{n} subscription(s) of {publisher.topic_name}')

    def close(self) -> None:
        """Stop spinning, destroy the node and shut the context down."""
        import rclpy

        self._pause()
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def listener(ros_env: dict[str, str]) -> Iterator[Listener]:
    """Yield a :class:`Listener` in this test's domain; close it afterwards."""
    node = Listener()
    try:
        yield node
    finally:
        node.close()

