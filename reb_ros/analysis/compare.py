"""
Statistical accuracy of one run against a reference run of the same model.

The model is chaotic (rattling balls and cage): two runs with different integrators or steps
do not agree sample by sample, only in their statistics. :func:`compare_records` gathers the
statistics a user of the vibration sees and compares them:

- mean cage speed after the skip (relative difference);
- octave-band PSD levels (the bands of :func:`reb_ros.analysis.report.octave_bands`), the
  difference in dB per band and the largest absolute difference;
- the envelope spectrum of the fault family: frequency and amplitude of the peaks at its
  1st..3rd harmonics (relative differences). Both records are demodulated in the SAME band,
  the one :func:`reb_ros.analysis.analyze` chooses for the reference, so that a different
  band choice does not pass for a different amplitude. Frequencies come from the whole
  record's spectrum (finest resolution); amplitudes from the mean of the envelope spectra of
  consecutive segments (``segment`` s each, when the record holds two or more), because the
  amplitude of one line of one chaotic record scatters by tens of per cent between two
  converged runs (measured: docs/integrators.md). Each amplitude comes with the 95 % confidence half-width
  of its relative difference, from the scatter of the per-segment peak values (the peak of
  the mean spectrum is a linear function of the segments' spectra at its own bin and
  parabolic offset, so its standard error is that of a mean of segment values; segments of
  1 s are far longer than the model's 30 ms decorrelation time, but for long records the
  error is taken from batch means of consecutive segments all the same, see
  :func:`_batch_se`);
- vibration RMS about the mean (relative difference), reported only.

:meth:`Comparison.meets` checks the figures against :class:`Targets` (default: envelope
peaks within 1 % in frequency and amplitude, PSD band levels within 1 dB in the bands above
30 Hz, mean cage speed within 0.1 %). An amplitude with a confidence interval meets its
target only when the whole interval (difference +- half-width) lies within it: a difference
that short records cannot resolve is reported as not resolved, not as met.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any

import numpy as np
from scipy import stats

from reb_ros.analysis.envelope import envelope_spectrum
from reb_ros.analysis.report import AXES, analyze
from reb_ros.analysis.spectra import AnalysisError

#: Harmonics of the fault family whose envelope peaks are compared.
HARMONICS = (1, 2, 3)
#: Default relative half-width of the envelope peak search window around k * f_expected.
PEAK_WINDOW = 0.03
#: Fewest spectrum bins across the narrowest (k = 1) search window: the envelope spectrum is
#: zero-padded at least this finely (more than its default 8x for short records).
MIN_WINDOW_BINS = 16
#: Batches of the amplitude's standard error for long records (see :func:`_batch_se`).
MAX_BATCHES = 30


@dataclass(frozen=True)
class Targets:
    """
    Accuracy targets of :meth:`Comparison.meets`.

    Attributes
    ----------
    peak_freq_rel, peak_amp_rel : float
        Largest |relative difference| of the envelope peak frequencies and amplitudes.
    psd_db : float
        Largest |difference| (dB) of an octave-band PSD level.
    psd_min_hz : float
        Only bands whose lower edge is at or above this frequency (Hz) count.
    cage_rel : float
        Largest |relative difference| of the mean cage speed.
    """

    peak_freq_rel: float = 0.01
    peak_amp_rel: float = 0.01
    psd_db: float = 1.0
    psd_min_hz: float = 30.0
    cage_rel: float = 0.001


@dataclass(frozen=True)
class Comparison:
    """
    Result of :func:`compare_records`: a test run against a reference run.

    Relative differences are ``test / ref - 1``; dB differences ``test - ref``. NaN where a
    figure could not be computed (e.g. no local maximum in a peak's search window).

    Attributes
    ----------
    family : str
        Fault family of the envelope peaks (``bpfo``, ``bpfi``, ...).
    expected_hz : float
        Its expected frequency (Hz), the centre of the peak search windows.
    band : (float, float)
        Demodulation band (Hz) of both envelope spectra: the reference's.
    cage_test, cage_ref, cage_rel : float
        Mean cage speeds (rad/s) and their relative difference.
    rms_test, rms_ref, rms_rel : float
        Vibration RMS about the mean of the analysed axis (m/s^2) and the relative difference.
    psd_test_db, psd_ref_db, psd_diff_db : dict of str to float
        Octave-band levels (dB re 1 (m/s^2)^2) keyed ``'lo-hi'`` (Hz), and their differences.
    band_lo_hz : dict of str to float
        The lower edge (Hz) of each band key.
    peak_hz_test, peak_hz_ref, peak_hz_rel : tuple of float
        Envelope peak frequencies (Hz) at the harmonics :data:`HARMONICS`, relative differences.
    peak_amp_test, peak_amp_ref, peak_amp_rel : tuple of float
        Envelope peak amplitudes (m/s^2) at those harmonics, relative differences.
    peak_amp_ci95 : tuple of float
        95 % confidence half-width of each ``peak_amp_rel`` (Student t on the per-segment
        scatter of both records, by batch means beyond 60 segments, first-order propagation
        through the ratio); NaN where a record has fewer than two segments.
    n_segments : (int, int)
        Segments averaged in the test and the reference record (0: the whole record).
    """

    family: str
    expected_hz: float
    band: tuple[float, float]
    cage_test: float
    cage_ref: float
    cage_rel: float
    rms_test: float
    rms_ref: float
    rms_rel: float
    psd_test_db: dict[str, float] = field(default_factory=dict)
    psd_ref_db: dict[str, float] = field(default_factory=dict)
    psd_diff_db: dict[str, float] = field(default_factory=dict)
    band_lo_hz: dict[str, float] = field(default_factory=dict)
    peak_hz_test: tuple[float, ...] = ()
    peak_hz_ref: tuple[float, ...] = ()
    peak_hz_rel: tuple[float, ...] = ()
    peak_amp_test: tuple[float, ...] = ()
    peak_amp_ref: tuple[float, ...] = ()
    peak_amp_rel: tuple[float, ...] = ()
    peak_amp_ci95: tuple[float, ...] = ()
    n_segments: tuple[int, int] = (0, 0)

    def psd_max_abs_db(self, min_hz: float = 0.0) -> float:
        """Return the largest |dB difference| of the bands from ``min_hz`` up (NaN if one is)."""
        vals = [d for k, d in self.psd_diff_db.items() if self.band_lo_hz[k] >= min_hz]
        if not vals:
            return float('nan')
        if not all(math.isfinite(v) for v in vals):
            return float('nan')
        return float(max(abs(v) for v in vals))

    def failures(self, targets: Targets | None = None) -> list[str]:
        """
        Return why the test run misses the targets (empty when it meets them).

        A figure that is NaN (not computable) counts as missed.
        """
        t = targets or Targets()
        out = []

        def check(name: str, value: float, limit: float, unit: str) -> None:
            if not math.isfinite(value):
                out.append(f'{name}: not computable')
            elif abs(value) > limit:
                out.append(f'{name}: {value:+.4g} {unit} exceeds +-{limit:g} {unit}')

        check('cage speed', 100.0 * self.cage_rel, 100.0 * t.cage_rel, '%')
        for k, d in self.psd_diff_db.items():
            if self.band_lo_hz[k] >= t.psd_min_hz:
                check(f'PSD {k} Hz', d, t.psd_db, 'dB')
        cis = self.peak_amp_ci95 or (float('nan'),) * len(self.peak_amp_rel)
        for k, fr, ar, ci in zip(HARMONICS, self.peak_hz_rel, self.peak_amp_rel, cis):
            check(f'{self.family} x{k} frequency', 100.0 * fr, 100.0 * t.peak_freq_rel, '%')
            name = f'{self.family} x{k} amplitude'
            if not (math.isfinite(ar) and math.isfinite(ci)):
                check(name, 100.0 * ar, 100.0 * t.peak_amp_rel, '%')
            elif abs(ar) - ci > t.peak_amp_rel:
                out.append(f'{name}: {100.0 * ar:+.3g} % +- {100.0 * ci:.3g} % (95 %) '
                           f'exceeds +-{100.0 * t.peak_amp_rel:g} %')
            elif abs(ar) + ci > t.peak_amp_rel:
                out.append(f'{name}: {100.0 * ar:+.3g} % +- {100.0 * ci:.3g} % (95 %) is not '
                           f'resolved within +-{100.0 * t.peak_amp_rel:g} % (longer records '
                           'needed)')
        return out

    def meets(self, targets: Targets | None = None) -> bool:
        """Whether every figure is within the targets (:meth:`failures` is empty)."""
        return not self.failures(targets)

    def to_dict(self) -> dict[str, Any]:
        """Return the figures as a JSON-able dict (non-finite numbers become ``None``)."""
        def plain(v: Any) -> Any:
            if isinstance(v, dict):
                return {str(k): plain(x) for k, x in v.items()}
            if isinstance(v, (list, tuple)):
                return [plain(x) for x in v]
            if isinstance(v, (float, np.floating)):
                return float(v) if math.isfinite(float(v)) else None
            return v

        return plain({
            'family': self.family, 'expected_hz': self.expected_hz, 'band_hz': self.band,
            'cage_test_rad_s': self.cage_test, 'cage_ref_rad_s': self.cage_ref,
            'cage_rel': self.cage_rel, 'rms_test': self.rms_test, 'rms_ref': self.rms_ref,
            'rms_rel': self.rms_rel, 'psd_test_db': self.psd_test_db,
            'psd_ref_db': self.psd_ref_db, 'psd_diff_db': self.psd_diff_db,
            'psd_max_abs_db': self.psd_max_abs_db(Targets().psd_min_hz),
            'peak_hz_test': self.peak_hz_test, 'peak_hz_ref': self.peak_hz_ref,
            'peak_hz_rel': self.peak_hz_rel, 'peak_amp_test': self.peak_amp_test,
            'peak_amp_ref': self.peak_amp_ref, 'peak_amp_rel': self.peak_amp_rel,
            'peak_amp_ci95': self.peak_amp_ci95, 'n_segments': self.n_segments,
            'meets': self.meets(), 'failures': self.failures(),
        })


def _rel(test: float, ref: float) -> float:
    if not (math.isfinite(test) and math.isfinite(ref)) or ref == 0.0:
        return float('nan')
    return test / ref - 1.0


def _axis_after(record: Any, skip: float, axis: str) -> tuple[np.ndarray, float]:
    """Return the analysed axis after the skip, selected as :func:`analyze` selects it."""
    fs = float(record.sample_rate)
    t = np.asarray(record.vibration_t, dtype=np.float64).reshape(-1)
    vib = np.asarray(record.vibration, dtype=np.float64)
    keep = t >= float(t[0]) + skip - 0.5 / fs
    return vib[keep, AXES.index(axis)], fs


def envelope_peak(f: np.ndarray, env: np.ndarray, centre: float,
                  window: float) -> tuple[float, float]:
    """
    Frequency and amplitude of the highest envelope peak within ``centre (1 +- window)``.

    The highest sample of the window is refined by a parabola through it and its two
    neighbours. Returns ``(nan, nan)`` if that sample lies on the window's edge (no local
    maximum inside: the peak, if any, is outside).
    """
    i, p = _peak_at(f, env, centre, window)
    if i < 0:
        return float('nan'), float('nan')
    df = float(f[1] - f[0])
    return float(f[i] + p * df), _peak_value(env, i, p)


def _peak_at(f: np.ndarray, env: np.ndarray, centre: float, window: float) -> tuple[int, float]:
    """Bin and parabolic offset of :func:`envelope_peak`; bin -1 if on the window's edge."""
    idx = np.nonzero(np.abs(f - centre) <= window * centre)[0]
    if idx.size < 3:
        msg = (f'The envelope spectrum has {idx.size} bins within +-{100 * window:g} % of '
               f'{centre:g} Hz; at least 3 are needed (record too short or spectrum too '
               'coarse).')
        raise AnalysisError(msg) from None
    i = int(idx[np.argmax(env[idx])])
    if i in (idx[0], idx[-1]):
        return -1, 0.0
    a, b, c = float(env[i - 1]), float(env[i]), float(env[i + 1])
    den = a - 2.0 * b + c
    return i, (0.5 * (a - c) / den if den < 0.0 else 0.0)


