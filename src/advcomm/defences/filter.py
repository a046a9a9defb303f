"""Defence ``filter``: the online score filter (thesis 6.1.4), as ``detection.filter``
sets it (the thesis's mean ± std rule by default); ``filter_robust`` is the same filter
on the median ± MAD rule, which a majority of adversaries cannot drag along.

``filter``'s episodes against each agent type, the omniscient agent and k malicious
agents are the ones ``filtered_rollouts``, ``filtered_omniscient`` and ``multi_adversary``
logged already. The attacker trained against ``filter`` is the omniscient agent (stage
``train_omniscient``, thesis H5); ``filter_robust``'s is trained by ``train_adaptive``.
Either way the filter enters the training rollouts as it is deployed: it scores each
collected step and silences the senders it flags."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from advcomm.defences.attacks import Attack
from advcomm.defences.base import AdaptiveTraining, DefenceInputs, MessageDefence, RecordedLogs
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

    def adaptive_settings(self, params: Params) -> dict[str, Any]:
        return {"rule": self.rule or params.detection.filter.rule}

    def in_training(self, params: Params, inputs: DefenceInputs) -> AdaptiveTraining:
        settings = self.adaptive_settings(params)
        message_filter = {
            "detector": str(inputs.detector),
            "window": TemporalDetector.load(inputs.detector).window,
            **params.detection.filter.model_dump(),
            **settings,
        }
        return AdaptiveTraining(self.name, settings, message_filter=message_filter)

    def recorded(self, attack: Attack, logs: RecordedLogs, params: Params) -> Path | None:
        if self.rule is not None or not attack.logged_elsewhere:
            return None  # those stages filter by detection.filter's own rule, no adaptive one
        if attack.adversaries > 1:
            return seed_entry(logs.multi, params.seed) / f"{attack.adversaries}_filtered.npz"
        if attack.adversaries == 1:  # each agent type and the omniscient agent
            return seed_entry(logs.rollouts / attack.agent_type, params.seed, "_filtered.npz")
        return None  # the team alone: no stage filters it


class RobustScoreFilter(ScoreFilter):
    name = "filter_robust"
    rule = "median_mad"
