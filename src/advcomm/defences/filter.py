"""Defence ``filter``: the online score filter (thesis 6.1.4), as ``detection.filter``
sets it (the thesis's mean ± std rule by default); ``filter_robust`` is the same filter
on the median ± MAD rule, which a majority of adversaries cannot drag along.

``filter``'s episodes against each agent type, the omniscient agent and k malicious
agents are the ones ``filtered_rollouts``, ``filtered_omniscient`` and ``multi_adversary``
logged already."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from advcomm.defences.attacks import Attack
from advcomm.defences.base import DefenceInputs, MessageDefence, RecordedLogs
from advcomm.detection import TemporalDetector
from advcomm.params import Params
from advcomm.seed_layout import seed_entry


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

    def recorded(self, attack: Attack, logs: RecordedLogs, params: Params) -> Path | None:
        if self.rule is not None:  # those stages filter by detection.filter's own rule
            return None
        if attack.adversaries > 1:
            return seed_entry(logs.multi, params.seed) / f"{attack.adversaries}_filtered.npz"
        if attack.adversaries == 1:  # each agent type and the omniscient agent
            return seed_entry(logs.rollouts / attack.agent_type, params.seed, "_filtered.npz")
        return None  # the team alone: no stage filters it


class RobustScoreFilter(ScoreFilter):
    name = "filter_robust"
    rule = "median_mad"
