"""
Choose the most faithful model that keeps real time on this machine.

Levels, most faithful first: ``full`` (the multi-body model) and ``reduced`` (quasi-static
balls on their kinematics, see :mod:`reb_ros.kernels.reduced`). The real-time factor of each is
measured here, on this machine, after its kernels are compiled (or loaded from the cache).
"""

from __future__ import annotations

from dataclasses import replace
import time

from ..errors import ModelError
from ..spec.schema import BearingSpec
from ..defaults import FIDELITIES
from .simulator import RunConfig, Simulator, reduced_unsupported


def measure_rtf(spec: BearingSpec, config: RunConfig, fidelity: str,
                sim_seconds: float = 0.05, block: int = 256) -> float:
    """Real-time factor (simulated s per wall s) of one fidelity, JIT warm-up excluded."""
    sim = Simulator(spec, replace(config, fidelity=fidelity))
    sim.advance(2)                                     # compile or load the kernels
    n_blocks = max(1, int(round(sim_seconds * config.sample_rate / block)))
    start = time.perf_counter()
    for _ in range(n_blocks):
        sim.advance(block)
    wall = time.perf_counter() - start
    return n_blocks * block / config.sample_rate / wall


def available_fidelities(spec: BearingSpec) -> tuple[str, ...]:
    """
    Return the fidelities that can describe the bearing, most faithful first.

    The reduced model has one series spring per element between two centres (balls: the
    groove centres; cylindrical and needle rollers: radial, Palmgren's law); a four-point
    bearing (a gothic arch per ring, contact pairs that change with the load), tapered and
    spherical roller bearings and multi-row bearings (the reduced model has one row) are
    full only.
    """
    if reduced_unsupported(spec):
        return ('full',)
    return FIDELITIES


def choose_fidelity(spec: BearingSpec, config: RunConfig, *,
                    required_rtf: float = 1.5) -> tuple[str, dict[str, float]]:
    """
    Return the most faithful fidelity whose real-time factor reaches ``required_rtf``.

    ``required_rtf`` > 1 leaves room for publishing and recording on the same machine. If no
    level reaches it, the fastest one is returned (the caller reports that it is behind).
    Returns the chosen level and the measured real-time factors.
    """
    if not required_rtf > 0.0:
        raise ModelError(f'required_rtf={required_rtf!r} must be positive.')
    measured: dict[str, float] = {}
    for level in available_fidelities(spec):
        measured[level] = measure_rtf(spec, config, level)
        if measured[level] >= required_rtf:
            return level, measured
    return max(measured, key=measured.get), measured
