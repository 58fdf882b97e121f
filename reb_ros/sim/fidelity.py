"""
Choose the most faithful model that keeps real time on this machine, and say why.

Levels, most faithful first: ``full`` (the multi-body model, its integrator from
:func:`~reb_ros.sim.simulator.resolve_method`) and ``reduced`` (quasi-static balls on their
kinematics, see :mod:`reb_ros.kernels.reduced`). Each level is measured here, on this
machine, after its kernels are compiled (or loaded from the cache) and a few samples have run
(:func:`measure_level`): simulated seconds per wall second and per CPU second of the
measuring thread. The CPU figure does not depend on what else runs on the machine; the
ratio of the two is the share of a core the thread got, which does.

A level is kept when its real-time factor per CPU second reaches :func:`required_rtf`: the
headroom :data:`HEADROOM` over real time, divided by the share of a core a thread gets now,
and raised by what the node needs beside the simulator (publishing and recording, CPU
seconds per simulated second) where the node's two busy threads have fewer than two cores.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
import os
import time
from typing import Callable, Optional

from ..defaults import FIDELITIES
from ..errors import ModelError, RebError
from ..spec.schema import BearingSpec
from .simulator import RunConfig, Simulator, reduced_unsupported

#: Real-time factor the simulator must keep over real time on the CPU it gets: room for the
#: block-to-block scatter of the step cost (the chaotic contacts; about +-10 % per 25 ms block
#: on the ER16K), the publishing thread beside it (measured with bench/bench_node.py: the
#: ER16K's reduced model ran at 4.07x per CPU s in the node against 4.96x at start-up: turns
#: at the GIL, shared caches) and the start-up measurement's own scatter. 1.25 was too little
#: (make run on an idle 2-core machine, 2026-12-21: the ER16K's full model measured 1.40x per
#: CPU s at start-up, was chosen, and then ran at 1.02x per CPU s while publishing and
#: recording: behind real time throughout); 1.5 covers that 27 % loss.
HEADROOM = 1.5
#: Busy threads of the node: the simulator and the publisher (which also records).
NODE_THREADS = 2
#: Measurement of one level: after the kernels are loaded, PROBE_SAMPLES samples run untimed
#: (the first after the static start; their wall time sizes the timed calls, a quarter of
#: MIN_WALL_S each, from PROBE_SAMPLES to the runner's block), then timed calls until both
#: MIN_BLOCKS and MIN_WALL_S are reached, or MAX_WALL_S is: a model far slower than real time
#: costs the start-up no more than that.
PROBE_SAMPLES = 8
MIN_BLOCKS = 4
MIN_WALL_S = 0.25
MAX_WALL_S = 0.6
#: A level within this fraction of its requirement is measured once more and the two
#: measurements pooled: the choice near the threshold rests on twice the simulated time.
BORDERLINE = 0.1
#: A level further than this fraction from its requirement after CLEAR_CALLS timed calls
#: (and half of MIN_WALL_S, about five 25 ms blocks) is decided there: twice BORDERLINE, and
#: about four times the scatter of a five-block mean (+-10 % per block), so the rest of the
#: measurement could not change the choice. It halves the measurement of a level far from the
#: line (the ER16K's full model at 1.0-1.2x against 1.5x needed, its reduced one at 3-4x).
CLEAR_MARGIN = 2 * BORDERLINE
CLEAR_CALLS = 2


@dataclass(frozen=True)
class LevelRate:
    """
    The measured speed of one fidelity.

    Attributes
    ----------
    fidelity : str
        ``full`` or ``reduced``.
    method : str
        The integrator (``imex``, ``rk4``, ``reduced``).
    sim_s, wall_s, cpu_s : float
        Simulated time of the timed blocks, their wall time and the CPU time of the thread
        that ran them (s).
    error : str
        Why the level could not be measured (its integration failed), '' when it was.
    """

    fidelity: str
    method: str
    sim_s: float
    wall_s: float
    cpu_s: float
    error: str = ''

    @property
    def rtf(self) -> float:
        """Simulated s per wall s."""
        return self.sim_s / self.wall_s if self.wall_s > 0.0 else 0.0

    @property
    def cpu_rtf(self) -> float:
        """Simulated s per CPU s of the measuring thread: the level's speed on a free core."""
        if self.error:
            return 0.0
        return self.sim_s / self.cpu_s if self.cpu_s > 0.0 else math.inf

    @property
    def share(self) -> float:
        """Share of one core the measuring thread got (CPU s per wall s, at most 1)."""
        return min(1.0, self.cpu_s / self.wall_s) if self.wall_s > 0.0 else 1.0

    def pooled(self, other: LevelRate) -> LevelRate:
        """Return the two measurements of this level as one (times added; an error kept)."""
        return LevelRate(self.fidelity, self.method, self.sim_s + other.sim_s,
                         self.wall_s + other.wall_s, self.cpu_s + other.cpu_s,
                         error=self.error or other.error)