def _peak_value(env: np.ndarray, i: int, p: float) -> float | np.ndarray:
    """
    Return the parabola's value at offset ``p`` from bin ``i``, ``b - (a - c) p / 4``.

    Linear in the spectrum for fixed (i, p), so for a stack of spectra (last axis the
    frequency) it returns one value per spectrum, and their mean is the value of the mean
    spectrum.
    """
    e = np.asarray(env)
    v = e[..., i] - 0.25 * (e[..., i - 1] - e[..., i + 1]) * p
    return float(v) if np.ndim(v) == 0 else v


def _batches(n_seg: int) -> int:
    """Return how many batch means the standard error of ``n_seg`` segment values uses."""
    return n_seg if n_seg < 2 * MAX_BATCHES else MAX_BATCHES


def _batch_se(values: np.ndarray) -> float:
    """
    Return the standard error of the mean of per-segment values, by batch means.

    Up to ``2 MAX_BATCHES`` segments each value is its own batch (the plain standard error);
    beyond, consecutive segments are grouped into MAX_BATCHES batches of equal size (the
    remainder left out of the error only), which keeps the error right where neighbouring
    segments are correlated (a 400 s ER16K record: lag-1 correlation of 1 s segments below
    0.1, but the 3rd harmonic's error from batches of 10 s is 1.4x the plain one).
    """
    n = values.size
    nb = _batches(n)
    per = n // nb
    means = values[:nb * per].reshape(nb, per).mean(axis=1)
    return float(np.std(means, ddof=1) / math.sqrt(nb))


