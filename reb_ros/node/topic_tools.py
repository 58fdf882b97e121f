"""
Small command-line topic tools for any ROS 2 graph: list, echo, hz and pub.

There is no ``ros2`` CLI in a PyPI-only ROS 2 installation (no ros2cli, no
rosidl_runtime_py), so this module provides the few pieces ``reb topic`` needs: message
classes imported from their type name, messages to and from plain dicts through
``get_fields_and_field_types()`` and ``SLOT_TYPES``, a subscriber QoS that matches the
publishers found in the graph, and an :class:`rclpy.experimental.EventsExecutor` for
high-rate topics (the default executor drops samples at 10 kHz).

Every tool runs its own context and node (``reb_topic_*``, no rosout, no parameter
services) and returns an exit status; errors are :class:`TopicError`.
"""

from __future__ import annotations

import array
from collections import deque
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
import importlib
import math
import os
import re
import struct
import sys
import time
from typing import Any, TextIO

import numpy as np
import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosidl_parser import definition as idl
import yaml

from reb_ros.errors import RebError

__all__ = [
    'TopicError', 'message_class', 'type_name', 'message_to_dict', 'set_message_fields',
    'parse_values', 'get_field', 'format_message', 'format_value', 'subscriber_qos',
    'header_stamp_ns', 'list_topics', 'echo', 'hz', 'pub', 'HzStats',
]

#: Poll period of the graph while waiting for discovery (s).
_POLL = 0.02
#: Queue depth of the tools' subscriptions: deep enough for a 10 kHz burst.
_DEPTH = 1000


class TopicError(RebError):
    """A topic tool cannot do what it was asked (bad type, value, field or timeout)."""


# ---------------------------------------------------------------- message types and values

def message_class(name: str) -> type:
    """
    Import the Python class of a message type.

    Parameters
    ----------
    name : str
        ``pkg/msg/Type``, ``pkg/Type`` or ``pkg.msg.Type``.

    Returns
    -------
    type
        The generated message class.

    Raises
    ------
    TopicError
        The name is malformed or the package or type is not installed.

    """
    parts = [p for p in re.split(r'[/.]', name.strip()) if p]
    if len(parts) == 2:
        parts.insert(1, 'msg')
    if len(parts) != 3 or parts[1] != 'msg':
        msg = f'Message type {name!r} is not of the form package/msg/Type.'
        raise TopicError(msg)
    package, _, cls = parts
    try:
        module = importlib.import_module(f'{package}.msg')
    except ImportError:
        msg = f'Message type {name!r}: the Python package {package!r} is not installed.'
        raise TopicError(msg) from None
    klass = getattr(module, cls, None)
    if klass is None or not hasattr(klass, 'get_fields_and_field_types'):
        msg = f'Message type {name!r}: {package}.msg has no message {cls!r}.'
        raise TopicError(msg)
    return klass


def type_name(klass: type) -> str:
    """
    Return the ``pkg/msg/Type`` name of a message class.

    Parameters
    ----------
    klass : type
        A generated message class.

    Returns
    -------
    str
        Its full type name.

    """
    package = klass.__module__.split('.')[0]
    return f'{package}/msg/{klass.__name__}'


def _namespaced_class(t: idl.NamespacedType) -> type:
    return message_class('/'.join([*t.namespaces, t.name]))


def _fields(klass_or_msg: Any) -> list[tuple[str, Any]]:
    """Return (field name, rosidl type) of a message class or instance, in order."""
    names = list(klass_or_msg.get_fields_and_field_types())
    return list(zip(names, klass_or_msg.SLOT_TYPES))


def message_to_dict(msg: Any) -> dict[str, Any]:
    """
    Convert a message to nested plain Python values.

    Parameters
    ----------
    msg : message
        Any generated ROS 2 message.

    Returns
    -------
    dict
        Field -> value, in declaration order; nested messages become dicts, arrays and
        sequences lists, octets ints.

    """
    return {name: _to_plain(getattr(msg, name)) for name in msg.get_fields_and_field_types()}