def measure_level(spec: BearingSpec, config: RunConfig, fidelity: str, *,
                  block: int = 256,
                  decided: Optional[Callable[[LevelRate], bool]] = None) -> LevelRate:
    """
    Measure one fidelity's speed on this machine, the kernel load excluded.

    Builds a simulator of the level, loads its kernels (``advance(2)``: compiled, or loaded
    from numba's cache), runs :data:`PROBE_SAMPLES` samples untimed, then timed calls of up to
    ``block`` samples (the runner's) until :data:`MIN_BLOCKS` and :data:`MIN_WALL_S` are both
    reached or :data:`MAX_WALL_S` is, or earlier, after :data:`CLEAR_CALLS` calls and half
    of :data:`MIN_WALL_S`, once ``decided`` says the measurement so far settles the choice.
    A level whose integration fails is returned with its ``error``.
    """
    sim = Simulator(spec, replace(config, fidelity=fidelity))
    wall = cpu = 0.0
    done = calls = 0
    try:
        sim.advance(2)
        w0 = time.perf_counter()
        sim.advance(PROBE_SAMPLES)
        per_sample = (time.perf_counter() - w0) / PROBE_SAMPLES
        chunk = int(MIN_WALL_S / MIN_BLOCKS / max(per_sample, 1e-9))
        chunk = max(PROBE_SAMPLES, min(int(block), chunk))
        while not (calls >= MIN_BLOCKS and wall >= MIN_WALL_S) and wall < MAX_WALL_S:
            w0 = time.perf_counter()
            c0 = time.thread_time()
            sim.advance(chunk)
            cpu += time.thread_time() - c0       # read inside the wall interval: cpu <= wall
            wall += time.perf_counter() - w0
            done += chunk
            calls += 1
            if (decided is not None and calls >= CLEAR_CALLS and wall >= 0.5 * MIN_WALL_S
                    and decided(LevelRate(fidelity, sim.method, done * sim.sample_dt, wall,
                                          cpu))):
                break
    except RebError as exc:
        return LevelRate(fidelity, sim.method, done * sim.sample_dt, wall, cpu,
                         error=' '.join(str(exc).split()))
    return LevelRate(fidelity, sim.method, done * sim.sample_dt, wall, cpu)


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


#: The cgroup (v2) CPU limit of this process's container, ``QUOTA PERIOD`` or ``max PERIOD``.
CGROUP_CPU_MAX = '/sys/fs/cgroup/cpu.max'


