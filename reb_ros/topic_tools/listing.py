"""
``reb topic list``: the topics of the graph and their types.
"""

from __future__ import annotations

from collections.abc import Sequence
import time

from reb_ros.topic_tools.graph import POLL
from reb_ros.topic_tools.session import tool_node

__all__ = ['list_topics', 'is_hidden']


def is_hidden(name: str) -> bool:
    """Return whether a topic is hidden (a token of its name starts with ``_``)."""
    return any(token.startswith('_') for token in name.split('/') if token)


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
    with tool_node('list', ros_args) as node:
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
            time.sleep(POLL)
    return sorted((n, t) for n, t in seen.items() if include_hidden or not is_hidden(n))