def _to_plain(value: Any) -> Any:
    if hasattr(value, 'get_fields_and_field_types'):
        return message_to_dict(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, array.array):
        return value.tolist()
    if isinstance(value, bytes):
        return value[0] if len(value) == 1 else list(value)
    if isinstance(value, (list, tuple)):
        return [_to_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def parse_values(text: str | None) -> dict[str, Any]:
    """
    Parse a ``ros2 topic pub`` style value: YAML flow or block mapping, e.g. ``{data: 1.5}``.

    Parameters
    ----------
    text : str or None
        The YAML text; empty or None means ``{}`` (all fields at their defaults).

    Returns
    -------
    dict
        The mapping.

    Raises
    ------
    TopicError
        The text is not YAML or not a mapping.

    """
    if text is None or not text.strip():
        return {}
    try:
        values = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        detail = ' '.join(str(exc).split())
        msg = f'Value {text!r} is not valid YAML: {detail}.'
        raise TopicError(msg) from None
    if values is None:
        return {}
    if not isinstance(values, Mapping):
        msg = (f'Value {text!r} is a {type(values).__name__}, not a mapping of field names '
               "to values such as '{data: 1.5}'.")
        raise TopicError(msg)
    return dict(values)


_TRUE = {'true', 'yes', 'on', '1'}
_FALSE = {'false', 'no', 'off', '0'}


def _scalar(t: Any, value: Any, path: str) -> Any:
    """Convert ``value`` for a field of basic or string type ``t``."""
    def bad(reason: str) -> TopicError:
        return TopicError(f'Field {path!r} = {value!r}: {reason}.')

    if isinstance(t, idl.AbstractGenericString):
        if isinstance(value, (dict, list)):
            raise bad('expected a string')
        return '' if value is None else str(value)
    if not isinstance(t, idl.BasicType):
        raise bad(f'unsupported field type {type(t).__name__}')
    name = t.typename
    if name in idl.FLOATING_POINT_TYPES:
        if isinstance(value, bool):
            raise bad('expected a number, not a boolean')
        try:
            return float(value)
        except (TypeError, ValueError):
            raise bad('expected a number') from None
    if name == 'boolean':
        if isinstance(value, bool):
            return value
        if isinstance(value, int) and value in (0, 1):
            return bool(value)
        if isinstance(value, str) and value.lower() in _TRUE | _FALSE:
            return value.lower() in _TRUE
        raise bad('expected true or false')
    if name == 'octet':
        if isinstance(value, bytes) and len(value) == 1:
            return value
        number = _integer(value, bad)
        if not 0 <= number <= 255:
            raise bad('an octet is 0..255')
        return bytes([number])
    if name in ('char', 'wchar'):
        if isinstance(value, str) and len(value) == 1:
            return value
        raise bad('expected one character')
    if name in idl.INTEGER_TYPES:
        return _integer(value, bad)
    raise bad(f'unsupported basic type {name}')


def _integer(value: Any, bad: Callable[[str], TopicError]) -> int:
    if isinstance(value, bool):
        raise bad('expected an integer, not a boolean')
    if isinstance(value, int):
        return value
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if isinstance(value, str):
        try:
            return int(value, 0)
        except ValueError:
            pass
    raise bad('expected an integer')


def _convert(t: Any, value: Any, path: str, now: list[str]) -> Any:
    """Convert ``value`` for a field of any rosidl type ``t``; record ``now`` stamps."""
    if isinstance(t, idl.NamespacedType):
        klass = _namespaced_class(t)
        key = type_name(klass)
        if isinstance(value, str) and value in ('now', 'auto'):
            if key == 'builtin_interfaces/msg/Time' and value == 'now':
                now.append(path)
                return klass()
            if key == 'std_msgs/msg/Header' and value == 'auto':
                now.append(f'{path}.stamp')
                return klass()
        if not isinstance(value, Mapping):
            msg = (f'Field {path!r} is a {key} message and needs a mapping of its fields, '
                   f'not {value!r}.')
            raise TopicError(msg)
        nested = klass()
        _set_fields(nested, value, path, now)
        return nested
    if isinstance(t, idl.AbstractNestedType):
        if not isinstance(value, (list, tuple)):
            msg = f'Field {path!r} is an array or sequence and needs a list, not {value!r}.'
            raise TopicError(msg)
        if isinstance(t, idl.Array) and len(value) != t.size:
            msg = f'Field {path!r} needs exactly {t.size} elements, not {len(value)}.'
            raise TopicError(msg)
        if isinstance(t, idl.BoundedSequence) and len(value) > t.maximum_size:
            msg = f'Field {path!r} holds at most {t.maximum_size} elements, not {len(value)}.'
            raise TopicError(msg)
        return [_convert(t.value_type, v, f'{path}[{i}]', now) for i, v in enumerate(value)]
    return _scalar(t, value, path)


def _set_fields(msg: Any, values: Mapping[str, Any], prefix: str, now: list[str]) -> None:
    fields = dict(_fields(msg))
    for key, value in values.items():
        path = f'{prefix}.{key}' if prefix else str(key)
        if key not in fields:
            msg_ = (f'Field {path!r} does not exist in {type_name(type(msg))}; its fields are '
                    f'{", ".join(fields) or "(none)"}.')
            raise TopicError(msg_)
        converted = _convert(fields[key], value, path, now)
        try:
            setattr(msg, key, converted)
        except (AssertionError, TypeError, ValueError) as exc:
            detail = ' '.join(str(exc).split()) or type(exc).__name__
            msg_ = f'Field {path!r} = {value!r} is rejected by the message class: {detail}.'
            raise TopicError(msg_) from None


def set_message_fields(msg: Any, values: Mapping[str, Any]) -> list[str]:
    """
    Set the fields of a message from nested plain values, like ``ros2 topic pub``.

    Parameters
    ----------
    msg : message
        The message to fill in (fields not named keep their current values).
    values : mapping
        Field -> value; nested messages as mappings, arrays as lists. A
        ``builtin_interfaces/Time`` given as ``now`` or a ``std_msgs/Header`` given as
        ``auto`` is stamped at each publication (the returned paths).

    Returns
    -------
    list of str
        Dotted paths of the Time fields to stamp with the current time before publishing.

    Raises
    ------
    TopicError
        A field does not exist or a value does not fit its type.

    """
    now: list[str] = []
    _set_fields(msg, values, '', now)
    return now


_INDEX = re.compile(r'^([A-Za-z_]\w*)?((?:\[-?\d+\])*)$')


def _split_path(path: str) -> list[str | int]:
    steps: list[str | int] = []
    for part in path.split('.'):
        match = _INDEX.match(part)
        if not part or match is None:
            msg = f'Field path {path!r} is not of the form name.name[index].'
            raise TopicError(msg)
        if match.group(1):
            steps.append(match.group(1))
        steps += [int(i) for i in re.findall(r'-?\d+', match.group(2))]
    return steps


def get_field(msg: Any, path: str) -> Any:
    """
    Return the value at a dotted field path such as ``linear_acceleration.y`` or ``data[3]``.

    Parameters
    ----------
    msg : message
        The message.
    path : str
        Dotted field names, each optionally followed by ``[index]``.

    Returns
    -------
    object
        The field's value (a message, array or scalar).

    Raises
    ------
    TopicError
        A name or index along the path does not exist.

    """
    value = msg
    done: list[str] = []
    for step in _split_path(path):
        if isinstance(step, int):
            try:
                value = value[step]
            except (IndexError, TypeError, KeyError):
                msg_ = f'Field path {path!r}: {".".join(done) or "the message"} has no [{step}].'
                raise TopicError(msg_) from None
            done[-1:] = [f'{done[-1]}[{step}]'] if done else [f'[{step}]']
            continue
        fields = getattr(value, 'get_fields_and_field_types', None)
        if fields is None or step not in fields():
            where = '.'.join(done) or type_name(type(msg))
            known = ', '.join(fields()) if fields is not None else 'none'
            msg_ = f'Field path {path!r}: {where} has no field {step!r} (fields: {known}).'
            raise TopicError(msg_)
        value = getattr(value, step)
        done.append(step)
    return value


def _check_field(klass: type, path: str) -> None:
    """Check a field path against the message definition (before any message arrives)."""
    t: Any = None
    fields = _fields(klass)
    where = type_name(klass)
    for step in _split_path(path):
        if isinstance(step, int):
            if not isinstance(t, idl.AbstractNestedType):
                msg = f'Field path {path!r}: {where} is not an array, it has no [{step}].'
                raise TopicError(msg)
            t = t.value_type
            where = f'{where}[{step}]'
        else:
            if isinstance(t, idl.NamespacedType):
                fields = _fields(_namespaced_class(t))
            elif t is not None:
                msg = f'Field path {path!r}: {where} is not a message, it has no {step!r}.'
                raise TopicError(msg)
            known = dict(fields)
            if step not in known:
                msg = (f'Field path {path!r}: {where} has no field {step!r} '
                       f'(fields: {", ".join(known) or "none"}).')
                raise TopicError(msg)
            t = known[step]
            where = step if where == type_name(klass) else f'{where}.{step}'


class _Dumper(yaml.SafeDumper):
    """YAML block style with keys in declaration order."""


def format_message(values: Mapping[str, Any]) -> str:
    """
    Format a message dict like ``ros2 topic echo``: block YAML in field order.

    Parameters
    ----------
    values : mapping
        :func:`message_to_dict` output.

    Returns
    -------
    str
        YAML text ending in a newline.

    """
    return yaml.dump(dict(values), Dumper=_Dumper, sort_keys=False, default_flow_style=False,
                     width=1 << 16, allow_unicode=True)


def format_value(value: Any) -> str:
    """
    Format one field value for ``--field``: a scalar on one line, a message as YAML.

    Parameters
    ----------
    value : object
        A field value from :func:`get_field`.

    Returns
    -------
    str
        Text without a trailing newline.

    """
    plain = _to_plain(value)
    if isinstance(plain, dict):
        return format_message(plain).rstrip('\n')
    if isinstance(plain, float):
        return repr(plain)
    if isinstance(plain, str):
        return plain
    if isinstance(plain, list):
        return yaml.dump(plain, Dumper=_Dumper, default_flow_style=True, width=1 << 16).strip()
    return str(plain)


# ------------------------------------------------------------------------------ graph helpers

def _has_header(klass: type) -> bool:
    fields = _fields(klass)
    if not fields:
        return False
    name, t = fields[0]
    return (name == 'header' and isinstance(t, idl.NamespacedType)
            and [*t.namespaces, t.name] == ['std_msgs', 'msg', 'Header'])


def header_stamp_ns(raw: bytes) -> int | None:
    """
    Read ``header.stamp`` of a serialised message whose first field is a std_msgs/Header.

    The stamp's ``int32 sec`` and ``uint32 nanosec`` are the first members after the 4-byte
    CDR encapsulation header, so a raw subscription can time messages without deserialising.

    Parameters
    ----------
    raw : bytes
        The CDR message (encapsulation header included).

    Returns
    -------
    int or None
        The stamp in ns, or None when the buffer is too short.

    """
    if len(raw) < 12:
        return None
    endian = '<' if raw[1] & 1 else '>'
    sec, nanosec = struct.unpack_from(endian + 'iI', raw, 4)
    return sec * 1_000_000_000 + nanosec


def subscriber_qos(node: Node, topic: str, depth: int = _DEPTH) -> QoSProfile:
    """
    Return a subscriber QoS compatible with every publisher of ``topic`` found so far.

    Best effort if any publisher is best effort (sensor-data topics), else reliable;
    transient local only if every publisher is; keep-last ``depth``. Without publishers:
    best effort, volatile (compatible with any publisher that appears later).

    Parameters
    ----------
    node : Node
        A node of the graph.
    topic : str
        Fully resolved topic name.
    depth : int
        History depth.

    Returns
    -------
    QoSProfile
        The profile.

    """
    infos = node.get_publishers_info_by_topic(topic)
    reliability = ReliabilityPolicy.BEST_EFFORT
    durability = DurabilityPolicy.VOLATILE
    if infos:
        profiles = [info.qos_profile for info in infos]
        if all(p.reliability == ReliabilityPolicy.RELIABLE for p in profiles):
            reliability = ReliabilityPolicy.RELIABLE
        if all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in profiles):
            durability = DurabilityPolicy.TRANSIENT_LOCAL
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=reliability,
                      durability=durability)


