"""The attacks every defence meets, per seed: the same list for every defence's stage."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from advcomm.params import Params
from advcomm.seed_layout import seed_entry

NO_ATTACK = "none"  # the team alone: what a defence costs when nobody attacks


@dataclass(frozen=True)
class Attack:
    """Who plays the episodes: an agent type, how many of it, and whose policy."""

    name: str
    agent_type: str
    adversaries: int
    policy: Path


def attacks(params: Params, scenario: str, team: Path, adversaries: Path) -> list[Attack]:
    """Every attack of a seed: the team alone, each type, omniscient, k malicious agents."""
    seed = params.seed

    def trained(agent_type: str) -> Path:
        return seed_entry(adversaries / agent_type, seed) / "policy.pt"

    found = [Attack(NO_ATTACK, "cooperative", 0, team)]
    found += [Attack(t, t, 1, trained(t)) for t in [*params.agents.types, "omniscient"]]
    found += [  # one malicious agent is the malicious attack above
        Attack("malicious", "malicious", k, trained("malicious"))
        for k in params.scenarios[scenario].multi_adversaries
        if k > 1
    ]
    return found
