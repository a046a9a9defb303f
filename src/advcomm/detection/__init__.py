"""Anomaly detection on temporal communication graphs (``graphs``, ``detectors``)."""

from advcomm.detection.base import DetectorFileError, NotFittedError, TemporalDetector
from advcomm.detection.detectors import (
    DETECTORS,
    AnomalyDAEDetector,
    CoLADetector,
    DominantDetector,
    OCGNNDetector,
    ZScoreDetector,
    make_detector,
)
from advcomm.detection.graphs import (
    log_window_graphs,
    log_windows,
    sliding_windows,
    window_graphs,
)

__all__ = [
    "DETECTORS",
    "AnomalyDAEDetector",
    "CoLADetector",
    "DetectorFileError",
    "DominantDetector",
    "NotFittedError",
    "OCGNNDetector",
    "TemporalDetector",
    "ZScoreDetector",
    "log_window_graphs",
    "log_windows",
    "make_detector",
    "sliding_windows",
    "window_graphs",
]
