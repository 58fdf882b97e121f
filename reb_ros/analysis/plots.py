"""Diagnostic figure of an :class:`~reb_ros.analysis.report.AnalysisReport` (matplotlib, Agg)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from reb_ros.analysis.envelope import envelope_spectrum
from reb_ros.analysis.report import AXES, AnalysisReport
from reb_ros.analysis.spectra import AnalysisError, amplitude_spectrum

#: Length of the zoomed time window (s).
ZOOM = 0.5
_COLOURS = ('tab:red', 'tab:blue', 'tab:green', 'tab:purple', 'tab:orange', 'tab:brown',
            'tab:pink', 'tab:olive')


def plot_report(data: Any, report: AnalysisReport, path: str | Path) -> Path:
    """
    Draw the report's record and spectra and save them as a PNG.

    Panels: the whole vibration record (skipped start shaded) and its first 0.5 s after the
    skip; the amplitude spectrum (log scale); the envelope spectrum in the report's band with
    the expected fault frequencies and their harmonics as labelled vertical lines; the cage
    speed against time with its kinematic value.

    Parameters
    ----------
    data : object
        The data given to :func:`reb_ros.analysis.report.analyze`.
    report : AnalysisReport
        Its report (axis, skip, band and expected frequencies are taken from it).
    path : str or Path
        Output PNG file.

    Returns
    -------
    Path
        The file written.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    path = Path(path)
    fs = float(data.sample_rate)
    t = np.asarray(data.vibration_t, dtype=np.float64).reshape(-1)
    x_all = np.asarray(data.vibration, dtype=np.float64)[:, AXES.index(report.axis)]
    t_rel = t - t[0]
    keep = t_rel >= report.skip - 0.5 / fs
    x = x_all[keep]
    tx = t_rel[keep]

    fig, axd = plt.subplot_mosaic(
        [['full', 'zoom'], ['spec', 'spec'], ['env', 'env'], ['cage', 'cage']],
        figsize=(11.0, 13.0), layout='constrained')
    try:
        ax = axd['full']
        ax.plot(t_rel, x_all, lw=0.4, color='0.3')
        if report.skip > 0.0:
            ax.axvspan(0.0, report.skip, color='0.85', label=f'skipped ({report.skip:g} s)')
            ax.legend(loc='upper right', fontsize='small')
        ax.set(xlabel='time (s)', ylabel=f'acceleration {report.axis} (m/s$^2$)',
               title='Vibration, whole record')

        ax = axd['zoom']
        z = tx <= tx[0] + ZOOM
        ax.plot(tx[z], x[z], lw=0.5, color='tab:blue')
        ax.set(xlabel='time (s)', title=f'First {ZOOM:g} s after the skip')

        ax = axd['spec']
        f, amp = amplitude_spectrum(x - np.mean(x), fs)
        ax.semilogy(f[1:], np.maximum(amp[1:], 1e-300), lw=0.4, color='0.2')
        ax.axvspan(report.band[0], report.band[1], color='tab:orange', alpha=0.2,
                   label=f'envelope band {report.band[0]:g}-{report.band[1]:g} Hz')
        ax.set(xlabel='frequency (Hz)', ylabel='amplitude (m/s$^2$)',
               title='Amplitude spectrum (Hann)', xlim=(0.0, fs / 2.0))
        ax.legend(loc='upper right', fontsize='small')

        ax = axd['env']
        fe, env, _ = envelope_spectrum(x, fs, band=report.band)
        n_harm = max([h.harmonic for h in report.hits], default=3)
        positive = [v for v in report.expected_hz.values() if math.isfinite(v) and v > 0.0]
        f_top = 1.15 * n_harm * max(positive) if positive else 200.0
        f_top = min(f_top, fe[-1])
        sel = fe <= f_top
        ax.plot(fe[sel], env[sel], lw=0.6, color='0.2')
        top = float(np.max(env[sel])) if np.any(sel) else 1.0
        for i, (name, f0) in enumerate(report.expected_hz.items()):
            if not (math.isfinite(f0) and f0 > 0.0):
                continue
            colour = _COLOURS[i % len(_COLOURS)]
            state = 'detected' if report.detected.get(name) else 'not detected'
            for k in range(1, n_harm + 1):
                if k * f0 > f_top:
                    break
                ax.axvline(k * f0, color=colour, lw=0.8, ls='-' if k == 1 else '--',
                           label=f'{name} {f0:.3f} Hz ({state})' if k == 1 else None)
                ax.text(k * f0, 0.99, name if k == 1 else f'{k}x{name}', color=colour,
                        fontsize=7, rotation=90, ha='right', va='top',
                        transform=ax.get_xaxis_transform())
        ax.set(xlabel='frequency (Hz)', ylabel='envelope amplitude (m/s$^2$)',
               title=f'Envelope spectrum, band {report.band[0]:g}-{report.band[1]:g} Hz',
               xlim=(0.0, f_top), ylim=(0.0, 1.5 * top if top > 0.0 else 1.0))
        if report.expected_hz:
            ax.legend(loc='center left', bbox_to_anchor=(1.01, 0.5), fontsize='small')

        ax = axd['cage']
        tc = np.asarray(data.cage_t, dtype=np.float64).reshape(-1)
        wc = np.asarray(data.cage_speed, dtype=np.float64).reshape(-1)
        if tc.size:
            ax.plot(tc - t[0], wc, lw=0.6, color='tab:blue', label='cage speed')
        if math.isfinite(report.cage_speed_expected):
            ax.axhline(report.cage_speed_expected, color='tab:red', ls='--',
                       label=f'kinematic {report.cage_speed_expected:.3f} rad/s')
        if math.isfinite(report.cage_speed_mean):
            ax.axhline(report.cage_speed_mean, color='tab:green', ls=':',
                       label=f'mean after skip {report.cage_speed_mean:.3f} rad/s')
        if report.skip > 0.0:
            ax.axvline(report.skip, color='0.6', lw=0.8)
        ax.set(xlabel='time (s)', ylabel='cage speed (rad/s)', title='Cage speed')
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc='lower right', fontsize='small')

        try:
            fig.savefig(path, format='png', dpi=100)
        except OSError as exc:
            msg = f'The plot cannot be written to {str(path)!r}: {exc.strerror or exc}.'
            raise AnalysisError(msg) from None
    finally:
        plt.close(fig)
    return path
