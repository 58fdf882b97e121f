"""Tests of reb_ros.analysis: spectra, envelope, fault-frequency peaks, report and plot."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from reb_ros.analysis import (
    AnalysisError,
    amplitude_spectrum,
    analyze,
    band_level_db,
    detected_families,
    envelope_spectrum,
    find_fault_peaks,
    harmonic_frequency_estimate,
    plot_report,
    select_band,
    welch_psd,
)
from reb_ros.errors import RebError

FS = 10240.0
BPFO = 11.97
BPFI = 18.03
F_RES = 2800.0
FAULTS = {'bpfo': BPFO, 'bpfi': BPFI, 'ftf': 1.3301, 'shaft': 10.0 / 3.0, 'bsf2': 15.834}


def burst_train(duration, f_fault, jitter=0.01, noise=0.1, seed=0, fs=FS, tau=1e-3, t0=0.01):
    """
    Decaying resonance bursts repeated at ``f_fault``, each period jittered, plus white noise.

    Returns the signal and the burst times.
    """
    rng = np.random.default_rng(seed)
    n = int(round(duration * fs))
    x = noise * rng.standard_normal(n)
    times = []
    tk = t0
    while tk < duration:
        times.append(tk)
        tk += (1.0 + rng.uniform(-jitter, jitter)) / f_fault
    m = int(10 * tau * fs)
    for tk in times:
        i0 = int(math.ceil(tk * fs))
        dt = np.arange(i0, min(i0 + m, n)) / fs - tk
        x[i0:i0 + dt.size] += np.exp(-dt / tau) * np.sin(2.0 * np.pi * F_RES * dt)
    return x, np.array(times)


def fitted_rate(times):
    """Impact rate of a train (Hz): least-squares slope of impact time against index."""
    slope = np.polyfit(np.arange(times.size), times, 1)[0]
    return 1.0 / slope


# --- spectra -------------------------------------------------------------------------------

@pytest.mark.parametrize('window', ['hann', 'boxcar', 'hamming'])
def test_amplitude_spectrum_gives_the_amplitude_of_a_sine_on_a_bin(window):
    fs, n = 1000.0, 1000
    t = np.arange(n) / fs
    x = 0.7 + 2.5 * np.sin(2 * np.pi * 50.0 * t + 0.3) + 0.3 * np.cos(2 * np.pi * 123.0 * t)
    f, amp = amplitude_spectrum(x, fs, window=window)
    assert f[50] == pytest.approx(50.0)
    assert amp[50] == pytest.approx(2.5, rel=1e-9)
    assert amp[123] == pytest.approx(0.3, rel=1e-9)
    assert amp[0] == pytest.approx(0.7, rel=1e-9)
    # Zero padding interpolates between bins but keeps the peak amplitude.
    fp, ap = amplitude_spectrum(x, fs, window=window, nfft=8 * n)
    i = int(np.argmin(np.abs(fp - 50.0)))
    assert ap[i] == pytest.approx(2.5, rel=1e-9)
    assert np.max(ap[(fp > 45.0) & (fp < 55.0)]) == pytest.approx(2.5, rel=1e-6)


def test_amplitude_spectrum_rejects_bad_input():
    with pytest.raises(AnalysisError):
        amplitude_spectrum(np.array([1.0, np.nan, 2.0]), 100.0)
    with pytest.raises(RebError):
        amplitude_spectrum(np.ones(10), -1.0)
    with pytest.raises(AnalysisError):
        amplitude_spectrum(np.ones(10), 100.0, nfft=5)


def test_band_levels_of_white_noise_follow_the_bandwidth():
    sigma, fs = 2.0, 2000.0
    x = sigma * np.random.default_rng(3).standard_normal(400_000)
    f, psd = welch_psd(x, fs, nperseg=1024)
    # White noise of variance sigma^2 spreads evenly over 0..fs/2.
    expected = 10 * math.log10(sigma**2 * 500.0 / 1000.0)
    assert band_level_db(f, psd, 100.0, 600.0) == pytest.approx(expected, abs=0.1)
    parts = [band_level_db(f, psd, lo, lo + 250.0) for lo in (0.0, 250.0, 500.0, 750.0)]
    total = 10 * math.log10(sum(10 ** (p / 10) for p in parts[:-1])
                            + 10 ** (parts[-1] / 10))
    # The last bin (Nyquist) is outside [750, 1000): the partition misses only that bin.
    assert total == pytest.approx(10 * math.log10(np.var(x)), abs=0.05)
    with pytest.raises(AnalysisError):
        band_level_db(f, psd, 600.0, 100.0)


# --- envelope ------------------------------------------------------------------------------

def test_automatic_band_covers_the_resonance_and_noise_has_no_kurtosis():
    x, _ = burst_train(4.0, BPFO, seed=1)
    choice = select_band(x, FS)
    assert choice.f_lo <= F_RES <= choice.f_hi
    assert choice.kurtosis > 3.0
    assert 500.0 <= choice.f_lo and choice.f_hi <= 0.45 * FS
    noise = np.random.default_rng(5).standard_normal(int(4 * FS))
    assert abs(select_band(noise, FS).kurtosis) < 0.3


def test_envelope_spectrum_finds_the_outer_race_fault():
    x, times = burst_train(4.0, BPFO, jitter=0.01, noise=0.2, seed=1)
    f, env, band = envelope_spectrum(x, FS)
    assert band[0] <= F_RES <= band[1]
    estimate = harmonic_frequency_estimate(f, env, BPFO)
    assert estimate == pytest.approx(BPFO, rel=0.005)
    # The jitter makes the mean rate of this record differ from 11.97 by ~0.3 %; the
    # estimate follows the record, not the seed.
    assert estimate == pytest.approx(fitted_rate(times), rel=0.001)
    hits = find_fault_peaks(f, env, FAULTS)
    by_key = {(h.name, h.harmonic): h for h in hits}
    assert by_key['bpfo', 1].detected
    assert by_key['bpfo', 1].found_hz == pytest.approx(BPFO, rel=0.01)
    assert by_key['bpfo', 1].prominence > 0.0
    assert not by_key['bpfi', 1].detected
    assert not by_key['ftf', 1].detected
    families = detected_families(hits)
    assert families['bpfo'] and not families['bpfi'] and not families['shaft']


def test_the_envelope_shows_what_the_raw_spectrum_hides():
    x, _ = burst_train(4.0, BPFO, noise=0.2, seed=2)
    f, amp = amplitude_spectrum(x, FS, nfft=8 * x.size)
    raw = {(h.name, h.harmonic): h for h in find_fault_peaks(f, amp, {'bpfo': BPFO})}
    fe, env, _ = envelope_spectrum(x, FS)
    envl = {(h.name, h.harmonic): h for h in find_fault_peaks(fe, env, {'bpfo': BPFO})}
    assert envl['bpfo', 1].ratio > 3 * raw['bpfo', 1].ratio


def test_pure_noise_detects_nothing():
    n_hits = n_detected = 0
    for seed in range(5):
        x = np.random.default_rng(100 + seed).standard_normal(int(4 * FS))
        f, env, _ = envelope_spectrum(x, FS)
        hits = find_fault_peaks(f, env, FAULTS)
        assert not any(detected_families(hits).values())
        n_hits += len(hits)
        n_detected += sum(h.detected for h in hits)
        assert np.median([h.ratio for h in hits]) < 2.0
    assert n_hits == 5 * 15
    assert n_detected / n_hits < 0.1


# --- peaks ---------------------------------------------------------------------------------

@pytest.mark.parametrize('guess_error', [0.0, 0.03, -0.03])
def test_harmonic_estimator_beats_the_bin_resolution(guess_error):
    duration = 2.0
    x, _ = burst_train(duration, BPFO, jitter=0.0, noise=0.2, seed=7)
    f, env, _ = envelope_spectrum(x, FS)
    bin_width = 1.0 / duration
    estimate = harmonic_frequency_estimate(f, env, BPFO * (1 + guess_error))
    assert abs(estimate - BPFO) < bin_width / 4
    # 11.97 Hz lies between the bins of the record; the best raw bin is further off.
    f_raw, a_raw = amplitude_spectrum(x[:int(duration * FS)], FS)
    sel = (f_raw > 10.0) & (f_raw < 14.0)
    assert abs(f_raw[sel][np.argmax(a_raw[sel])] - BPFO) > abs(estimate - BPFO)


def test_find_fault_peaks_measures_a_known_peak():
    f = np.arange(0.0, 200.0, 0.01)
    rng = np.random.default_rng(0)
    floor = 1.0 + 0.05 * rng.standard_normal(f.size)
    peak = 10.0 * np.exp(-0.5 * ((f - 50.3) / 0.1) ** 2)
    spec = floor + peak
    hits = find_fault_peaks(f, spec, {'a': 50.0, 'b': 70.0}, tol=0.02, n_harmonics=2)
    by_key = {(h.name, h.harmonic): h for h in hits}
    a1 = by_key['a', 1]
    assert a1.found_hz == pytest.approx(50.3, abs=0.02)
    assert a1.expected_hz == 50.0
    assert a1.ratio == pytest.approx(11.0, rel=0.05)
    assert a1.prominence == pytest.approx(10.0, rel=0.05)
    assert a1.detected
    assert not by_key['a', 2].detected and not by_key['b', 1].detected
    # A window that does not reach the peak does not find it.
    narrow = find_fault_peaks(f, spec, {'a': 50.0}, tol=0.004, n_harmonics=1)[0]
    assert not narrow.detected and abs(narrow.found_hz - 50.3) > 0.05
    # Harmonics above the spectrum are not evaluated.
    assert [h.harmonic for h in find_fault_peaks(f, spec, {'c': 90.0}, n_harmonics=5)] == [1, 2]


# --- report and plot -----------------------------------------------------------------------

def synthetic_data(duration=4.0, skip_garbage=0.2, seed=1):
    """Build a data object like BagData: fault on y, noise on x and z, a start-up transient."""
    y, _ = burst_train(duration, BPFO, noise=0.2, seed=seed)
    n = y.size
    t = 5.0 + np.arange(n) / FS          # bag stamps need not start at zero
    rng = np.random.default_rng(seed + 1)
    vib = np.column_stack([0.2 * rng.standard_normal(n), y + 9.81,
                           0.05 * rng.standard_normal(n)])
    start = (t - t[0]) < skip_garbage
    vib[start, 1] += 50.0 * np.sin(2 * np.pi * 40.0 * t[start])
    ts = t[::64]
    ramp = np.clip((ts - t[0]) / skip_garbage, 0.0, 1.0)
    cage = 8.30 * ramp + 0.2 * np.sin(2 * np.pi * 3.0 * ts)
    shaft = 20.944 * ramp
    return SimpleNamespace(sample_rate=FS, vibration_t=t, vibration=vib, cage_t=ts,
                           cage_speed=cage, shaft_t=ts, shaft_speed=shaft,
                           metadata={})


def test_analyze_report():
    data = synthetic_data()
    faults = dict(FAULTS, ftf=8.357 / (2 * math.pi))
    report = analyze(data, faults, skip=0.25)
    assert report.duration == pytest.approx(3.75, abs=1e-3)
    assert report.axis == 'y'
    assert report.shaft_speed_mean == pytest.approx(20.944, rel=1e-9)
    assert report.cage_speed_mean == pytest.approx(8.30, abs=0.01)
    assert report.cage_speed_expected == pytest.approx(8.357, rel=1e-9)
    assert report.vibration_mean[1] == pytest.approx(9.81, abs=0.02)
    assert report.vibration_rms[0] == pytest.approx(0.2, rel=0.02)
    assert report.vibration_rms[2] == pytest.approx(0.05, rel=0.02)
    assert report.vibration_rms[1] < 1.0      # the 50 m/s^2 start-up is skipped
    assert report.band[0] <= F_RES <= report.band[1]
    assert report.detected['bpfo'] and not report.detected['bpfi']
    assert report.estimated_hz['bpfo'] == pytest.approx(BPFO, rel=0.005)
    loudest = max(report.psd_band_db, key=report.psd_band_db.get)
    assert loudest == '2000-4000'

    d = report.to_dict()
    text = json.dumps(d, allow_nan=False)
    assert json.loads(text)['frequencies']['bpfo']['detected'] is True
    assert d['frequencies']['bpfo']['error_percent'] == pytest.approx(
        100 * (report.estimated_hz['bpfo'] / BPFO - 1))
    assert len(d['peaks']) == 15 and d['peaks'][0]['name'] == 'bpfo'
    assert d['vibration_rms_m_s2']['x'] == pytest.approx(0.2, rel=0.02)

    summary = report.format_text()
    bpfo_line = next(line for line in summary.splitlines() if line.strip().startswith('bpfo'))
    assert 'yes' in bpfo_line and '11.97' in bpfo_line
    bpfi_line = next(line for line in summary.splitlines() if line.strip().startswith('bpfi'))
    assert ' no ' in bpfi_line


def test_analyze_without_skip_sees_the_transient_and_other_axis_has_no_fault():
    data = synthetic_data()
    assert analyze(data, None, skip=0.0).vibration_rms[1] > 5.0
    report_x = analyze(data, FAULTS, skip=0.25, axis='x')
    assert not any(report_x.detected.values())
    empty = analyze(data, None, skip=0.25)
    assert empty.hits == () and empty.expected_hz == {} and math.isnan(empty.cage_speed_expected)
    assert json.dumps(empty.to_dict(), allow_nan=False)


def test_analyze_rejects_bad_requests():
    data = synthetic_data(duration=1.0)
    with pytest.raises(AnalysisError, match='axis'):
        analyze(data, None, axis='w')
    with pytest.raises(AnalysisError, match='samples remain'):
        analyze(data, None, skip=2.0)
    with pytest.raises(RebError):
        analyze(SimpleNamespace(sample_rate=FS), None)


def test_plot_report_writes_a_png(tmp_path):
    data = synthetic_data(duration=2.0)
    report = analyze(data, FAULTS, skip=0.25)
    out = plot_report(data, report, tmp_path / 'report.png')
    assert out == tmp_path / 'report.png'
    content = out.read_bytes()
    assert content[:8] == b'\x89PNG\r\n\x1a\n'
    assert len(content) > 20_000
