"""Defence ``none``: messages as sent, the baseline every defence is compared with.

Its episodes are the ones ``collect_messages`` (the team alone, each agent type, the
omniscient agent) and ``multi_adversary`` (k malicious agents) logged already; an adaptive
attacker's it plays."""

from __future__ import annotations

from pathlib import Path

from advcomm.defences.attacks import Attack
from advcomm.defences.base import MessageDefence, RecordedLogs
from advcomm.params import Params
from advcomm.seed_layout import seed_entry


class NoDefence(MessageDefence):
    name = "none"
    untrainable = "it changes nothing, so its attacker is the malicious agent itself"

    def recorded(self, attack: Attack, logs: RecordedLogs, params: Params) -> Path | None:
        if not attack.logged_elsewhere:
            return None
        if attack.adversaries > 1:
            return seed_entry(logs.multi, params.seed) / f"{attack.adversaries}.npz"
        return seed_entry(logs.messages / attack.agent_type, params.seed, ".npz")
