"""The detector registry: name -> class, and :func:`make_detector`.

A new detector is a :class:`TemporalDetector` subclass with a ``name`` and the four hooks
(``_fit``, ``_score``, ``_fitted_state``, ``_restore``), added to :data:`DETECTORS`.
"""

from __future__ import annotations

from typing import Any

from advcomm.detection.anomalydae import AnomalyDAEDetector
from advcomm.detection.base import DetectorFileError, NotFittedError, TemporalDetector
from advcomm.detection.cola import CoLADetector
from advcomm.detection.dominant import DominantDetector
from advcomm.detection.gnn import GraphDetector
from advcomm.detection.ocgnn import OCGNNDetector
from advcomm.detection.zscore import ZScoreDetector
from advcomm.registries import DETECTORS


def make_detector(name: str, **params: Any) -> TemporalDetector:
    """A new (unfitted) detector of kind ``name`` with config ``params``.

    Raises ValueError for an unknown name or a parameter the detector does not take.
    """
    cls = DETECTORS.require(name)
    accepted = cls.param_names()
    unknown = sorted(set(params) - set(accepted))
    if unknown:
        raise ValueError(
            f"unknown parameters {unknown} for detector {name!r}; accepted: {', '.join(accepted)}"
        )
    return cls(**params)


__all__ = [
    "DETECTORS",
    "AnomalyDAEDetector",
    "CoLADetector",
    "DetectorFileError",
    "DominantDetector",
    "GraphDetector",
    "NotFittedError",
    "OCGNNDetector",
    "TemporalDetector",
    "ZScoreDetector",
    "make_detector",
]
