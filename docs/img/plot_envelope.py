"""
Draw docs/img/envelope.png: the envelope spectrum of a bag, as ``reb analyze`` computes it.

Usage: ``python docs/img/plot_envelope.py BAG docs/img/envelope.png`` (see docs/validation.md
for the bag and the date and commit of the committed image).
"""

from __future__ import annotations

import math
import sys

import matplotlib
import numpy as np
import yaml

from reb_ros.analysis import analyze, envelope_spectrum, mean_after
from reb_ros.analysis.report import AXES
from reb_ros.cli.analyze import expected_frequencies, read_data

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

SKIP_S = 0.2
COLOURS = {'bpfo': 'tab:red', 'bpfi': 'tab:blue', 'bsf2': 'tab:green'}


def main(bag: str, out: str) -> None:
    """Analyse the bag as ``reb analyze BAG`` does and plot its envelope spectrum."""
    data = read_data(bag)
    t0 = float(data.vibration_t[0])
    shaft = mean_after(data.shaft_t, data.shaft_speed, t0 + SKIP_S)
    expected = expected_frequencies(data, shaft, bag)
    report = analyze(data, expected, skip=SKIP_S, axis='y')
    t = np.asarray(data.vibration_t, dtype=float) - t0
    x = np.asarray(data.vibration, dtype=float)[t >= SKIP_S, AXES.index('y')]
    fe, env, _ = envelope_spectrum(x, float(data.sample_rate), band=report.band)
    top = 4.0 * expected['bpfo'] * 1.1
    sel = fe <= top
    meta = data.metadata
    fig, ax = plt.subplots(figsize=(7.0, 3.2), layout='constrained')
    ax.plot(fe[sel], env[sel], lw=0.7, color='0.15')
    for name, colour in COLOURS.items():
        f0 = expected[name]
        state = 'detected' if report.detected.get(name) else 'not detected'
        for k in range(1, 4):
            if k * f0 <= top and math.isfinite(f0):
                ax.axvline(k * f0, color=colour, lw=0.8, ls='-' if k == 1 else '--',
                           alpha=0.7, label=f'{name.upper()} {f0:.2f} Hz ({state})'
                           if k == 1 else None)
    ax.set(xlabel='frequency (Hz)', ylabel='envelope amplitude (m/s$^2$)', xlim=(0.0, top),
           title=f'{yaml.safe_load(meta["reb.spec"])["name"]}, {meta["reb.damage"]}, '
                 f'fidelity {meta["reb.fidelity"]}: envelope, y, '
                 f'{report.band[0]:g}-{report.band[1]:g} Hz')
    ax.title.set_fontsize(8)
    ax.legend(fontsize=8, loc='upper right')
    fig.savefig(out, dpi=90)
    plt.close(fig)


if __name__ == '__main__':
    main(sys.argv[1], sys.argv[2])