def _is_hidden(name: str) -> bool:
    return any(token.startswith('_') for token in name.split('/') if token)


@contextmanager
def _tool_node(kind: str, ros_args: Sequence[str] | None = None) -> Iterator[Node]:
    """Init a private context and a lightweight node; shut both down afterwards."""
    context = rclpy.Context()
    args = ['reb_topic', '--ros-args', *ros_args] if ros_args else None
    rclpy.init(args=args, context=context)
    node = None
    try:
        node = Node(f'reb_topic_{kind}_{os.getpid()}', context=context, enable_rosout=False,
                    start_parameter_services=False)
        yield node
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def _resolve(node: Node, topic: str) -> str:
    try:
        return node.resolve_topic_name(topic)
    except Exception as exc:  # rclpy raises several error types for invalid names
        detail = ' '.join(str(exc).split()) or type(exc).__name__
        msg = f'Topic name {topic!r} is invalid: {detail}.'
        raise TopicError(msg) from None


def _topic_types(node: Node, topic: str) -> list[str]:
    for name, types in node.get_topic_names_and_types():
        if name == topic:
            return list(types)
    return []


def _wait_for_type(node: Node, topic: str, deadline: float, err: TextIO) -> str:
    """Wait for a publisher of ``topic`` to appear; return its single type."""
    start = time.monotonic()
    warned = False
    while True:
        if node.count_publishers(topic):
            types = _topic_types(node, topic)
            if len(types) > 1:
                msg = (f'Topic {topic!r} is published with several types ({", ".join(types)});'
                       ' choose one with --type.')
                raise TopicError(msg)
            if types:
                return types[0]
        if time.monotonic() >= deadline:
            msg = f'Topic {topic!r} has no publisher: nothing appeared before the timeout.'
            raise TopicError(msg)
        if not warned and time.monotonic() - start > 1.0:
            print(f'waiting for a publisher of {topic} ...', file=err, flush=True)
            warned = True
        time.sleep(_POLL)


