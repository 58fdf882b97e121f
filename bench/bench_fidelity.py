"""
Compare the reduced fidelity with the full model in one run (ER16K, 200 rpm, 1600 N).

Prints, per fidelity and damage case: real-time factor, mean cage speed, the fault-frequency
estimate, vibration RMS, octave-band PSD levels and the envelope amplitude of the first three
fault harmonics (same demodulation band for both fidelities), then the differences.
Usage: ``.venv/bin/python bench/bench_fidelity.py [--duration 3] [--json]``.
"""

import argparse
import json
import math
import time

import numpy as np

from reb_ros.analysis import Record, analyze
from reb_ros.analysis.envelope import envelope_spectrum
from reb_ros.model.build import Defect
from reb_ros.sim.simulator import RunConfig, Simulator
from reb_ros.spec import fault_frequencies, load_spec


def run(spec, defects, fidelity, duration):
    sim = Simulator(spec, RunConfig(defects=tuple(defects), fidelity=fidelity))
    sim.advance(2)
    start = time.perf_counter()
    blocks = [sim.advance(2048) for _ in range(int(round(duration * 10240 / 2048)))]
    wall = time.perf_counter() - start
    return Record.from_blocks(blocks), len(blocks) * 2048 / 10240.0 / wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--duration', type=float, default=3.0)
    parser.add_argument('--skip', type=float, default=0.3)
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args()
    spec = load_spec('er16k')
    ff = fault_frequencies(spec, 200 * math.pi / 30)
    expected = {'bpfo': ff.bpfo_hz, 'bpfi': ff.bpfi_hz, 'bsf2': ff.bsf2_hz, 'shaft': ff.shaft_hz}
    cases = {'outer': ('bpfo', [Defect('outer', 0.0847, 0.13e-3)]),
             'inner': ('bpfi', [Defect('inner', 0.0847, 0.13e-3)])}
    result = {}
    for case, (fam, defects) in cases.items():
        runs = {fid: run(spec, defects, fid, args.duration) for fid in ('full', 'reduced')}
        data = {fid: r[0] for fid, r in runs.items()}
        rep_full = analyze(data['full'], expected, skip=args.skip)
        for fid, d in data.items():
            rep = analyze(d, expected, skip=args.skip)
            sel = d.vibration_t >= args.skip
            f, env, _ = envelope_spectrum(d.vibration[sel, 1], 10240.0, band=rep_full.band)
            f0 = expected[fam]
            amps = [float(env[np.abs(f - k * f0) < 0.02 * k * f0].max()) for k in (1, 2, 3)]
            result[f'{case}/{fid}'] = {
                'rtf': runs[fid][1], 'cage_rad_s': rep.cage_speed_mean,
                f'{fam}_hz': rep.estimated_hz[fam], f'{fam}_detected': rep.detected[fam],
                'rms_y': rep.vibration_rms[1], 'psd_db': rep.psd_band_db, 'env_amp': amps}
    for case, (fam, _) in cases.items():
        a, b = result[f'{case}/full'], result[f'{case}/reduced']
        print(f'{case}: RTF full {a["rtf"]:.3f} reduced {b["rtf"]:.2f}; cage full '
              f'{a["cage_rad_s"]:.4f} reduced {b["cage_rad_s"]:.4f} rad/s '
              f'({100 * (b["cage_rad_s"] / a["cage_rad_s"] - 1):+.3f} %); {fam} full '
              f'{a[f"{fam}_hz"]:.4f} reduced {b[f"{fam}_hz"]:.4f} Hz, detected '
              f'{a[f"{fam}_detected"]}/{b[f"{fam}_detected"]}; RMS_y {a["rms_y"]:.2f} / '
              f'{b["rms_y"]:.2f} m/s^2')
        diff = {k: round(b['psd_db'][k] - a['psd_db'][k], 1) for k in a['psd_db']}
        print(f'  PSD reduced - full (dB) by octave: {diff}')
        ratio = [round(y / x, 2) for x, y in zip(a['env_amp'], b['env_amp'])]
        print(f'  envelope amplitude reduced / full at {fam} x1, x2, x3: {ratio}')
    if args.json:
        print(json.dumps(result, default=float))


if __name__ == '__main__':
    main()
