"""Defence ``filter``: the online score filter (thesis 6.1.4), as ``detection.filter``
sets it (the thesis's mean ± std rule by default); ``filter_robust`` is the same filter
on the median ± MAD rule, which a majority of adversaries cannot drag along."""

from __future__ import annotations

from typing import Any

from advcomm.defences.base import DefenceInputs, MessageDefence
from advcomm.detection import TemporalDetector
from advcomm.params import Params


class ScoreFilter(MessageDefence):
    name = "filter"
    reads = ("detector",)
    rule: str | None = None  # None: detection.filter.rule

    def check(self, params: Params, scenario: str, inputs: DefenceInputs) -> None:
        TemporalDetector.load(inputs.detector)

    def rollout_options(self, params: Params, inputs: DefenceInputs) -> dict[str, Any]:
        options: dict[str, Any] = {
            "detector": inputs.detector,
            "window": TemporalDetector.load(inputs.detector).window,
        }
        if self.rule is not None:
            options["filter_overrides"] = {"rule": self.rule}
        return options


class RobustScoreFilter(ScoreFilter):
    name = "filter_robust"
    rule = "median_mad"
