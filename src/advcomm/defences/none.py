"""Defence ``none``: messages as sent, the baseline every defence is compared with.

Its episodes are the ones ``collect_messages`` (the team alone, each agent type, the
omniscient agent) and ``multi_adversary`` (k malicious agents) logged already."""

from __future__ import annotations

from pathlib import Path

from advcomm.defences.attacks import Attack
from advcomm.defences.base import MessageDefence, RecordedLogs
from advcomm.params import Params
from advcomm.seed_layout import seed_entry


class NoDefence(MessageDefence):
    name = "none"

    def recorded(self, attack: Attack, logs: RecordedLogs, params: Params) -> Path:
        if attack.adversaries > 1:
            return seed_entry(logs.multi, params.seed) / f"{attack.adversaries}.npz"
        return seed_entry(logs.messages / attack.agent_type, params.seed, ".npz")