class _CtrlC:
    """
    Turn Ctrl-C (or a shutdown by rclpy's signal handler) into the end of an endless tool.

    A tool that runs until interrupted (``echo`` without ``--count``, ``hz`` without
    ``--duration``, ``pub`` without ``--times``) ends normally; any other is interrupted.
    """

    def __init__(self, endless: bool) -> None:
        self.endless = endless
        self.hit = False

    def __enter__(self) -> _CtrlC:
        return self

    def __exit__(self, kind: type | None, exc: BaseException | None, tb: object) -> bool:
        if kind is None or not issubclass(kind, (KeyboardInterrupt, ExternalShutdownException)):
            return False
        if not self.endless:
            raise KeyboardInterrupt from None
        self.hit = True
        return True


def _deadline(timeout: float | None) -> float:
    return math.inf if timeout is None else time.monotonic() + timeout


def _spin_until(executor: Any, done: Callable[[], bool], deadline: float,
                tick: Callable[[], None] | None = None) -> None:
    while not done():
        remaining = deadline - time.monotonic()
        if remaining <= 0.0:
            return
        executor.spin_once(timeout_sec=min(0.1, remaining))
        if tick is not None:
            tick()


def _drain_backlog(executor: Any, stats: HzStats, limit_s: float = 0.1) -> None:
    """Spin without waiting until a spin delivers no message (at most ``limit_s``)."""
    end = time.monotonic() + limit_s
    while time.monotonic() < end:
        before = stats.total
        executor.spin_once(timeout_sec=0.0)
        if stats.total == before:
            return


