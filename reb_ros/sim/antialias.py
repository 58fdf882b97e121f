"""
Anti-alias filter of the published acceleration: the integrator's steps to the output rate.

The integrators take ``n_sub`` steps per output sample (16 for imex at 10240 Hz, 98 for RK4).
Sampling the acceleration at every ``n_sub``-th step, as an ideal sampler would, folds the
contact modes above the Nyquist frequency (the rings on their contacts ring at 15-50 kHz)
into the output band: the measured consequence was an envelope spectrum whose amplitudes in
the band next to the Nyquist frequency changed by 4-7 % between the steps 6.1 and 3.05 us
(the folded ring modes move with the integrator's own frequency error, (omega h)^2 / 24),
while the same runs agreed within 1 % below 2 kHz. A real accelerometer channel band-limits
before it samples; so does this one.

:class:`DecimatingFilter` is a linear-phase FIR low-pass applied to the acceleration of every
step and evaluated at the output instants only (polyphase, ``scipy.signal.upfirdn``). Design
(Kaiser window, ``scipy.signal.firwin``): flat (ripple below 0.001 dB) up to
:data:`PASS_FRACTION` of the output rate, at least :data:`STOP_DB` dB down from the Nyquist
frequency on, so that nothing folds back; length ``2 D n_sub + 1`` for a delay of exactly D
output samples (:data:`DELAY_SAMPLES`), the group delay of a sigma-delta converter's
decimation filter. The acceleration of output row k is therefore the band-limited
acceleration at ``t_k - D / fs``; every other output (speeds, loads, positions) is not
filtered and not delayed. The filter starts from the first step's value held constant (no
start-up transient for a run that starts at rest).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal

#: Passband edge as a fraction of the output sample rate (flat below it).
PASS_FRACTION = 0.4
#: Stopband edge: the Nyquist frequency (nothing above it folds back).
STOP_FRACTION = 0.5
#: Minimum stopband attenuation (dB).
STOP_DB = 80.0
#: Group delay of the published acceleration, in output samples.
DELAY_SAMPLES = 26


def design(n_sub: int, delay: int = DELAY_SAMPLES) -> np.ndarray:
    """
    Return the FIR taps (length ``2 delay n_sub + 1``, unit DC gain) for ``n_sub`` steps.

    Kaiser window for :data:`STOP_DB` (beta = 0.1102 (A - 8.7), Oppenheim & Schafer eq. 7.75),
    cutoff halfway between the pass and stop edges. The length for the transition width is
    N = (A - 8) / (2.285 dw) (eq. 7.76); a ``delay`` too short for it is refused.
    """
    if n_sub < 1:
        raise ValueError(f'n_sub={n_sub!r}: at least one step per output sample is needed.')
    taps = 2 * delay * n_sub + 1
    dw = 2.0 * math.pi * (STOP_FRACTION - PASS_FRACTION) / n_sub
    need = math.ceil((STOP_DB - 8.0) / (2.285 * dw)) + 1
    if n_sub > 1 and taps < need:
        raise ValueError(f'delay={delay!r} samples gives {taps} taps; {STOP_DB:g} dB over the '
                         f'transition {PASS_FRACTION:g}-{STOP_FRACTION:g} fs needs {need}.')
    if n_sub == 1:
        return np.ones(1)
    beta = 0.1102 * (STOP_DB - 8.7)
    cutoff = 0.5 * (PASS_FRACTION + STOP_FRACTION) / n_sub     # of the step rate, x2 below
    return signal.firwin(taps, 2.0 * cutoff, window=('kaiser', beta))


class DecimatingFilter:
    """
    Streaming low-pass and decimation by ``n_sub`` of a (n_samples, n_sub, 3) step sequence.

    :meth:`process` takes one block of steps (row k: the steps from output instant k on) and
    returns the filtered value at each output instant; successive blocks continue one signal.
    """

    def __init__(self, n_sub: int, delay: int = DELAY_SAMPLES):
        self.n_sub = int(n_sub)
        self.delay = int(delay) if self.n_sub > 1 else 0
        self.taps = design(self.n_sub, delay)
        self._hist: np.ndarray | None = None       # the last len(taps) - 1 steps

    def process(self, sub: np.ndarray) -> np.ndarray:
        """Return the (n_samples, 3) filtered acceleration at the block's output instants."""
        n, m, width = sub.shape
        if m != self.n_sub:
            raise ValueError(f'The block has {m} steps per sample; the filter was designed '
                             f'for {self.n_sub}.')
        if n == 0:
            return np.zeros((0, width))
        x = sub.reshape(n * m, width)
        if self.n_sub == 1:
            return x.copy()
        keep = self.taps.size - 1                   # = 2 delay n_sub
        if self._hist is None:
            self._hist = np.repeat(x[:1], keep, axis=0)
        xx = np.concatenate([self._hist, x])
        self._hist = xx[-keep:].copy()
        # Full convolution y[j] = sum_i c_i xx[j - i]; output instant k is xx index keep + k m,
        # i.e. decimated output 2 delay + k.
        y = signal.upfirdn(self.taps, xx, up=1, down=m, axis=0)
        start = keep // m
        return y[start:start + n]

    def describe(self, sample_rate: float) -> str:
        """Return the one-line description bags carry (``reb.acceleration_filter``)."""
        if self.n_sub == 1:
            return 'none: one step per sample, the acceleration is sampled'
        return (f'FIR low-pass from every step: flat to {PASS_FRACTION * sample_rate:g} Hz, '
                f'-{STOP_DB:g} dB from {STOP_FRACTION * sample_rate:g} Hz, {self.taps.size} '
                f'taps over {self.n_sub} steps per sample, delay {self.delay} samples '
                f'({self.delay / sample_rate:.6g} s)')
