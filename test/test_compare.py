"""Tests of reb_ros.analysis.compare: statistical accuracy of a run against a reference."""

import math

import numpy as np
import pytest

from reb_ros.analysis import AnalysisError, Record, Targets, analyze, compare_records
from reb_ros.analysis.compare import envelope_peak

FS = 10240.0
DURATION = 1.5
SKIP = 0.2
F0 = 37.0                       # the 'fault' frequency (Hz) of the synthetic records
FC = 2500.0                     # carrier: the centre of candidate demodulation bands
SIGMA = 0.3e-3                  # width (s) of the impacts of the modulation
LOW_HZ = 180.0                  # a low-frequency tone in the 125-250 Hz octave band
# Tones that give every other octave band a level well above the noise (a band holding
# only noise would have a level that varies by about 0.5 dB from one realisation to another).
TONES_HZ = (90.0, 350.0, 700.0, 1400.0, 4600.0)
BAND = (1500.0, 3500.0)         # demodulation band around the carrier
CAGE = 8.7                      # rad/s
EXPECTED = {'bpfo': F0, 'shaft': 5.0}


def harmonic_amplitude(k, f0=F0):
    """Amplitude of the k-th harmonic of the Gaussian impact train of :func:`modulation`."""
    return 2.0 * SIGMA * math.sqrt(2.0 * math.pi) * f0 * math.exp(
        -0.5 * (2.0 * math.pi * k * f0 * SIGMA) ** 2)


def modulation(t, f0=F0, extra2=0.0):
    """
    Return the impact train ``0.3 + sum_n exp(-(t - n / f0)^2 / (2 SIGMA^2))`` (+ extra2 term).

    The extra term is ``extra2 cos(4 pi f0 t)``. Positive, so it is the envelope of
    ``m(t) sin(2 pi FC t)``; its k-th harmonic has the amplitude :func:`harmonic_amplitude`
    (plus ``extra2`` for k = 2).
    """
    phase = (t * f0 + 0.5) % 1.0 - 0.5            # distance to the nearest impact, periods
    return (0.3 + np.exp(-0.5 * (phase / (f0 * SIGMA)) ** 2)
            + extra2 * np.cos(4.0 * np.pi * f0 * t))


def record(f0=F0, extra2=0.0, low=1.0, cage=CAGE, seed=0, noise=0.01, carrier=FC):
    """Return a modulated carrier ``m(t) sin(2 pi carrier t)``, tones and a little noise."""
    t = np.arange(int(DURATION * FS)) / FS
    y = (modulation(t, f0, extra2) * np.sin(2 * np.pi * carrier * t)
         + low * np.sin(2 * np.pi * LOW_HZ * t)
         + sum(0.1 * np.sin(2 * np.pi * f * t) for f in TONES_HZ))
    y = y + noise * np.random.default_rng(seed).standard_normal(t.size)
    vib = np.zeros((t.size, 3))
    vib[:, 1] = y
    vib[:, 0] = 0.1 * y
    return Record(sample_rate=FS, vibration_t=t, vibration=vib, cage_t=t,
                  cage_speed=np.full(t.size, cage), shaft_t=t,
                  shaft_speed=np.full(t.size, 2 * np.pi * 5.0))


@pytest.fixture(scope='module')
def ref():
    return record()


def test_identical_records_agree_exactly(ref):
    c = compare_records(ref, ref, EXPECTED, SKIP, 'bpfo', band=BAND)
    assert c.meets() and c.failures() == []
    assert c.cage_rel == 0.0 and c.rms_rel == 0.0
    assert all(d == 0.0 for d in c.psd_diff_db.values())
    assert c.peak_hz_rel == (0.0, 0.0, 0.0) and c.peak_amp_rel == (0.0, 0.0, 0.0)
    # The peaks are the modulation's: at k f0 with amplitude a_k (envelope spectrum is
    # amplitude-correct, the peak refined between bins).
    for k, (fk, ak) in enumerate(zip(c.peak_hz_ref, c.peak_amp_ref), start=1):
        assert fk == pytest.approx(k * F0, rel=2e-4)
        assert ak == pytest.approx(harmonic_amplitude(k), rel=0.05)
    assert c.band[0] < FC < c.band[1]


def test_other_noise_realisation_passes(ref):
    c = compare_records(record(seed=1), ref, EXPECTED, SKIP, 'bpfo', band=BAND)
    assert c.meets(), c.failures()
    assert c.psd_max_abs_db(30.0) < 0.2


