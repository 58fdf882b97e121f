"""
Analysis of vibration records: spectra, envelope spectra, fault-frequency detection, reports.

Depends on numpy, scipy and (for :func:`plot_report` only, imported lazily) matplotlib.
"""

from reb_ros.analysis.compare import Comparison, Targets, compare_records
from reb_ros.analysis.envelope import (
    BandChoice,
    band_kurtosis,
    candidate_bands,
    envelope_signal,
    envelope_spectrum,
    select_band,
)
from reb_ros.analysis.peaks import (
    PeakHit,
    detected_families,
    find_fault_peaks,
    harmonic_frequency_estimate,
)
from reb_ros.analysis.plots import plot_report
from reb_ros.analysis.report import AnalysisReport, Record, analyze, mean_after, octave_bands
from reb_ros.analysis.spectra import AnalysisError, amplitude_spectrum, band_level_db, welch_psd

__all__ = [
    'Record',
    'Comparison', 'compare_records', 'Targets',
    'amplitude_spectrum', 'AnalysisError', 'AnalysisReport', 'analyze', 'band_kurtosis',
    'band_level_db', 'BandChoice', 'candidate_bands', 'detected_families', 'envelope_signal',
    'envelope_spectrum', 'find_fault_peaks', 'harmonic_frequency_estimate', 'mean_after',
    'octave_bands', 'PeakHit', 'plot_report', 'select_band', 'welch_psd',
]
