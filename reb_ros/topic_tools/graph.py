"""
The ROS graph as the tools see it: topic names, their types and publishers, discovery waits.

Discovery is awaited by polling the graph every :data:`POLL` seconds, never by a fixed sleep.
"""

from __future__ import annotations

import time
from typing import TextIO

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from reb_ros.errors import TopicError

__all__ = ['POLL', 'DEPTH', 'resolve', 'topic_types', 'wait_for_type', 'subscriber_qos']

#: Poll period of the graph while waiting for discovery (s).
POLL = 0.02
#: Queue depth of the tools' subscriptions: deep enough for a 10 kHz burst.
DEPTH = 1000


def resolve(node: Node, topic: str) -> str:
    """
    Return the fully resolved name of ``topic`` in the node's namespace.

    Parameters
    ----------
    node : Node
        The tool's node.
    topic : str
        An absolute or relative topic name.

    Returns
    -------
    str
        The resolved name.

    Raises
    ------
    TopicError
        The name is invalid.

    """
    try:
        return node.resolve_topic_name(topic)
    except Exception as exc:  # rclpy raises several error types for invalid names
        detail = ' '.join(str(exc).split()) or type(exc).__name__
        msg = f'Topic name {topic!r} is invalid: {detail}.'
        raise TopicError(msg) from None


def topic_types(node: Node, topic: str) -> list[str]:
    """Return the types the graph knows for ``topic`` (fully resolved), none if unknown."""
    for name, types in node.get_topic_names_and_types():
        if name == topic:
            return list(types)
    return []


def wait_for_type(node: Node, topic: str, deadline: float, err: TextIO) -> str:
    """
    Wait for a publisher of ``topic`` to appear and return its single type.

    Parameters
    ----------
    node : Node
        The tool's node.
    topic : str
        Fully resolved topic name.
    deadline : float
        ``time.monotonic()`` value at which to give up (``math.inf``: wait for ever).
    err : text stream
        Where the note that the tool is waiting goes (after one second).

    Returns
    -------
    str
        The ``pkg/msg/Type`` its publishers advertise.

    Raises
    ------
    TopicError
        The topic has several types, or no publisher appeared before the deadline.

    """
    start = time.monotonic()
    warned = False
    while True:
        if node.count_publishers(topic):
            types = topic_types(node, topic)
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
        time.sleep(POLL)


def subscriber_qos(node: Node, topic: str, depth: int = DEPTH) -> QoSProfile:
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
