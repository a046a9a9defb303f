"""Temporal coherence of messages: autocorrelation, Bubble entropy, and their tables."""

from advcomm.stats.tables import coherence_decay, stat_cell, statistics_table
from advcomm.stats.temporal import (
    autocorrelation,
    bubble_entropy,
    series_statistic,
)

__all__ = [
    "autocorrelation",
    "bubble_entropy",
    "coherence_decay",
    "series_statistic",
    "stat_cell",
    "statistics_table",
]
