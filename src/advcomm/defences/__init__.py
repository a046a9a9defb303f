"""Defences against adversarial communication, each acting at deployment on what every
agent receives: one module a defence, named in ``advcomm.registries.DEFENCES``.

``none`` sends messages as they are, ``filter`` (and ``filter_robust``) is the online
score filter, ``oracle`` silences exactly the true adversaries, ``median_aggregation``
replaces the summed inbox by its count times the coordinate-wise median, and
``ablation_ensemble`` acts on the median action over random subsets of the messages.
"""

from advcomm.defences.base import (
    DefenceInputs,
    MessageDefence,
    RecordedLogs,
    defence,
    defended_log,
)

__all__ = ["DefenceInputs", "MessageDefence", "RecordedLogs", "defence", "defended_log"]