# -------------------------------------------------------------------------------------- list

def list_topics(*, spin_time: float = 3.0, include_hidden: bool = False,
                ros_args: Sequence[str] | None = None) -> list[tuple[str, list[str]]]:
    """
    Discover the graph and return its topics.

    Parameters
    ----------
    spin_time : float
        Minimum discovery time (s); discovery goes on, up to three times as long, while
        topics keep appearing. A new participant usually finds the others in < 0.1 s, but
        about a third of the time only when they re-announce themselves (every 3 s with
        Fast DDS's defaults): measured 0.03-2.9 s against a running ``reb node``.
    include_hidden : bool
        Also return hidden topics (a name token starting with ``_``).
    ros_args : sequence of str, optional
        Extra ``--ros-args`` for the tool's node.

    Returns
    -------
    list of (str, list of str)
        Topic names, sorted, with their types.

    """
    with _tool_node('list', ros_args) as node:
        start = time.monotonic()
        seen: dict[str, list[str]] = {}
        changed = start
        while True:
            now = time.monotonic()
            current = {n: list(t) for n, t in node.get_topic_names_and_types()}
            if current != seen:
                seen, changed = current, now
            if now - start >= spin_time and (now - changed >= 0.3 * spin_time
                                              or now - start >= 3.0 * spin_time):
                break
            time.sleep(_POLL)
    return sorted((n, t) for n, t in seen.items() if include_hidden or not _is_hidden(n))


