"""
The measurement chain of the published acceleration: what an IEPE accelerometer on a DAQ
channel makes of the body's acceleration.

Stages, in the order of the signal (spec section ``accelerometer``,
:class:`reb_ros.spec.schema.Accelerometer`):

1. **Mounted resonance** (at the integrator's step rate): the sensor is a seismic mass on a
   piezo stack, so its output follows the base acceleration through
   H(s) = w_r^2 / (s^2 + (w_r / Q) s + w_r^2), flat well below f_r, a peak of about Q at f_r
   (Harris & Piersol, *Shock and Vibration Handbook*, ch. 10, the piezoelectric accelerometer's
   transmissibility). Bilinear transform, pre-warped at f_r.
2. **AC coupling** (step rate): an IEPE channel passes no DC (no gravity, no static load),
   a first-order high-pass s / (s + w_c), -3 dB at ``highpass_frequency``.
3. **Saturation** (step rate): the sensor's output clips at +-``range``; clipped output
   samples (any step of the sample, any axis) are counted.
4. **Anti-alias filter** (:mod:`reb_ros.sim.antialias`): the step rate to the sample rate.
5. **Noise** (sample rate): broadband noise of one-sided density ``noise_density``
   (m/s^2/sqrt(Hz)) and a 1/f part of density noise_density^2 f_c / f (f_c the
   ``flicker_corner``), independent per axis, seeded by ``seed``. The 1/f part is a sum of
   first-order (AR(1)) processes with corners an octave apart, weighted so that the sum's
   exact spectrum matches f_c / f (within 0.2 dB from the high-pass corner to 0.4 f_s).
6. **ADC** (sample rate): clipped at +-``adc_full_scale`` (counted) and rounded to its
   step 2 adc_full_scale / 2^adc_bits.

Every stage keeps its state between blocks, so a run's output does not depend on how it is
cut into blocks. ``ideal: true`` leaves only stage 4.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from ..errors import ModelError
from ..kernels.filters import sos_cascade
from ..kernels.noise import ar1_bank
from ..model.solve import nnls
from ..spec.schema import Accelerometer

#: Octave-spaced corners of the 1/f noise's AR(1) processes start this far below the
#: high-pass corner (or 0.05 Hz without one).
FLICKER_LOWEST_FRACTION = 0.25
#: The mounted resonance is modelled where it lies below this fraction of the step rate.
RESOLVED_FRACTION = 0.45
#: Ratio of neighbouring corners of the 1/f processes.
FLICKER_RATIO = 2.0
#: The fit of the 1/f processes starts this many times above the lowest corner.
FLICKER_FIT_FROM = 4.0


@dataclass
class ClipCounts:
    """Output samples clipped so far: by the sensor's range, by the ADC's full scale."""

    sensor: int = 0
    adc: int = 0


def _resonance_sos(f_r: float, q: float, fs: float) -> np.ndarray:
    """
    Return the second-order section of the mounted resonance at the rate fs.

    The bilinear transform s = 2 fs (z - 1) / (z + 1) of w^2 / (s^2 + (w / q) s + w^2),
    pre-warped at f_r (w = 2 fs c, c = tan(pi f_r / fs)), divided through by (2 fs)^2:
    c^2 (1 + 2 z^-1 + z^-2) / (d + 2 (c^2 - 1) z^-1 + (1 - c / q + c^2) z^-2),
    d = 1 + c / q + c^2.
    """
    c = math.tan(math.pi * f_r / fs)
    c2 = c * c
    d = 1.0 + c / q + c2
    return np.array([[c2 / d, 2.0 * c2 / d, c2 / d,
                      1.0, 2.0 * (c2 - 1.0) / d, (1.0 - c / q + c2) / d]])


def _highpass_sos(f_c: float, fs: float) -> np.ndarray:
    """
    Return the first-order high-pass s / (s + w_c) at the rate fs as one section.

    Bilinear and pre-warped as :func:`_resonance_sos` (c = tan(pi f_c / fs)):
    (1 - z^-1) / ((1 + c) + (c - 1) z^-1).
    """
    c = math.tan(math.pi * f_c / fs)
    return np.array([[1.0 / (1.0 + c), -1.0 / (1.0 + c), 0.0,
                      1.0, (c - 1.0) / (1.0 + c), 0.0]])


def flicker_bank(density: float, corner: float, f_low: float,
                 fs: float) -> tuple[np.ndarray, np.ndarray]:
    """
    AR(1) poles and input standard deviations whose sum has the one-sided PSD d^2 f_c / f.

    x_k[n] = rho_k x_k[n-1] + sigma_k w_k[n] (w unit white) has the exact one-sided PSD
    2 sigma_k^2 / fs / |1 - rho_k e^{-i 2 pi f / fs}|^2; the sigma_k^2 are the non-negative
    least-squares fit of the sum's relative error to density^2 corner / f over
    [FLICKER_FIT_FROM f_low, 0.4 fs].
    """
    corners = []
    f = f_low
    while f < 0.5 * fs:
        corners.append(f)
        f *= FLICKER_RATIO
    rho = np.exp(-2.0 * math.pi * np.array(corners) / fs)
    grid = np.geomspace(FLICKER_FIT_FROM * f_low, 0.4 * fs, 400)
    z = np.exp(-2j * math.pi * grid / fs)
    basis = 2.0 / fs / np.abs(1.0 - rho[None, :] * z[:, None]) ** 2      # (grid, k)
    target = density ** 2 * corner / grid
    relative = basis / target[:, None]
    norms = np.linalg.norm(relative, axis=0)                       # columns to unit norm
    weights = nnls(relative / norms, np.ones(grid.size), maxiter=50 * rho.size)
    return rho, np.sqrt(weights / norms)


class MeasurementChain:
    """
    The stages of the module docstring for one run; feed it blocks in time order.

    Parameters
    ----------
    spec : Accelerometer
    step_rate : float
        Integrator steps per second (Hz) of the acceleration that :meth:`at_steps` takes.
    sample_rate : float
        Output samples per second (Hz) of what :meth:`at_samples` takes.
    """

    def __init__(self, spec: Accelerometer, step_rate: float, sample_rate: float) -> None:
        self.spec = spec
        self.step_rate = float(step_rate)
        self.sample_rate = float(sample_rate)
        self.clipped = ClipCounts()
        sections = []
        #: Whether the step rate resolves the mounted resonance (below RESOLVED_FRACTION of
        #: it); a coarser step (a user's solver step, a test's) leaves that stage out.
        self.resonance_modelled = (not spec.ideal and spec.resonance_frequency > 0.0 and
                                   spec.resonance_frequency < RESOLVED_FRACTION * step_rate)
        if self.resonance_modelled:
            sections.append(_resonance_sos(spec.resonance_frequency, spec.resonance_q,
                                           step_rate))
        if not spec.ideal and spec.highpass_frequency > 0.0:
            if spec.highpass_frequency >= 0.1 * sample_rate:
                raise ModelError(
                    f'accelerometer.highpass_frequency={spec.highpass_frequency:g} Hz must lie '
                    f'below a tenth of the sample rate ({0.1 * sample_rate:g} Hz).')
            sections.append(_highpass_sos(spec.highpass_frequency, step_rate))
        self._sos = np.vstack(sections) if sections else None
        self._zi = None if self._sos is None else np.zeros((self._sos.shape[0], 2, 3))
        self._rng = np.random.Generator(np.random.PCG64(spec.seed))
        self._white_std = (0.0 if spec.ideal else
                           spec.noise_density * math.sqrt(0.5 * sample_rate))
        self._rho = np.zeros(0)
        self._sigma = np.zeros(0)
        if not spec.ideal and spec.noise_density > 0.0 and spec.flicker_corner > 0.0:
            f_low = FLICKER_LOWEST_FRACTION * (spec.highpass_frequency or 0.2)
            self._rho, self._sigma = flicker_bank(spec.noise_density, spec.flicker_corner,
                                                  f_low, sample_rate)
        # Each process starts in its stationary distribution (variance sigma^2 / (1 - rho^2)):
        # from rest, the slowest would take about 1 / (2 pi f_low) s to build up.
        stationary = self._sigma / np.sqrt(1.0 - self._rho ** 2)
        self._flicker = stationary[:, None] * self._rng.standard_normal((self._rho.size, 3))

    @property
    def quantum(self) -> float:
        """The ADC's step (m/s^2), 0 when not quantised."""
        if self.spec.ideal or self.spec.adc_bits == 0:
            return 0.0
        return 2.0 * self.spec.adc_full_scale / 2 ** self.spec.adc_bits

    def at_steps(self, sub: np.ndarray) -> np.ndarray:
        """Stages 1-3 on the acceleration of every step, sub (n, n_sub, 3); a new array."""
        if self.spec.ideal or sub.shape[0] == 0:
            return sub
        n, n_sub, _ = sub.shape
        x = sub.reshape(n * n_sub, 3)
        if self._sos is not None:
            x = np.array(x, dtype=float, order='C')
            sos_cascade(self._sos, x, self._zi)
        limit = self.spec.range
        over = np.abs(x) > limit
        if over.any():
            self.clipped.sensor += int(over.reshape(n, -1).any(axis=1).sum())
            x = np.clip(x, -limit, limit)
        return x.reshape(n, n_sub, 3)

    def at_samples(self, acc: np.ndarray) -> np.ndarray:
        """Stages 5-6 on the anti-aliased samples acc (n, 3); a new array."""
        if self.spec.ideal or acc.shape[0] == 0:
            return acc
        out = np.array(acc, dtype=float)
        n = out.shape[0]
        if self._white_std > 0.0:
            # One draw per block, sample-major: the stream does not depend on the blocks.
            w = self._rng.standard_normal((n, 1 + self._rho.size, 3))
            out += self._white_std * w[:, 0]
            if self._rho.size:
                ar1_bank(w[:, 1:], self._rho, self._sigma, self._flicker, out)
        full = self.spec.adc_full_scale
        over = np.abs(out) > full
        if over.any():
            self.clipped.adc += int(over.any(axis=1).sum())
            out = np.clip(out, -full, full)
        q = self.quantum
        if q > 0.0:
            out = np.round(out / q) * q
        return out

    def describe(self) -> str:
        """One line for the bag's metadata (``reb.accelerometer``)."""
        s = self.spec
        if s.ideal:
            return 'ideal: the physical acceleration, anti-aliased only'
        parts = []
        if s.resonance_frequency > 0.0:
            parts.append(f'mounted resonance {s.resonance_frequency:g} Hz Q {s.resonance_q:g}'
                         + ('' if self.resonance_modelled else
                            f' (not modelled: above {RESOLVED_FRACTION:g} x the step rate '
                            f'{self.step_rate:.4g} Hz)'))
        if s.highpass_frequency > 0.0:
            parts.append(f'AC coupling high-pass {s.highpass_frequency:g} Hz (1st order)')
        parts.append(f'range +-{s.range:g} m/s^2')
        noise = f'noise {s.noise_density:.3g} m/s^2/sqrt(Hz)'
        if s.flicker_corner > 0.0 and s.noise_density > 0.0:
            noise += f' + 1/f (corner {s.flicker_corner:g} Hz)'
        parts.append(noise + f', seed {s.seed}')
        if s.adc_bits:
            parts.append(f'ADC {s.adc_bits} bit, full scale +-{s.adc_full_scale:g} m/s^2 '
                         f'(step {self.quantum:.3g})')
        return '; '.join(parts)
