"""
Envelope spectrum (demodulation) with an automatic choice of the demodulation band.

A localised defect (spall) makes a train of impacts at the fault frequency; each impact rings
the structural resonances (for the ER16K model the ring mode near 2.6 kHz, most energy in
2-3.5 kHz). The fault frequency shows weakly in the raw spectrum but clearly in the spectrum
of the envelope of the signal band-passed around the resonance (Randall & Antoni, "Rolling
element bearing diagnostics - a tutorial", MSSP 25 (2011) 485-520).

Choice of the band ("kurtogram-lite")
-------------------------------------
The band is the candidate with the highest kurtosis of its complex envelope,

    K = <|c|^4> / <|c|^2>^2 - 2,

which is 0 for Gaussian noise whatever the band and grows with impulsiveness: the spectral
kurtosis idea of J. Antoni, "The spectral kurtosis: a useful tool for characterising
non-stationary signals", MSSP 20 (2006) 282-307, and the kurtogram of J. Antoni, "Fast
computation of the kurtogram for the detection of transient faults", MSSP 21 (2007) 108-124.
Candidates: widths 250, 500, 1000 and 2000 Hz (linear, as in the fast kurtogram; about 1/4 to
1 octave at the 2-3.5 kHz ring resonance), each slid in steps of half its width between
``f_min`` = 500 Hz and ``f_max`` = 0.45 fs. The complex envelope of each candidate is computed
once in the frequency domain: the record's FFT is weighted by the squared magnitude response
of the same order-4 Butterworth band-pass that :func:`envelope_spectrum` applies forwards and
backwards (so the weighting equals the zero-phase filter, up to edge effects), shifted to
base band and inverse-transformed at a reduced rate. Wide bands are favoured only if the
impulses stay impulsive in them: too wide a band adds noise, too narrow a band smears the
impacts over more than one period; both lower K.
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np
from scipy import fft as sp_fft
from scipy import signal

from reb_ros.analysis.spectra import AnalysisError, _as_record, _check_fs, amplitude_spectrum

#: Candidate band widths (Hz) of the automatic band choice.
DEFAULT_WIDTHS = (250.0, 500.0, 1000.0, 2000.0)
#: Lowest frequency (Hz) of a candidate band.
DEFAULT_F_MIN = 500.0
#: Highest frequency of a candidate band, as a fraction of the sample rate.
DEFAULT_F_MAX_FRACTION = 0.45
#: Largest FFT length of an envelope spectrum (memory bound for very long records).
MAX_NFFT = 2**24


class BandChoice(NamedTuple):
    """The demodulation band chosen by :func:`select_band`."""

    f_lo: float       # lower edge (Hz)
    f_hi: float       # upper edge (Hz)
    kurtosis: float   # K of the complex envelope in this band (0 for Gaussian noise)


def _bandpass_sos(fs: float, f_lo: float, f_hi: float, order: int) -> np.ndarray:
    nyq = 0.5 * fs
    if not (0.0 < f_lo < f_hi < nyq):
        msg = (f'The band [{f_lo!r}, {f_hi!r}] Hz is invalid for a sample rate of {fs!r} Hz; '
               f'it needs 0 < f_lo < f_hi < {nyq!r} Hz.')
        raise AnalysisError(msg) from None
    return signal.butter(order, [f_lo, f_hi], btype='bandpass', fs=fs, output='sos')


def candidate_bands(
    fs: float,
    f_min: float = DEFAULT_F_MIN,
    f_max: float | None = None,
    widths: Sequence[float] = DEFAULT_WIDTHS,
) -> list[tuple[float, float]]:
    """
    Candidate demodulation bands of the automatic band choice.

    Parameters
    ----------
    fs : float
        Sample rate (Hz).
    f_min : float
        Lowest band edge (Hz).
    f_max : float, optional
        Highest band edge (Hz); default ``0.45 * fs``.
    widths : sequence of float
        Band widths (Hz); each is slid in steps of half its width.

    Returns
    -------
    list of (f_lo, f_hi)
        The bands (Hz). If no width fits, the single band ``(f_min, f_max)``.
    """
    fs = _check_fs(fs)
    if f_max is None:
        f_max = DEFAULT_F_MAX_FRACTION * fs
    f_max = min(float(f_max), DEFAULT_F_MAX_FRACTION * fs)
    if not f_min < f_max:
        msg = (f'No demodulation band fits between f_min = {f_min!r} Hz and f_max = {f_max!r} '
               f'Hz at a sample rate of {fs!r} Hz; f_min must be below 0.45 fs.')
        raise AnalysisError(msg) from None
    bands: list[tuple[float, float]] = []
    for width in widths:
        width = float(width)
        if width <= 0.0 or width > f_max - f_min:
            continue
        lo = float(f_min)
        while lo + width <= f_max + 1e-9:
            bands.append((lo, lo + width))
            lo += 0.5 * width
    if not bands:
        bands.append((float(f_min), float(f_max)))
    return bands


def _envelope_kurtosis(spec: np.ndarray, freqs: np.ndarray, fs: float, f_lo: float,
                       f_hi: float, order: int) -> float:
    """Kurtosis of the complex envelope of one band, from the record's one-sided FFT."""
    sos = _bandpass_sos(fs, f_lo, f_hi, order)
    width = f_hi - f_lo
    # Beyond one band width outside the edges the squared order-4 response is < 1e-4.
    sel = np.nonzero((freqs >= f_lo - width) & (freqs <= f_hi + width))[0]
    if sel.size < 4:
        return float('nan')
    _, h = signal.sosfreqz(sos, worN=freqs[sel], fs=fs)
    band = spec[sel] * (np.abs(h) ** 2)
    m = sp_fft.next_fast_len(2 * sel.size)
    c = sp_fft.ifft(band, n=m)
    p2 = np.abs(c) ** 2
    mean2 = float(np.mean(p2))
    if mean2 <= 0.0:
        return float('nan')
    return float(np.mean(p2**2) / mean2**2 - 2.0)


