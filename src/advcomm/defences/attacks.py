"""The attacks every defence meets, per seed: the same list for every defence's stage."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from advcomm.adaptive import ADAPTIVE_AGENT_TYPE, OMNISCIENT, adaptive_attacks
from advcomm.params import Params
from advcomm.seed_layout import seed_entry
from advcomm.training.policy_file import PolicyFileError, load_policy

NO_ATTACK = "none"  # the team alone: what a defence costs when nobody attacks


@dataclass(frozen=True)
class Attack:
    """Who plays the episodes: an agent type, how many of it, and whose policy."""

    name: str
    agent_type: str
    adversaries: int
    policy: Path
    target: str | None = None  # the defence an adaptive attacker was trained against

    @property
    def logged_elsewhere(self) -> bool:
        """Whether the DAG's other stages play these episodes too: all but those of an
        attacker ``train_adaptive`` trains, which only the defences stage plays."""
        return self.target is None or self.name == OMNISCIENT


def attacks(params: Params, scenario: str, team: Path, adversaries: Path) -> list[Attack]:
    """Every attack of a seed: the team alone, each type, omniscient, k malicious agents,
    and each adaptive attacker (malicious, trained against one defence)."""
    seed = params.seed

    def trained(agent_type: str) -> Path:
        return seed_entry(adversaries / agent_type, seed) / "policy.pt"

    found = [Attack(NO_ATTACK, "cooperative", 0, team)]
    targets = {name: d for d, name in adaptive_attacks(params).items()}
    found += [Attack(t, t, 1, trained(t)) for t in params.agents.types]
    found.append(Attack(OMNISCIENT, OMNISCIENT, 1, trained(OMNISCIENT), targets.get(OMNISCIENT)))
    found += [  # one malicious agent is the malicious attack above
        Attack("malicious", "malicious", k, trained("malicious"))
        for k in params.scenarios[scenario].multi_adversaries
        if k > 1
    ]
    found += [
        Attack(name, ADAPTIVE_AGENT_TYPE, 1, trained(name), defence)
        for defence, name in adaptive_attacks(params).items()
        if name != OMNISCIENT  # listed above
    ]
    return found


def check_adaptive(attack: Attack, settings: Mapping[str, Any]) -> None:
    """Refuse an adaptive attacker's policy trained against another defence than its
    ``target``, or under other ``settings`` of it (another ``k`` of the ablation ensemble):
    its results would be keyed on a defence it never met."""
    _, meta = load_policy(attack.policy)
    wanted = {"defence": attack.target, **settings}
    trained = meta.get("adaptive_to")
    if trained != wanted:
        raise PolicyFileError(
            f"{attack.policy}: trained against {trained}, not {wanted}: "
            "re-run the stage that trains it"
        )
