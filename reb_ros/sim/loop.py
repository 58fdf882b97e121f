"""
The one run loop: advance a simulator in blocks into a sink, keeping every computed sample.

``reb simulate``, ``reb sweep`` and the node's real-time runner all advance through
:func:`advance_block`, so a failed integration gives every caller the samples computed before
the failure the same way; :func:`run_into` is the offline loop that writes them to a sink (a
bag writer, or anything with ``write_block``).
"""

from __future__ import annotations

from typing import Callable, Optional, Protocol

from ..defaults import BLOCK
from ..errors import ModelError, RebError
from ..samples import SampleBlock
from .simulator import Simulator


class Sink(Protocol):
    """Where the loop puts its blocks (:class:`reb_ros.io.BagWriter` is one)."""

    def write_block(self, block: SampleBlock) -> None:
        """Take one block of samples."""


def advance_block(sim: Simulator, n: int) -> tuple[Optional[SampleBlock], Optional[RebError]]:
    """
    Advance ``sim`` by ``n`` samples; return (block, None), or on failure (partial, error).

    ``partial`` holds the samples computed before the failure (None where there are none);
    the simulator's status is then ``failed`` and the error says when and where.
    """
    try:
        return sim.advance(n), None
    except RebError as exc:
        part = getattr(exc, 'partial_block', None)
        return (part if part is not None and part.n else None), exc


def run_into(sim: Simulator, sink: Sink, n_samples: int, *, block: int = BLOCK,
             on_block: Callable[[int], None] | None = None) -> int:
    """
    Advance ``sim`` by ``n_samples`` samples in blocks of ``block`` into ``sink``.

    ``on_block(done)`` is called after each block with the samples written so far (progress).
    Returns the samples written. On a failed integration the samples before the failure are
    written first, then the error is raised: nothing computed is lost.
    """
    if block < 1:
        raise ModelError(f'block={block!r} samples must be at least 1.')
    done = 0
    while done < n_samples:
        data, error = advance_block(sim, min(block, n_samples - done))
        if data is not None:
            sink.write_block(data)
            done += data.n
        if error is not None:
            raise error
        if on_block is not None:
            on_block(done)
    return done