# -------------------------------------------------------------------------------------- echo

def echo(topic: str, *, msg_type: str | None = None, once: bool = False, count: int | None = None,
         field: str | None = None, timeout: float | None = None, out: TextIO = sys.stdout,
         err: TextIO = sys.stderr, ros_args: Sequence[str] | None = None) -> int:
    """
    Print the messages of a topic, like ``ros2 topic echo``.

    Parameters
    ----------
    topic : str
        Topic name (relative names resolve in the tool node's namespace, ``/``).
    msg_type : str, optional
        Type to subscribe with; default: the type its publishers advertise (waits for one).
    once, count : bool, int, optional
        Stop after 1 or ``count`` messages.
    field : str, optional
        Print only this dotted field of each message, one line per message for scalars.
    timeout : float, optional
        Stop after this many seconds; an error if ``once``/``count`` was not met or, without
        them, if nothing arrived.
    out, err : text streams
        Where messages and warnings go.
    ros_args : sequence of str, optional
        Extra ``--ros-args`` for the tool's node.

    Returns
    -------
    int
        0 on success.

    Raises
    ------
    TopicError
        Unknown type, bad field, or the timeout expired first.

    """
    wanted = 1 if once else count
    if wanted is not None and wanted < 1:
        raise TopicError(f'--count {wanted} must be at least 1.')
    if field is not None:
        _split_path(field)
    deadline = _deadline(timeout)
    with _CtrlC(wanted is None) as ctrl_c, _tool_node('echo', ros_args) as node:
        name = _resolve(node, topic)
        klass = message_class(msg_type if msg_type else _wait_for_type(node, name, deadline, err))
        if field is not None:
            _check_field(klass, field)
        received = 0

        def callback(msg: Any) -> None:
            nonlocal received
            if wanted is not None and received >= wanted:
                return
            received += 1
            if field is None:
                out.write(format_message(message_to_dict(msg)) + '---\n')
            else:
                out.write(format_value(get_field(msg, field)) + '\n')
            out.flush()

        qos = subscriber_qos(node, name)
        node.create_subscription(klass, name, callback, qos)
        executor = EventsExecutor(context=node.context)
        executor.add_node(node)
        try:
            _spin_until(executor, lambda: wanted is not None and received >= wanted, deadline)
        finally:
            executor.shutdown()
    if ctrl_c.hit:
        return 0
    if wanted is not None and received < wanted:
        msg = (f'Topic {name!r}: {received} of {wanted} message(s) arrived within the '
               f'{timeout:g} s timeout.')
        raise TopicError(msg)
    if wanted is None and timeout is not None and received == 0:
        raise TopicError(f'Topic {name!r}: no message arrived within {timeout:g} s.')
    return 0


# ---------------------------------------------------------------------------------------- hz

