"""
The life of one tool run: its private context and node, its spin loop, and Ctrl-C.

Every tool runs its own context and node (``reb_topic_<tool>_<pid>``, no rosout, no parameter
services), so tools can run side by side in one process and leave nothing behind.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
import math
import os
import time
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

__all__ = ['tool_node', 'CtrlC', 'deadline', 'spin_until']


@contextmanager
def tool_node(kind: str, ros_args: Sequence[str] | None = None) -> Iterator[Node]:
    """
    Init a private context and a lightweight node; shut both down afterwards.

    Parameters
    ----------
    kind : str
        The tool (``echo``, ``hz``, ...): part of the node's name.
    ros_args : sequence of str, optional
        Extra ``--ros-args`` for the node.

    Yields
    ------
    Node
        The tool's node.

    """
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


@dataclass
class CtrlC:
    """
    Turn Ctrl-C (or a shutdown by rclpy's signal handler) into the end of an endless tool.

    A tool that runs until interrupted (``echo`` without ``--count``, ``hz`` without
    ``--duration``, ``pub`` without ``--times``) is ``endless``: it ends normally and
    :attr:`hit` is set; any other is interrupted.
    """

    endless: bool
    hit: bool = False

    def __enter__(self) -> CtrlC:
        return self

    def __exit__(self, kind: type | None, exc: BaseException | None, tb: object) -> bool:
        if kind is None or not issubclass(kind, (KeyboardInterrupt, ExternalShutdownException)):
            return False
        if not self.endless:
            raise KeyboardInterrupt from None
        self.hit = True
        return True


def deadline(timeout: float | None) -> float:
    """Return the ``time.monotonic()`` value ``timeout`` seconds from now (None: infinity)."""
    return math.inf if timeout is None else time.monotonic() + timeout


def spin_until(executor: Any, done: Callable[[], bool], until: float,
               tick: Callable[[], None] | None = None) -> None:
    """
    Spin ``executor`` until ``done()`` or the monotonic time ``until``.

    Parameters
    ----------
    executor : rclpy executor
        Any executor with ``spin_once(timeout_sec)``.
    done : callable
        Checked before each spin.
    until : float
        ``time.monotonic()`` value at which to stop.
    tick : callable, optional
        Called after each spin (periodic reports).

    """
    while not done():
        remaining = until - time.monotonic()
        if remaining <= 0.0:
            return
        executor.spin_once(timeout_sec=min(0.1, remaining))
        if tick is not None:
            tick()