def _envelope(x: np.ndarray, fs: float, band: tuple[float, float], window: float,
              f0: float) -> tuple[np.ndarray, np.ndarray]:
    """Envelope spectrum, zero-padded to MIN_WINDOW_BINS bins across the k = 1 window."""
    pad = max(8, math.ceil(MIN_WINDOW_BINS * fs / (2.0 * window * f0 * x.size)))
    f, env, _ = envelope_spectrum(x, fs, band=band, pad=pad)
    return f, env


def compare_records(
    test: Any,
    ref: Any,
    expected: dict[str, float],
    skip: float,
    family: str,
    axis: str = 'y',
    window: float = PEAK_WINDOW,
    band: tuple[float, float] | None = None,
    segment: float | None = 1.0,
) -> Comparison:
    """
    Compare a run with a reference run of the same model by their statistics.

    Parameters
    ----------
    test, ref : Record
        The two runs (:class:`reb_ros.analysis.Record` or a bag's ``BagData``), same sample
        rate.
    expected : dict of str to float
        Expected frequencies (Hz), as for :func:`reb_ros.analysis.analyze`; must hold
        ``family``.
    skip : float
        Seconds dropped at the start of both records (start-up transient).
    family : str
        Fault family whose envelope peaks are compared (``bpfo``, ``bpfi`` ...).
    axis : str
        Vibration axis (``x``, ``y``, ``z``).
    window : float
        Relative half-width of the peak search window around ``k * expected[family]``.
    band : (f_lo, f_hi), optional
        Demodulation band (Hz) of both records; default the one :func:`analyze` chooses for
        the reference.
    segment : float or None
        Length (s) of the segments whose envelope spectra are averaged for the peak
        amplitudes; None (or a record shorter than two segments): the whole record.

    Returns
    -------
    Comparison
        The figures; :meth:`Comparison.meets` checks them against the targets.
    """
    if family not in expected:
        msg = (f'The fault family {family!r} is not among the expected frequencies '
               f'({", ".join(sorted(expected)) or "none"}).')
        raise AnalysisError(msg) from None
    f0 = float(expected[family])
    if not (math.isfinite(f0) and f0 > 0.0):
        msg = f'The expected frequency of {family!r} is {f0!r} Hz; it must be positive.'
        raise AnalysisError(msg) from None
    if not 0.0 < float(window) < 0.5 / max(HARMONICS):
        msg = (f'The peak window {window!r} is invalid; it must be in (0, '
               f'{0.5 / max(HARMONICS):g}) so that neighbouring harmonics stay apart.')
        raise AnalysisError(msg) from None
    if float(test.sample_rate) != float(ref.sample_rate):
        msg = (f'The records have different sample rates ({float(test.sample_rate):g} and '
               f'{float(ref.sample_rate):g} Hz); their spectra cannot be compared band by band.')
        raise AnalysisError(msg) from None
    rep_ref = analyze(ref, expected, skip=skip, axis=axis, band=band)
    rep_test = analyze(test, expected, skip=skip, axis=axis, band=rep_ref.band)
    band = rep_ref.band

    peaks, scatter, n_segs = {}, {}, {}
    for name, rec in (('test', test), ('ref', ref)):
        x, fs = _axis_after(rec, float(skip), axis)
        f, env = _envelope(x, fs, band, window, f0)
        freqs = [envelope_peak(f, env, k * f0, window)[0] for k in HARMONICS]
        n_seg = int(x.size // round(segment * fs)) if segment else 0
        stack = None
        if n_seg >= 2:
            m = x.size // n_seg
            spectra = [_envelope(x[i * m:(i + 1) * m], fs, band, window, f0)
                       for i in range(n_seg)]
            stack = np.array([e for _, e in spectra])
            f, env = spectra[0][0], stack.mean(axis=0)
        amps, ses = [], []
        for k in HARMONICS:
            i_pk, p_pk = _peak_at(f, env, k * f0, window)
            if i_pk < 0:
                amps.append(float('nan'))
                ses.append(float('nan'))
                continue
            amps.append(_peak_value(env, i_pk, p_pk))
            if stack is None:
                ses.append(float('nan'))
            else:
                ses.append(_batch_se(_peak_value(stack, i_pk, p_pk)))
        peaks[name] = list(zip(freqs, amps))
        scatter[name] = ses
        n_segs[name] = n_seg if n_seg >= 2 else 0

    keys = [k for k in rep_ref.psd_band_db if k in rep_test.psd_band_db]
    if set(keys) != set(rep_ref.psd_band_db) or set(keys) != set(rep_test.psd_band_db):
        msg = (f'The records have different PSD bands ({sorted(rep_test.psd_band_db)} and '
               f'{sorted(rep_ref.psd_band_db)}).')
        raise AnalysisError(msg) from None
    psd_diff = {k: rep_test.psd_band_db[k] - rep_ref.psd_band_db[k] for k in keys}
    band_lo = {k: float(k.split('-')[0]) for k in keys}
    i = AXES.index(axis)
    ht, at = zip(*peaks['test'])
    hr, ar = zip(*peaks['ref'])
    dof = min(_batches(n) for n in n_segs.values()) - 1
    t95 = float(stats.t.ppf(0.975, dof)) if dof >= 1 else float('nan')
    ci = []
    for a_t, a_r, s_t, s_r in zip(at, ar, scatter['test'], scatter['ref']):
        if a_t > 0.0 and a_r > 0.0:
            ci.append(t95 * (a_t / a_r) * math.hypot(s_t / a_t, s_r / a_r))
        else:
            ci.append(float('nan'))
    return Comparison(
        family=family, expected_hz=f0, band=band,
        cage_test=rep_test.cage_speed_mean, cage_ref=rep_ref.cage_speed_mean,
        cage_rel=_rel(rep_test.cage_speed_mean, rep_ref.cage_speed_mean),
        rms_test=rep_test.vibration_rms[i], rms_ref=rep_ref.vibration_rms[i],
        rms_rel=_rel(rep_test.vibration_rms[i], rep_ref.vibration_rms[i]),
        psd_test_db=dict(rep_test.psd_band_db), psd_ref_db=dict(rep_ref.psd_band_db),
        psd_diff_db=psd_diff, band_lo_hz=band_lo,
        peak_hz_test=tuple(ht), peak_hz_ref=tuple(hr),
        peak_hz_rel=tuple(_rel(a, b) for a, b in zip(ht, hr)),
        peak_amp_test=tuple(at), peak_amp_ref=tuple(ar),
        peak_amp_rel=tuple(_rel(a, b) for a, b in zip(at, ar)),
        peak_amp_ci95=tuple(ci), n_segments=(n_segs['test'], n_segs['ref']),
    )
