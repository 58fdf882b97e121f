"""
Real-time factor of ``reb simulate er16k``, healthy and with an outer-race spall, in one run.

Three simulators of the same bearing and operating point as ``reb simulate er16k`` (200 rpm,
1600 N radial, 10240 Hz output, blocks of 1024 samples) advance in turns, one block each per
round, so that a change in machine load during the run falls on all of them alike:

- ``healthy``: no defect;
- ``damaged``: ``--damage outer:width=0.0847,depth=0.13e-3`` (psi = 0.0847 rad, h = 0.13 mm);
- ``damaged+bag``: the same defect, every block also written with :class:`BagWriter` to a
  temporary bag (the writer's wall time is also measured on its own).

The two damaged runs start from the same state and run the same code, so they compute the same
trajectory; the difference of their wall times is the cost of the bag. The JIT is warmed up
first with a one-sample advance, timed separately (in this process the kernels may come from
numba's on-disk cache); a child process with an empty ``NUMBA_CACHE_DIR`` times the cold compile
(``--no-cold`` skips it).

Run: ``.venv/bin/python bench/bench_simulate.py`` or
``PYTHONPATH=. /tmp/dev/bin/python bench/bench_simulate.py``; ``--json`` prints only the JSON
line.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time

BEARING = 'er16k'
DAMAGE = 'outer:width=0.0847,depth=0.13e-3'


def _config(damage: list[str]):
    """Return the RunConfig and block size that ``reb simulate er16k [--damage ...]`` uses."""
    from reb_ros.cli import simulate
    from reb_ros.spec import load_spec

    parser = argparse.ArgumentParser()
    simulate.add_arguments(parser)
    argv = [BEARING, '--duration', '1', '--out', 'unused']
    for d in damage:
        argv += ['--damage', d]
    args = parser.parse_args(argv)
    args.spec = load_spec(BEARING)
    return simulate.run_config(args), args.block


class _Run:
    """One simulator and its accumulated wall and CPU time."""

    def __init__(self, name: str, spec, config, bag_dir: str | None) -> None:
        from reb_ros.sim.simulator import Simulator

        self.name = name
        self.sim = Simulator(spec, config)
        self.wall = 0.0
        self.cpu = 0.0
        self.write_wall = 0.0
        self.samples = 0
        self.writer = None
        if bag_dir is not None:
            from reb_ros.io import BagWriter

            t0 = time.perf_counter()
            self.writer = BagWriter(bag_dir, metadata={'reb.bench': name},
                                    z=spec.rolling_element.count)
            dt = time.perf_counter() - t0
            self.write_wall += dt
            self.wall += dt

    def step(self, n: int) -> None:
        w0, c0 = time.perf_counter(), time.process_time()
        block = self.sim.advance(n)
        if self.writer is not None:
            w1 = time.perf_counter()
            self.writer.write_block(block)
            self.write_wall += time.perf_counter() - w1
        self.wall += time.perf_counter() - w0
        self.cpu += time.process_time() - c0
        self.samples += n

    def close(self) -> None:
        if self.writer is not None:
            w0, c0 = time.perf_counter(), time.process_time()
            self.writer.close()
            dt = time.perf_counter() - w0
            self.write_wall += dt
            self.wall += dt
            self.cpu += time.process_time() - c0

    def simulated(self) -> float:
        return self.samples * self.sim.sample_dt


def _cache_stats() -> dict:
    """Numba's cache hits and misses of the two steppers (the run uses one of them)."""
    from reb_ros.kernels.imex import advance_imex
    from reb_ros.kernels.stepper import advance_rk4

    hits = misses = 0
    for kernel in (advance_imex, advance_rk4):
        stats = getattr(kernel, 'stats', None)
        if stats is not None:
            hits += int(sum(stats.cache_hits.values()))
            misses += int(sum(stats.cache_misses.values()))
    return {'cache_hits': hits, 'cache_misses': misses}


