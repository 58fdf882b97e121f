"""
Speed-up of ``reb sweep`` with 2 Dask workers against 1, from one run.

The sweep: er16k at 200 rpm, damage healthy / outer / inner / ball0 (the paper's spall
sizes) x seeds 0 and 1 (1 % speed fluctuation, 2 % load noise, random defect position):
8 cases of ``--duration`` s (default 8: with the imex integrator a case of 0.5 s takes about
0.5 s, so shorter cases mostly time the cluster's start) at ``--fidelity`` (default full).
It runs first with 1 worker and then with 2 (each on its own LocalCluster on 127.0.0.1, one
thread per worker, into its own temporary directory), after a 1-case warm-up sweep that
fills numba's on-disk cache (``NUMBA_CACHE_DIR``), so that neither timed run compiles. Wall
times include starting the cluster (each worker loads the compiled kernels from the cache).

Run: ``.venv/bin/python bench/bench_sweep.py`` or
``PYTHONPATH=. NUMBA_CACHE_DIR=/tmp/nbsweep /tmp/dev4/bin/python bench/bench_sweep.py``.
It prints one line per run, the ratio and a JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time

from reb_ros.sweep import expand_sweep, run_sweep

W = 0.0847
H = 0.13e-3


def sweep(duration: float, fidelity: str) -> dict:
    """Return the sweep document of the benchmark."""
    return {
        'defaults': {'duration': duration, 'fidelity': fidelity, 'speed_fluctuation': 0.01,
                     'load_noise': 0.02, 'random_position': True},
        'grid': {'damage': ['healthy', {'site': 'outer', 'width': W, 'depth': H},
                            {'site': 'inner', 'width': W, 'depth': H},
                            {'site': 'ball0', 'width': W, 'depth': H}],
                 'seed': [0, 1]},
    }


def timed(cases: list[dict], workers: int) -> tuple[float, float]:
    """Run the cases on a fresh cluster of ``workers``; return (wall s, sum of case wall s)."""
    with tempfile.TemporaryDirectory(prefix='bench_sweep_') as tmp:
        t0 = time.monotonic()
        rows = run_sweep(cases, tmp, workers=workers, progress=False)
        wall = time.monotonic() - t0
    bad = [r for r in rows if r['status'] != 'ok']
    if bad:
        raise SystemExit(f'bench_sweep: {len(bad)} cases failed: {bad[0]["error"]}')
    return wall, sum(r['wall_s'] for r in rows)


def main() -> None:
    """Run the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--duration', type=float, default=8.0)
    ap.add_argument('--fidelity', default='full', choices=('full', 'reduced'))
    args = ap.parse_args()
    cases = expand_sweep(sweep(args.duration, args.fidelity))
    warm = expand_sweep({'cases': [{'duration': 0.01, 'fidelity': args.fidelity,
                                    'damage': {'site': 'outer', 'width': W, 'depth': H}}]})
    timed(warm, 1)
    result = {'cases': len(cases), 'duration_s': args.duration, 'fidelity': args.fidelity,
              'cpus': os.cpu_count(), 'machine': platform.processor() or platform.machine()}
    for n in (1, 2):
        wall, busy = timed(cases, n)
        result[f'wall_{n}w_s'] = wall
        result[f'case_sum_{n}w_s'] = busy
        print(f'{n} worker(s): {len(cases)} cases in {wall:.2f} s wall (cases {busy:.2f} s)')
    result['speedup_2w'] = result['wall_1w_s'] / result['wall_2w_s']
    print(f'speed-up 2 vs 1 workers: {result["speedup_2w"]:.2f}x')
    print(json.dumps(result))


if __name__ == '__main__':
    main()