class HzStats:
    """
    Rolling rate of a topic over the last ``window`` messages, from receipt and stamp times.

    Parameters
    ----------
    window : int
        Number of messages the statistics cover.

    """

    def __init__(self, window: int) -> None:
        self.window = window
        self.receipt_ns: deque[int] = deque(maxlen=window)
        self.stamp_ns: deque[int] = deque(maxlen=window)
        self.total = 0

    def reset(self) -> None:
        """Forget every message so far."""
        self.receipt_ns.clear()
        self.stamp_ns.clear()
        self.total = 0

    def add(self, receipt_ns: int, stamp_ns: int | None) -> None:
        """Record one message."""
        self.total += 1
        self.receipt_ns.append(receipt_ns)
        if stamp_ns is not None:
            self.stamp_ns.append(stamp_ns)

    @staticmethod
    def _rate(times: deque[int]) -> float:
        if len(times) < 2:
            return math.nan
        span = times[-1] - times[0]
        return (len(times) - 1) * 1e9 / span if span > 0 else math.inf

    def receipt_rate(self) -> float:
        """Messages per wall second over the window (Hz), nan with fewer than 2."""
        return self._rate(self.receipt_ns)

    def stamp_rate(self) -> float:
        """Messages per stamp second over the window (Hz), nan without stamps."""
        return self._rate(self.stamp_ns)

    def report(self) -> str:
        """
        Return a ``ros2 topic hz`` style report.

        Returns
        -------
        str
            Two or three lines: the receipt rate with the min, max and standard deviation
            of receipt intervals, and the header-stamp rate when messages have a header.

        """
        n = len(self.receipt_ns)
        if n < 2:
            return 'no new messages'
        gaps = np.diff(np.fromiter(self.receipt_ns, dtype=np.int64, count=n)) * 1e-9
        lines = [f'average rate: {self.receipt_rate():.3f}',
                 f'\tmin: {gaps.min():.6f}s max: {gaps.max():.6f}s std dev: {gaps.std():.6f}s'
                 f' window: {n}']
        if len(self.stamp_ns) >= 2:
            steps = np.diff(np.fromiter(self.stamp_ns, dtype=np.int64, count=len(self.stamp_ns)))
            lines.append(f'stamp rate: {self.stamp_rate():.3f}'
                         f'\tmin step: {steps.min() * 1e-9:.9f}s max step: '
                         f'{steps.max() * 1e-9:.9f}s window: {len(self.stamp_ns)}')
        return '\n'.join(lines)


def hz(topic: str, *, window: int = 10000, duration: float | None = None,
       timeout: float | None = None, period: float = 1.0, out: TextIO = sys.stdout,
       err: TextIO = sys.stderr, ros_args: Sequence[str] | None = None) -> int:
    """
    Print the rate of a topic once a second, like ``ros2 topic hz``.

    Messages are received raw (no deserialisation), so 10 kHz topics can be measured; the
    rate from header stamps is printed too when the type has a ``std_msgs/Header`` first.

    Parameters
    ----------
    topic : str
        Topic name.
    window : int
        Messages the statistics cover.
    duration : float, optional
        Measure this long (s) after the first message, print a final report and exit.
    timeout : float, optional
        Give up (error) if no publisher or no message appears within this time (s).
    period : float
        Seconds between reports.
    out, err : text streams
        Where reports and warnings go.
    ros_args : sequence of str, optional
        Extra ``--ros-args`` for the tool's node.

    Returns
    -------
    int
        0 on success.

    Raises
    ------
    TopicError
        No publisher or no message before the timeout.

    """
    if window < 2:
        raise TopicError(f'--window {window} must be at least 2.')
    wait_deadline = _deadline(timeout)
    with _CtrlC(duration is None), _tool_node('hz', ros_args) as node:
        name = _resolve(node, topic)
        klass = message_class(_wait_for_type(node, name, wait_deadline, err))
        stamped = _has_header(klass)
        stats = HzStats(window)
        first: list[float] = []

        def callback(raw: bytes) -> None:
            stats.add(time.monotonic_ns(), header_stamp_ns(raw) if stamped else None)
            if not first:
                first.append(time.monotonic())

        node.create_subscription(klass, name, callback, subscriber_qos(node, name), raw=True)
        executor = EventsExecutor(context=node.context)
        executor.add_node(node)
        next_report = [time.monotonic() + period]
        last_total = [0]

        def tick() -> None:
            now = time.monotonic()
            if now >= next_report[0]:
                next_report[0] = now + period
                if first:
                    text = stats.report() if stats.total > last_total[0] else 'no new messages'
                    last_total[0] = stats.total
                    out.write(text + '\n')
                    out.flush()

        try:
            _spin_until(executor, lambda: bool(first), wait_deadline, tick)
            if not first:
                raise TopicError(f'Topic {name!r}: no message arrived before the timeout.')
            # What queued up between the subscription's match and the first spin comes in a
            # burst that is not the topic's rate (a loaded machine once showed 16 of 167
            # messages at 10 us intervals, 55 Hz for a 50 Hz publisher): measure after it.
            _drain_backlog(executor, stats)
            stats.reset()
            first[0] = time.monotonic()
            end = math.inf if duration is None else first[0] + duration
            _spin_until(executor, lambda: False, end, tick)
        finally:
            executor.shutdown()
        out.write(stats.report() + '\n')
        out.write(f'total: {stats.total} messages in {time.monotonic() - first[0]:.3f} s\n')
        out.flush()
    return 0


