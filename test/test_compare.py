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


# --- confidence intervals of the envelope amplitudes -------------------------------------
# Records like those of a chaotic model: every impact has its own random amplitude (log-
# normal, 30 % scatter), so one line's amplitude scatters from one realisation to another.
LONG_S = 8.0
SEG_S = 0.5


def random_impacts(seed, scale=1.0, duration=LONG_S, scatter=0.3):
    """Return a record whose n-th impact has the amplitude ``scale * a_n``, a_n log-normal."""
    t = np.arange(int(duration * FS)) / FS
    rng = np.random.default_rng(seed)
    n = np.rint(t * F0).astype(int)
    a = scale * np.exp(scatter * rng.standard_normal(n.max() + 1))
    phase = t * F0 - n
    m = 0.3 + a[n] * np.exp(-0.5 * (phase / (F0 * SIGMA)) ** 2)
    y = m * np.sin(2 * np.pi * FC * t) + 0.01 * rng.standard_normal(t.size)
    vib = np.zeros((t.size, 3))
    vib[:, 1] = y
    return Record(sample_rate=FS, vibration_t=t, vibration=vib, cage_t=t,
                  cage_speed=np.full(t.size, CAGE), shaft_t=t,
                  shaft_speed=np.full(t.size, 2 * np.pi * 5.0))


def _compare_long(test, ref):
    return compare_records(test, ref, EXPECTED, SKIP, 'bpfo', band=BAND, segment=SEG_S)


def test_amplitude_ci_matches_the_scatter_between_realisations():
    # The 95 % half-width must describe the spread of the difference over independent pairs
    # of realisations of the same law: a standard error without the sqrt(n) of the mean, or
    # without the reference's own share, would be off by a factor 3.9 or 1.4.
    rels, cis = [], []
    for seed in range(24):
        c = _compare_long(random_impacts(2 * seed + 100), random_impacts(2 * seed + 101))
        assert c.n_segments == (15, 15)
        rels.append(c.peak_amp_rel)
        cis.append(c.peak_amp_ci95)
    rels, cis = np.array(rels), np.array(cis)
    for k in range(3):
        spread = 1.96 * np.std(rels[:, k], ddof=1)
        assert 0.75 < np.mean(cis[:, k]) / spread < 1.33, (k, np.mean(cis[:, k]), spread)
    assert 0.85 <= np.mean(np.abs(rels) <= cis) <= 1.0


def test_unresolved_amplitude_is_not_met_and_resolved_one_is():
    ref = random_impacts(1)
    same = _compare_long(random_impacts(2), ref)
    ci = max(same.peak_amp_ci95)
    assert 0.01 < ci < 0.2
    unresolved = [f for f in same.failures() if 'not resolved' in f]
    assert unresolved and same.failures() == [f for f in same.failures() if 'amplitude' in f]
    assert not same.meets()
    # The same records against a target wider than the interval: met.
    assert same.meets(Targets(peak_amp_rel=max(abs(r) for r in same.peak_amp_rel) + ci))
    # Impacts 25 % stronger: a difference the interval resolves, reported as exceeding.
    louder = _compare_long(random_impacts(2, scale=1.25), ref)
    for rel, ci_k in zip(louder.peak_amp_rel, louder.peak_amp_ci95):
        assert rel - ci_k > 0.1
    assert any('bpfo x1 amplitude' in f and 'exceeds' in f for f in louder.failures())
    # Without segments (whole record) there is no interval, only the point difference.
    whole = compare_records(random_impacts(2), ref, EXPECTED, SKIP, 'bpfo', band=BAND,
                            segment=None)
    assert whole.n_segments == (0, 0) and all(math.isnan(v) for v in whole.peak_amp_ci95)
    assert not any('not resolved' in f for f in whole.failures())


def test_batch_means_see_correlated_segments():
    from reb_ros.analysis.compare import MAX_BATCHES, _batch_se

    rng = np.random.default_rng(5)
    n = 20 * MAX_BATCHES
    white = rng.standard_normal(n)
    # Independent segments: batch means give the plain standard error (within their own
    # sampling error, about 13 % with 30 batches).
    assert _batch_se(white) == pytest.approx(np.std(white, ddof=1) / math.sqrt(n), rel=0.35)
    # Segments that come in runs of 10 equal values: the plain error is sqrt(10) too small;
    # the batch means (20 segments each) see it.
    runs = np.repeat(rng.standard_normal(n // 10), 10)
    plain = np.std(runs, ddof=1) / math.sqrt(n)
    assert _batch_se(runs) > 2.2 * plain
    # Few segments: every segment is its own batch.
    few = white[:2 * MAX_BATCHES - 1]
    assert _batch_se(few) == pytest.approx(np.std(few, ddof=1) / math.sqrt(few.size), rel=1e-12)