def select_band(
    x: np.ndarray,
    fs: float,
    f_min: float = DEFAULT_F_MIN,
    f_max: float | None = None,
    widths: Sequence[float] = DEFAULT_WIDTHS,
    order: int = 4,
) -> BandChoice:
    """
    Choose the demodulation band with the highest envelope kurtosis (module docstring).

    Parameters
    ----------
    x : array_like (n,)
        Vibration record.
    fs : float
        Sample rate (Hz).
    f_min, f_max, widths
        Candidate bands, see :func:`candidate_bands`.
    order : int
        Butterworth order of the band-pass (as in :func:`envelope_spectrum`).

    Returns
    -------
    BandChoice
        Edges (Hz) and kurtosis of the chosen band.
    """
    x = _as_record(x, min_len=16)
    fs = _check_fs(fs)
    bands = candidate_bands(fs, f_min, f_max, widths)
    spec = sp_fft.rfft(x - np.mean(x))
    freqs = sp_fft.rfftfreq(x.size, d=1.0 / fs)
    best = BandChoice(bands[0][0], bands[0][1], float('-inf'))
    for lo, hi in bands:
        k = _envelope_kurtosis(spec, freqs, fs, lo, hi, order)
        if np.isfinite(k) and k > best.kurtosis:
            best = BandChoice(lo, hi, k)
    if not np.isfinite(best.kurtosis):
        msg = (f'No candidate demodulation band between {f_min!r} Hz and 0.45 fs holds signal '
               f'power (record of {x.size} samples at {fs!r} Hz).')
        raise AnalysisError(msg) from None
    return best


def band_kurtosis(
    x: np.ndarray, fs: float, band: tuple[float, float], order: int = 4,
) -> float:
    """
    Kurtosis ``K`` of the complex envelope of a record in one band (module docstring).

    The arguments are those of :func:`envelope_signal`. Returns ``K``: 0 for Gaussian noise,
    NaN if the band holds no power.
    """
    x = _as_record(x, min_len=16)
    fs = _check_fs(fs)
    spec = sp_fft.rfft(x - np.mean(x))
    freqs = sp_fft.rfftfreq(x.size, d=1.0 / fs)
    return _envelope_kurtosis(spec, freqs, fs, float(band[0]), float(band[1]), order)


def envelope_signal(
    x: np.ndarray, fs: float, band: tuple[float, float], order: int = 4,
) -> np.ndarray:
    """
    Envelope ``|hilbert(bandpass(x))|`` of a record.

    Parameters
    ----------
    x : array_like (n,)
        Record.
    fs : float
        Sample rate (Hz).
    band : (f_lo, f_hi)
        Band-pass edges (Hz); zero-phase Butterworth (``sosfiltfilt``) of the given order.
    order : int
        Butterworth order.

    Returns
    -------
    ndarray (n,)
        The envelope (unit of ``x``).
    """
    x = _as_record(x, min_len=16)
    fs = _check_fs(fs)
    sos = _bandpass_sos(fs, float(band[0]), float(band[1]), order)
    y = signal.sosfiltfilt(sos, x - np.mean(x))
    return np.abs(signal.hilbert(y))


def envelope_spectrum(
    x: np.ndarray,
    fs: float,
    band: tuple[float, float] | None = None,
    order: int = 4,
    pad: int = 8,
    window: str = 'hann',
    f_max: float | None = None,
) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """
    Amplitude spectrum of the envelope of the band-passed record.

    Parameters
    ----------
    x : array_like (n,)
        Vibration record.
    fs : float
        Sample rate (Hz).
    band : (f_lo, f_hi), optional
        Demodulation band (Hz); default chosen by :func:`select_band`.
    order : int
        Butterworth order of the zero-phase band-pass.
    pad : int
        Zero-padding factor: the FFT length is at least ``pad * n`` (capped at 2**24), which
        interpolates the spectrum finely enough for the peak estimators of
        :mod:`reb_ros.analysis.peaks`.
    window : str
        Window of the amplitude spectrum.
    f_max : float, optional
        Keep only frequencies up to ``f_max`` (Hz); default all up to fs / 2.

    Returns
    -------
    f : ndarray (m,)
        Frequencies (Hz).
    E : ndarray (m,)
        Envelope amplitude spectrum (unit of ``x``), the envelope's mean removed.
    band : (f_lo, f_hi)
        The band used (Hz).
    """
    x = _as_record(x, min_len=16)
    fs = _check_fs(fs)
    if band is None:
        choice = select_band(x, fs, order=order)
        band = (choice.f_lo, choice.f_hi)
    band = (float(band[0]), float(band[1]))
    env = envelope_signal(x, fs, band, order)
    env -= np.mean(env)
    nfft = sp_fft.next_fast_len(max(x.size, min(int(pad) * x.size, MAX_NFFT)))
    f, amp = amplitude_spectrum(env, fs, window=window, nfft=nfft)
    if f_max is not None:
        keep = f <= float(f_max)
        f, amp = f[keep], amp[keep]
    return f, amp, band