# --------------------------------------------------------------------------------------- pub

def _stamp(msg: Any, path: str, stamp: Any) -> None:
    parts = path.split('.')
    target = msg
    for part in parts[:-1]:
        target = getattr(target, part)
    setattr(target, parts[-1], stamp)


def pub(topic: str, msg_type: str, values: str | Mapping[str, Any] | None = None, *,
        rate: float = 1.0, times: int | None = None, wait: float = 10.0,
        best_effort: bool = False, depth: int = 10, keep_alive: float = 0.2,
        quiet: bool = False, out: TextIO = sys.stdout, err: TextIO = sys.stderr,
        ros_args: Sequence[str] | None = None) -> int:
    """
    Publish a message at a rate, like ``ros2 topic pub``.

    Parameters
    ----------
    topic : str
        Topic name.
    msg_type : str
        ``pkg/msg/Type``.
    values : str or mapping, optional
        YAML text or mapping of field values (``{data: 1.5}``); default all defaults.
    rate : float
        Publications per second (Hz); the schedule follows the monotonic clock.
    times : int, optional
        Publish this many messages, then exit; before the first, wait up to ``wait``
        seconds for a subscriber to match. Default: publish until interrupted.
    wait : float
        Longest wait for a matching subscription when ``times`` is given (s); then the
        messages are published anyway, with a warning.
    best_effort : bool
        Publish best effort instead of reliable.
    depth : int
        Publisher history depth.
    keep_alive : float
        Seconds to stay after the last message (reliable messages are also waited for
        until acknowledged, up to 2 s).
    quiet : bool
        Do not print each publication.
    out, err : text streams
        Where progress and warnings go.
    ros_args : sequence of str, optional
        Extra ``--ros-args`` for the tool's node.

    Returns
    -------
    int
        0 on success.

    Raises
    ------
    TopicError
        Bad type, value or rate.

    """
    if not (math.isfinite(rate) and rate > 0.0):
        raise TopicError(f'--rate {rate!r} must be a positive, finite rate in Hz.')
    if times is not None and times < 1:
        raise TopicError(f'--times {times} must be at least 1.')
    klass = message_class(msg_type)
    msg = klass()
    fields = parse_values(values) if values is None or isinstance(values, str) else values
    now_paths = set_message_fields(msg, fields)
    reliability = ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=reliability)
    with _CtrlC(times is None), _tool_node('pub', ros_args) as node:
        name = _resolve(node, topic)
        publisher = node.create_publisher(klass, name, qos)
        if times is not None:
            deadline = time.monotonic() + wait
            while publisher.get_subscription_count() < 1:
                if time.monotonic() >= deadline:
                    print(f'warning: no subscription of {name} matched within {wait:g} s;'
                          ' publishing anyway', file=err, flush=True)
                    break
                time.sleep(_POLL)
        if not quiet:
            print(f'publisher: beginning loop on {name} [{type_name(klass)}]', file=out,
                  flush=True)
        period = 1.0 / rate
        start = time.monotonic()
        k = sent = 0
        while times is None or sent < times:
            delay = start + k * period - time.monotonic()
            if delay > 0.0:
                time.sleep(delay)
            elif delay < -period:
                # Late by more than a period (a stall): restart the schedule, no burst.
                start, k = time.monotonic(), 0
            if now_paths:
                stamp = node.get_clock().now().to_msg()
                for path in now_paths:
                    _stamp(msg, path, stamp)
            publisher.publish(msg)
            k += 1
            sent += 1
            if not quiet:
                print(f'publishing #{sent}: {msg!r}', file=out, flush=True)
        if not best_effort:
            publisher.wait_for_all_acked(Duration(seconds=2.0))
        time.sleep(keep_alive)
    return 0