def usable_cores(cpu_max: str = CGROUP_CPU_MAX) -> float:
    """
    Return the cores this process may use: its CPU affinity, capped by a cgroup CPU quota.

    A container limited to 1.5 CPUs (``cpu.max`` ``150000 100000``) on an 8-core machine
    gets 1.5.
    """
    try:
        cores = float(len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        cores = float(os.cpu_count() or 1)
    try:
        with open(cpu_max, encoding='ascii') as fh:
            quota, period = fh.read().split()[:2]
        if quota != 'max' and float(period) > 0.0:
            cores = min(cores, float(quota) / float(period))
    except (OSError, ValueError):
        pass
    return cores


def required_rtf(share: float, cores: float, overhead_cpu: float,
                 headroom: float = HEADROOM) -> float:
    """
    Return the real-time factor per CPU second the simulator must reach.

    Per simulated second the simulator thread needs ``1 / rtf`` CPU seconds and the node
    ``overhead_cpu`` more (publishing, recording). Each thread gets ``share`` of a core; the
    simulator must keep ``headroom`` over real time on its share, and both threads together
    within ``min(cores, NODE_THREADS) * share`` cores. Returns ``inf`` when no speed is
    enough (the publishing alone needs the CPU there is).
    """
    share = min(1.0, max(float(share), 0.0))
    budget = min(share, min(float(cores), NODE_THREADS) * share - headroom * overhead_cpu)
    if not budget > 0.0 or overhead_cpu * headroom > share:
        return math.inf
    return headroom / budget


@dataclass(frozen=True)
class FidelityChoice:
    """
    The outcome of ``fidelity: auto``: the level, every measurement, and why.

    Attributes
    ----------
    fidelity : str
        The chosen level.
    levels : tuple of LevelRate
        The levels measured, most faithful first (those below the chosen one are not
        measured when it reached its requirement).
    required : dict
        Real-time factor per CPU second each measured level had to reach.
    available : tuple of str
        The levels this bearing has (:func:`available_fidelities`).
    cores : float
        Cores the process may use (:func:`usable_cores`).
    overhead_cpu : float
        CPU s per simulated s the node needs beside the simulator (publishing, recording).
    headroom : float
        The margin over real time.
    unsupported : str
        Why the bearing has no reduced model ('' when it has one).
    """

    fidelity: str
    levels: tuple[LevelRate, ...]
    required: dict[str, float]
    available: tuple[str, ...]
    cores: float
    overhead_cpu: float
    headroom: float = HEADROOM
    unsupported: str = ''

    def rate(self, fidelity: str) -> Optional[LevelRate]:
        """Return the measurement of one level (None when it was not measured)."""
        return next((m for m in self.levels if m.fidelity == fidelity), None)

    def keeps_up(self, fidelity: str) -> bool:
        """Whether a measured level reached its requirement."""
        m = self.rate(fidelity)
        return m is not None and not m.error and m.cpu_rtf >= self.required[fidelity]

    @property
    def behind(self) -> bool:
        """No level reached its requirement: the chosen one will fall behind real time."""
        return not self.keeps_up(self.fidelity)

    @property
    def rtfs(self) -> dict[str, float]:
        """Real-time factor per CPU second of each measured level."""
        return {m.fidelity: m.cpu_rtf for m in self.levels}

    def measured(self) -> str:
        """
        Return each level's figures, for example ``full (imex) 1.62x per CPU s (wall 1.55x,
        96 % of a core), needs 1.30x; ...``.
        """
        parts = []
        for m in self.levels:
            if m.error:
                parts.append(f'{m.fidelity} ({m.method}) failed: {m.error}')
                continue
            parts.append(f'{m.fidelity} ({m.method}) {m.cpu_rtf:.2f}x per CPU s (wall '
                         f'{m.rtf:.2f}x, {100.0 * m.share:.0f} % of a core), needs '
                         f'{self.required[m.fidelity]:.2f}x')
        return '; '.join(parts)

    def basis(self) -> str:
        """Return what the requirement is made of (headroom, node CPU, cores)."""
        return (f'headroom {self.headroom:g} over real time, {self.overhead_cpu:.3f} CPU s '
                f'per simulated s for publishing and recording, {self.cores:g} core'
                f'{"s" if self.cores != 1 else ""}')

    def reason(self) -> str:
        """
        Say which level was chosen and why the more faithful ones were not, in one sentence.
        """
        why = []
        for m in self.levels:
            if m.fidelity == self.fidelity:
                break
            if m.error:
                why.append(f'{m.fidelity} rejected: its integration failed ({m.error})')
            else:
                why.append(f'{m.fidelity} rejected: {self._shortfall(m)}')
        m = self.rate(self.fidelity)
        if not self.behind:
            head = f'{self.fidelity} chosen: it keeps real time'
        elif len(self.available) == 1:
            head = (f'{self.fidelity} kept, behind real time: it is the only model of this '
                    f'bearing ({self.unsupported or "no reduced model"}), and '
                    f'{self._shortfall(m)}')
        else:
            head = (f'{self.fidelity} chosen, behind real time: no model keeps real time on '
                    f'this machine, {self.fidelity} is the fastest')
        text = '; '.join([head, *why])
        return f'{text} ({self.measured()}; {self.basis()}).'

    def _shortfall(self, m: Optional[LevelRate]) -> str:
        """Say why a measured level misses its requirement."""
        if m is None or m.error:
            return 'it could not be measured'
        required = self.required[m.fidelity]
        if not math.isfinite(required):
            return ('the publishing and recording alone need more CPU than a thread gets '
                    f'({100.0 * m.share:.0f} % of a core)')
        free = required_rtf(1.0, self.cores, self.overhead_cpu, self.headroom)
        if m.share < 0.95 and m.cpu_rtf >= free:
            return (f'it reaches {m.cpu_rtf:.2f}x real time per CPU s, enough on a free core '
                    f'({free:.2f}x), but needs {required:.2f}x with the '
                    f'{100.0 * m.share:.0f} % of a core it got (CPU contention)')
        return f'it reaches {m.cpu_rtf:.2f}x real time per CPU s, below the {required:.2f}x needed'


#: ``measure(spec, config, fidelity, block=..., decided=...)``: how :func:`choose_fidelity`
#: measures a level.
Measure = Callable[..., LevelRate]


def choose_fidelity(spec: BearingSpec, config: RunConfig, *, overhead_cpu: float = 0.0,
                    cores: Optional[float] = None, headroom: float = HEADROOM,
                    block: int = 256, measure: Measure = measure_level) -> FidelityChoice:
    """
    Return the most faithful fidelity that keeps real time, with the measurements and why.

    Levels are measured most faithful first (``measure``, default :func:`measure_level`, in
    blocks of ``block`` samples: the runner's; stopped early when clearly beyond
    :data:`CLEAR_MARGIN` of its requirement; a level within :data:`BORDERLINE` of its
    requirement twice, pooled);
    the first whose real-time factor per CPU second reaches :func:`required_rtf` (from its
    own measured share of a core, ``cores`` (default :func:`usable_cores`) and
    ``overhead_cpu``) is chosen and the rest are not measured. If none reaches it, the level
    closest to its requirement (the fastest) is chosen and the choice is ``behind``; a
    bearing with one level keeps it.

    Raises
    ------
    ModelError
        When ``headroom`` is not positive or ``overhead_cpu`` is negative.
    """
    if not (math.isfinite(headroom) and headroom > 0.0):
        raise ModelError(f'headroom={headroom!r} must be a positive number.')
    if not (math.isfinite(overhead_cpu) and overhead_cpu >= 0.0):
        raise ModelError(f'overhead_cpu={overhead_cpu!r} CPU s per simulated s must be a '
                         'number >= 0.')
    cores = usable_cores() if cores is None else float(cores)
    available = available_fidelities(spec)
    levels: list[LevelRate] = []
    required: dict[str, float] = {}
    chosen = None
    def decided(m: LevelRate) -> bool:
        need = required_rtf(m.share, cores, overhead_cpu, headroom)
        return not math.isfinite(need) or abs(m.cpu_rtf / need - 1.0) > CLEAR_MARGIN

    for level in available:
        m = measure(spec, config, level, block=block, decided=decided)
        need = required_rtf(m.share, cores, overhead_cpu, headroom)
        if not m.error and abs(m.cpu_rtf / need - 1.0) < BORDERLINE:
            m = m.pooled(measure(spec, config, level, block=block))
            need = required_rtf(m.share, cores, overhead_cpu, headroom)
        levels.append(m)
        required[level] = need
        if not m.error and m.cpu_rtf >= required[level]:
            chosen = level
            break
    if chosen is None:
        working = [m for m in levels if not m.error] or levels
        chosen = max(working, key=lambda m: m.cpu_rtf).fidelity
    return FidelityChoice(fidelity=chosen, levels=tuple(levels), required=required,
                          available=available, cores=cores, overhead_cpu=overhead_cpu,
                          headroom=headroom, unsupported=reduced_unsupported(spec))
