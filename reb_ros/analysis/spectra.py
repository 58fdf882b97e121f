"""
Amplitude spectra, power spectral densities and band levels of vibration records.

All inputs are SI (signal in its own unit, e.g. m/s^2; sample rate ``fs`` in Hz) and all
frequencies are in Hz.
"""

from __future__ import annotations

import numpy as np
from scipy import fft as sp_fft
from scipy import signal

from reb_ros.errors import RebError


class AnalysisError(RebError):
    """A record cannot be analysed (too short, non-finite, inconsistent arguments)."""


def _as_record(x: np.ndarray, name: str = 'x', min_len: int = 2) -> np.ndarray:
    """
    Return ``x`` as a finite 1-D float64 array or raise :class:`AnalysisError`.

    Parameters
    ----------
    x : array_like (n,)
        The record.
    name : str
        Name used in the error message.
    min_len : int
        Smallest accepted length.

    Returns
    -------
    ndarray (n,)
        The record as float64.
    """
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim != 1:
        msg = f'The record {name!r} has shape {arr.shape}; a 1-D array is required.'
        raise AnalysisError(msg) from None
    if arr.size < min_len:
        msg = f'The record {name!r} has {arr.size} samples; at least {min_len} are required.'
        raise AnalysisError(msg) from None
    if not np.all(np.isfinite(arr)):
        msg = f'The record {name!r} contains non-finite values; they cannot be analysed.'
        raise AnalysisError(msg) from None
    return arr


def _check_fs(fs: float) -> float:
    fs = float(fs)
    if not (np.isfinite(fs) and fs > 0.0):
        msg = f'The sample rate fs = {fs!r} Hz is invalid; it must be a positive finite number.'
        raise AnalysisError(msg) from None
    return fs


def amplitude_spectrum(
    x: np.ndarray, fs: float, window: str = 'hann', nfft: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """
    Single-sided amplitude spectrum, amplitude-correct for a sine.

    A sine ``a * sin(2 pi f t)`` whose frequency lies on a bin gives ``A = a`` at that bin
    (the window's coherent gain ``sum(w)`` is divided out, and the energy of the negative
    frequencies is folded onto the positive ones). Zero padding (``nfft > len(x)``)
    interpolates the spectrum between bins without changing that normalisation, which is what
    the peak estimators of :mod:`reb_ros.analysis.peaks` rely on.

    Parameters
    ----------
    x : array_like (n,)
        Signal, any unit.
    fs : float
        Sample rate (Hz).
    window : str
        Window name understood by :func:`scipy.signal.get_window` (periodic form).
    nfft : int, optional
        FFT length, at least ``n``; default ``n`` (no zero padding).

    Returns
    -------
    f : ndarray (nfft // 2 + 1,)
        Frequencies (Hz).
    A : ndarray (nfft // 2 + 1,)
        Amplitude (unit of ``x``, peak, not RMS).
    """
    x = _as_record(x)
    fs = _check_fs(fs)
    n = x.size
    if nfft is None:
        nfft = n
    nfft = int(nfft)
    if nfft < n:
        msg = f'The FFT length nfft = {nfft} is shorter than the record ({n} samples).'
        raise AnalysisError(msg) from None
    w = signal.get_window(window, n, fftbins=True)
    spec = sp_fft.rfft(x * w, n=nfft)
    amp = np.abs(spec) / np.sum(w)
    # Fold negative frequencies: every bin but DC (and Nyquist for even nfft) doubles.
    if nfft % 2 == 0:
        amp[1:-1] *= 2.0
    else:
        amp[1:] *= 2.0
    f = sp_fft.rfftfreq(nfft, d=1.0 / fs)
    return f, amp


def welch_psd(
    x: np.ndarray, fs: float, nperseg: int = 4096, window: str = 'hann',
) -> tuple[np.ndarray, np.ndarray]:
    """
    One-sided power spectral density by Welch's method (:func:`scipy.signal.welch`).

    Parameters
    ----------
    x : array_like (n,)
        Signal, any unit U.
    fs : float
        Sample rate (Hz).
    nperseg : int
        Segment length; clipped to ``n``. Segments overlap by half, linear detrend per segment.
    window : str
        Window name.

    Returns
    -------
    f : ndarray (m,)
        Frequencies (Hz).
    psd : ndarray (m,)
        Power spectral density (U^2/Hz); ``sum(psd) * df`` is the variance of ``x``.
    """
    x = _as_record(x)
    fs = _check_fs(fs)
    nperseg = int(min(max(int(nperseg), 8), x.size))
    f, psd = signal.welch(x, fs=fs, window=window, nperseg=nperseg, detrend='linear',
                          scaling='density')
    return f, psd


def band_level_db(
    f: np.ndarray, psd: np.ndarray, f_lo: float, f_hi: float, ref: float = 1.0,
) -> float:
    """
    Level of the power in a frequency band, ``10 log10(P / ref^2)`` dB.

    ``P`` is the PSD integrated over ``f_lo <= f < f_hi`` (rectangle rule on the bins, so the
    bands of a partition add up to the total power).

    Parameters
    ----------
    f : ndarray (m,)
        Uniformly spaced frequencies (Hz).
    psd : ndarray (m,)
        Power spectral density (U^2/Hz).
    f_lo, f_hi : float
        Band edges (Hz), ``f_lo < f_hi``.
    ref : float
        Reference amplitude (U); the default 1 gives dB re 1 U^2 (for an acceleration,
        dB re 1 (m/s^2)^2).

    Returns
    -------
    float
        Band level (dB); ``-inf`` for a band of zero power.
    """
    f = np.asarray(f, dtype=np.float64)
    psd = np.asarray(psd, dtype=np.float64)
    if f.shape != psd.shape or f.ndim != 1 or f.size < 2:
        msg = (f'The frequency array (shape {f.shape}) and the PSD (shape {psd.shape}) must be '
               'equal-length 1-D arrays of at least 2 points.')
        raise AnalysisError(msg) from None
    if not f_lo < f_hi:
        msg = f'The band [{f_lo!r}, {f_hi!r}] Hz is empty; f_lo must be below f_hi.'
        raise AnalysisError(msg) from None
    df = f[1] - f[0]
    sel = (f >= f_lo) & (f < f_hi)
    if not np.any(sel):
        msg = (f'The band [{f_lo!r}, {f_hi!r}] Hz holds no frequency bin of the spectrum '
               f'({f[0]:g}..{f[-1]:g} Hz, spacing {df:g} Hz).')
        raise AnalysisError(msg) from None
    power = float(np.sum(psd[sel]) * df)
    with np.errstate(divide='ignore'):
        return float(10.0 * np.log10(power / ref**2))
