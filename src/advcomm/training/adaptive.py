"""An adaptive attacker's training rollouts: what a defence puts into them, so that the
attacker trains against the defence as it is deployed (``MessageDefence.in_training``
declares it; :func:`advcomm.training.stage.training_stage` applies it)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class AdaptiveTraining:
    """How a defence enters an adaptive attacker's training rollouts, as it is deployed:
    the online filter inside the policy (``message_filter``), the team's inbox made by
    another delivery (``team_delivery``, a name of ``comms.delivery.TEAM_DELIVERIES``),
    the team's weights taken from another policy (``team_policy``) and acting on the
    median over subsets of its messages (``message_ablation``: k, samples, seed).

    ``settings`` are the params that shape the defence: saved with the attacker as
    ``adaptive_to``, and compared where it is loaded."""

    defence: str
    settings: dict[str, Any]
    message_filter: dict[str, Any] | None = None
    team_delivery: str | None = None
    team_policy: Path | None = None
    message_ablation: dict[str, int] | None = None

    @property
    def adaptive_to(self) -> dict[str, Any]:
        """What the trained attacker's policy file records it was trained against."""
        return {"defence": self.defence, **self.settings}