def _first_call() -> dict:
    """Time the import, ``Simulator()`` and the first ``advance(1)`` of a healthy run (s)."""
    t0 = time.perf_counter()
    from reb_ros.sim.simulator import Simulator
    from reb_ros.spec import load_spec
    t1 = time.perf_counter()
    spec = load_spec(BEARING)
    config, _ = _config([])
    t2 = time.perf_counter()
    sim = Simulator(spec, config)
    t3 = time.perf_counter()
    sim.advance(1)
    t4 = time.perf_counter()
    sim.advance(1)
    t5 = time.perf_counter()
    return {'import_s': t1 - t0, 'build_s': t3 - t2, 'first_call_s': t4 - t3,
            'second_call_s': t5 - t4, 'jit_cache': _cache_stats()}


def _cold() -> dict:
    """Run :func:`_first_call` in a child process whose numba cache is empty."""
    with tempfile.TemporaryDirectory(prefix='reb_bench_numba_') as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        proc = subprocess.run([sys.executable, os.path.abspath(__file__), '--cold-child'],
                              env=env, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        return {'error': proc.stderr.strip().splitlines()[-1:]}
    r = json.loads(proc.stdout.strip().splitlines()[-1])
    r['compile_s'] = r['build_s'] + r['first_call_s']
    return r


def measure(duration: float, cold: bool = True) -> dict:
    """Run the benchmark for ``duration`` simulated seconds per run; return the results."""
    cold_r = _cold() if cold else None
    # Warm-up: the first advance compiles the kernels (or loads them from numba's cache).
    warm = _first_call()
    import reb_ros
    from reb_ros.spec import load_spec

    spec = load_spec(BEARING)
    healthy_cfg, block = _config([])
    damaged_cfg, _ = _config([DAMAGE])

    with tempfile.TemporaryDirectory(prefix='reb_bench_') as tmp:
        runs = [_Run('healthy', spec, healthy_cfg, None),
                _Run('damaged', spec, damaged_cfg, None),
                _Run('damaged+bag', spec, damaged_cfg, os.path.join(tmp, 'bag'))]
        n_total = int(round(duration * healthy_cfg.sample_rate))
        done = 0
        while done < n_total:
            n = min(block, n_total - done)
            for r in runs:
                r.step(n)
            done += n
        for r in runs:
            r.close()
        bag_bytes = sum(os.path.getsize(os.path.join(d, f))
                        for d, _, fs in os.walk(os.path.join(tmp, 'bag')) for f in fs)

    healthy, damaged, bagged = runs
    sim_s = healthy.simulated()
    sim0 = healthy.sim

    def rtf(r: _Run) -> float:
        return r.simulated() / r.wall

    result = {
        'bench': 'bench_simulate',
        'bearing': BEARING,
        'damage': DAMAGE,
        'simulated_s': sim_s,
        'sample_rate_hz': healthy_cfg.sample_rate,
        'block': block,
        'integrator': sim0.integrator,
        'step_s': sim0.h,
        'steps_per_sample': sim0.n_sub,
        'warm_start': warm,
        'cold_start': cold_r,
        'wall_s': {r.name: r.wall for r in runs},
        'cpu_s': {r.name: r.cpu for r in runs},
        'rtf_healthy': rtf(healthy),
        'rtf_damaged': rtf(damaged),
        'rtf_damaged_bag': rtf(bagged),
        'rtf_healthy_cpu': sim_s / healthy.cpu,
        'rtf_damaged_cpu': damaged.simulated() / damaged.cpu,
        'damaged_over_healthy': healthy.wall / damaged.wall,
        # The writer's own time over the same run's simulation time: robust to machine load.
        'writer_overhead_pct': 100.0 * bagged.write_wall / (bagged.wall - bagged.write_wall),
        # The wall-time difference of the two damaged runs: what a user sees, but noisier.
        'writer_wall_diff_pct': 100.0 * (bagged.wall - damaged.wall) / damaged.wall,
        'writer_s': bagged.write_wall,
        'bag_bytes': bag_bytes,
        'us_per_step_healthy': 1e6 * healthy.wall / (healthy.samples * sim0.n_sub),
        'us_per_step_damaged': 1e6 * damaged.wall / (damaged.samples * sim0.n_sub),
        'reb_ros': os.path.dirname(reb_ros.__file__),
        'python': sys.executable,
        'machine': f'{platform.machine()} {platform.processor() or ""}'.strip(),
        'cpus': os.cpu_count(),
        'command': shlex.join([sys.executable, *sys.argv]),
    }
    return result


def table(r: dict) -> str:
    """Format the results as a small text table."""
    w, c = r['wall_s'], r['cpu_s']
    starts = []
    for label, s in (('cold (empty numba cache)', r['cold_start']),
                     ('this process', r['warm_start'])):
        if s is None:
            continue
        if 'error' in s:
            starts.append(f'{label}: failed: {s["error"]}')
            continue
        cache = s['jit_cache']
        jit = (f', numba cache {cache["cache_hits"]} hit / {cache["cache_misses"]} miss'
               if cache else '')
        starts.append(f'{label:<25} import {s["import_s"]:.2f} s, Simulator() '
                      f'{s["build_s"]:.2f} s, first advance(1) {s["first_call_s"]:.2f} s, '
                      f'second {1e3 * s["second_call_s"]:.2f} ms{jit}')
    lines = [
        f'reb simulate {r["bearing"]}: {r["simulated_s"]:g} s simulated per run, '
        f'{r["sample_rate_hz"]:g} Hz, {r["integrator"]} h = {r["step_s"]:.4e} s '
        f'({r["steps_per_sample"]} '
        f'steps/sample), blocks of {r["block"]}',
        *starts,
        '(excluded from the runs below; Simulator() includes the initial static solution)',
        '',
        f'{"run":<14}{"wall s":>9}{"cpu s":>9}{"RTF wall":>10}{"RTF cpu":>9}{"us/step":>9}',
    ]
    for name in ('healthy', 'damaged', 'damaged+bag'):
        us = 1e6 * w[name] / (r['simulated_s'] * r['sample_rate_hz'] * r['steps_per_sample'])
        lines.append(f'{name:<14}{w[name]:>9.2f}{c[name]:>9.2f}'
                     f'{r["simulated_s"] / w[name]:>10.4f}{r["simulated_s"] / c[name]:>9.4f}'
                     f'{us:>9.2f}')
    lines += [
        '',
        f'RTF healthy            {r["rtf_healthy"]:.4f}',
        f'RTF damaged            {r["rtf_damaged"]:.4f}',
        f'damaged / healthy      {r["damaged_over_healthy"]:.3f}  (RTF ratio)',
        f'writer overhead        {r["writer_overhead_pct"]:.1f} %  (BagWriter calls '
        f'{r["writer_s"]:.2f} s over the run\'s simulation time; bag '
        f'{r["bag_bytes"] / 1e6:.2f} MB)',
        f'  damaged+bag vs damaged wall {r["writer_wall_diff_pct"]:+.1f} %  (includes machine '
        'noise)',
    ]
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table and a JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--duration', type=float, default=0.5,
                        help='simulated seconds per run (default 0.5)')
    parser.add_argument('--json', action='store_true', help='print only the JSON line')
    parser.add_argument('--no-cold', action='store_true',
                        help='skip the cold-compile child process (about 10 s)')
    parser.add_argument('--cold-child', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.cold_child:
        print(json.dumps(_first_call()))
        return 0
    if not args.duration > 0:
        parser.error(f'--duration={args.duration!r} must be positive.')
    result = measure(args.duration, cold=not args.no_cold)
    if not args.json:
        print(table(result))
    print(json.dumps(result, sort_keys=True))
    return 0


if __name__ == '__main__':
    sys.exit(main())
