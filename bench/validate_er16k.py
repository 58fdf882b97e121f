"""
Print the paper-4.1 validation numbers of the model (ER16K, 200 rpm, 1600 N, 3 s per case).

Usage: ``.venv/bin/python bench/validate_er16k.py [--duration 3]``. Expected frequencies come
from the model's own geometry (pitch diameter from its raceways).
"""

import argparse
import json
import math

import numpy as np

from reb_ros.analysis import Record, analyze
from reb_ros.analysis.envelope import envelope_spectrum
from reb_ros.model.build import Defect
from reb_ros.sim.simulator import RunConfig, Simulator
from reb_ros.spec import fault_frequencies, load_spec


def run(spec, defects, duration):
    sim = Simulator(spec, RunConfig(defects=tuple(defects)))
    return Record.from_blocks(
        [sim.advance(2048) for _ in range(int(round(duration * 10240 / 2048)))])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--duration', type=float, default=3.0)
    parser.add_argument('--skip', type=float, default=0.3)
    args = parser.parse_args()
    spec = load_spec('er16k')
    omega = 200 * math.pi / 30
    ff = fault_frequencies(spec, omega)
    expected = {'bpfo': ff.bpfo_hz, 'bpfi': ff.bpfi_hz, 'bsf2': ff.bsf2_hz, 'shaft': ff.shaft_hz}
    cases = {'healthy': [], 'outer': [Defect('outer', 0.0847, 0.13e-3)],
             'inner': [Defect('inner', 0.0847, 0.13e-3)]}
    data = {k: run(spec, v, args.duration) for k, v in cases.items()}
    result = {}
    band = None
    for name, d in data.items():
        rep = analyze(d, expected, skip=args.skip)
        if name == 'outer':
            band = rep.band
        result[name] = {
            'cage_rad_s': rep.cage_speed_mean,
            'cage_vs_kinematic_pct': 100 * (rep.cage_speed_mean / (2 * math.pi * ff.ftf_hz) - 1),
            'bpfo_hz': rep.estimated_hz['bpfo'], 'bpfo_detected': rep.detected['bpfo'],
            'bpfi_hz': rep.estimated_hz['bpfi'], 'bpfi_detected': rep.detected['bpfi'],
            'rms_y': rep.vibration_rms[1]}
    for name, d in data.items():
        sel = d.vibration_t >= args.skip
        f, env, _ = envelope_spectrum(d.vibration[sel, 1], 10240.0, band=band)
        for fam in ('bpfo', 'bpfi'):
            f0 = expected[fam]
            result[name][f'{fam}_env_amp'] = float(
                max(env[np.abs(f - k * f0) < 0.02 * k * f0].max() for k in (1, 2, 3)))
    print(f'expected (own geometry): BPFO {ff.bpfo_hz:.4f} Hz, BPFI {ff.bpfi_hz:.4f} Hz, '
          f'cage {2 * math.pi * ff.ftf_hz:.4f} rad/s')
    for name, r in result.items():
        print(f'{name:8s} cage {r["cage_rad_s"]:.4f} rad/s ({r["cage_vs_kinematic_pct"]:+.3f} %)  '
              f'BPFO {r["bpfo_hz"]:.4f} Hz det={r["bpfo_detected"]}  '
              f'BPFI {r["bpfi_hz"]:.4f} Hz det={r["bpfi_detected"]}  RMS_y {r["rms_y"]:.2f}')
    print(f'BPFO envelope amplitude outer/healthy = '
          f'{result["outer"]["bpfo_env_amp"] / result["healthy"]["bpfo_env_amp"]:.1f}; '
          f'BPFI inner/healthy = '
          f'{result["inner"]["bpfi_env_amp"] / result["healthy"]["bpfi_env_amp"]:.1f}')
    print(json.dumps(result, default=float))


if __name__ == '__main__':
    main()