def test_band_3db_louder_fails_on_psd_only(ref):
    c = compare_records(record(low=math.sqrt(2.0)), ref, EXPECTED, SKIP, 'bpfo', band=BAND)
    assert c.psd_diff_db['125-250'] == pytest.approx(3.01, abs=0.05)
    others = [abs(d) for k, d in c.psd_diff_db.items() if k != '125-250']
    assert max(others) < 0.5
    assert c.psd_max_abs_db(30.0) == pytest.approx(3.01, abs=0.05)
    assert not c.meets()
    fails = c.failures()
    assert len(fails) == 1 and fails[0].startswith('PSD 125-250 Hz')
    # Bands below the target's lower limit do not count.
    assert c.meets(Targets(psd_min_hz=130.0))


def test_shifted_fault_frequency_fails(ref):
    c = compare_records(record(f0=1.02 * F0), ref, EXPECTED, SKIP, 'bpfo', band=BAND)
    for rel in c.peak_hz_rel:
        assert rel == pytest.approx(0.02, abs=1e-3)
    assert not c.meets()
    assert all(any(f'bpfo x{k} frequency' in f for f in c.failures()) for k in (1, 2, 3))
    assert not c.meets()
    assert all(any(f'bpfo x{k} frequency' in f for f in c.failures()) for k in (1, 2, 3))
    # A 0.5 % shift is within the 1 % target.
    near = record(f0=1.005 * F0)
    assert compare_records(near, ref, EXPECTED, SKIP, 'bpfo', band=BAND).meets()


def test_harmonic_amplitude_two_percent_off_fails(ref):
    extra = 0.02 * harmonic_amplitude(2)
    c = compare_records(record(extra2=extra), ref, EXPECTED, SKIP,
                        'bpfo', band=BAND)
    # The added term passes the band-pass whole; the impacts' harmonic is somewhat filtered.
    assert c.peak_amp_rel[1] == pytest.approx(extra / c.peak_amp_ref[1], rel=0.05)
    assert 0.015 < c.peak_amp_rel[1] < 0.04
    assert abs(c.peak_amp_rel[0]) < 2e-3 and abs(c.peak_amp_rel[2]) < 4e-3
    assert c.failures() == [f for f in c.failures() if 'bpfo x2 amplitude' in f] != []


def test_cage_speed_target(ref):
    slow = record(cage=1.002 * CAGE)
    assert not compare_records(slow, ref, EXPECTED, SKIP, 'bpfo', band=BAND).meets()
    c = compare_records(record(cage=1.0005 * CAGE), ref, EXPECTED, SKIP, 'bpfo', band=BAND)
    assert c.cage_rel == pytest.approx(5e-4, rel=1e-6) and c.meets()


def test_uses_the_reference_band(ref):
    # The test record's impacts ring another carrier (its own best band lies there);
    # demodulated in the reference's band it shows no peaks.
    test = record(carrier=1200.0)
    own = analyze(test, EXPECTED, skip=SKIP).band
    ref_band = analyze(ref, EXPECTED, skip=SKIP).band
    assert own != ref_band and ref_band[0] > 2000.0
    c = compare_records(test, ref, EXPECTED, SKIP, 'bpfo')
    assert c.band == ref_band
    # Noise only: small peaks, or none (NaN: the window's maximum on its edge).
    assert all(not a >= 0.1 * b for a, b in zip(c.peak_amp_test, c.peak_amp_ref))
    assert any(f.startswith('bpfo x1 amplitude') for f in c.failures())
    assert not c.meets()
    # Given a band, both records use that one.
    assert compare_records(test, ref, EXPECTED, SKIP, 'bpfo', band=BAND).band == BAND


def test_peak_on_window_edge_is_nan():
    f = np.linspace(0.0, 100.0, 1001)
    env = f.copy()                       # rising: the maximum is the window's upper edge
    assert all(math.isnan(v) for v in envelope_peak(f, env, 50.0, 0.03))


def test_errors(ref):
    with pytest.raises(AnalysisError, match='bpfi'):
        compare_records(ref, ref, EXPECTED, SKIP, 'bpfi')
    slow = Record(FS / 2, ref.vibration_t, ref.vibration, ref.cage_t, ref.cage_speed,
                  ref.shaft_t, ref.shaft_speed)
    with pytest.raises(AnalysisError, match='sample rates'):
        compare_records(slow, ref, EXPECTED, SKIP, 'bpfo', band=BAND)
    with pytest.raises(AnalysisError, match='window'):
        compare_records(ref, ref, EXPECTED, SKIP, 'bpfo', window=0.3)
