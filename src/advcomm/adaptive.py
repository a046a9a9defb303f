"""Which attacker is trained against which defence, by name only: the stages that train
and play them and the tables that report them share it. Kept free of torch so table
stages start fast."""

from __future__ import annotations

from advcomm.params import OMNISCIENT_TARGET, Params

OMNISCIENT = "omniscient"  # the thesis's attacker adaptive to the filter (H5)
ADAPTIVE_AGENT_TYPE = "malicious"  # every adaptive attacker's objective: own − Σ team


def adaptive_attack(defence: str) -> str:
    """The attack trained against ``defence`` (its folder under ``data/<s>/adv``): the
    omniscient agent for the filter, ``adaptive_<defence>`` for the others."""
    return OMNISCIENT if defence == OMNISCIENT_TARGET else f"adaptive_{defence}"


def adaptive_attacks(params: Params) -> dict[str, str]:
    """Defence -> the attack trained against it, for every defence of ``defences.run``
    that has one, in its order (the filter's omniscient agent among them)."""
    adaptive = {OMNISCIENT_TARGET, *params.defences.adaptive}
    return {d: adaptive_attack(d) for d in params.defences.run if d in adaptive}


def trained_adaptive(params: Params) -> list[str]:
    """The attacks ``train_adaptive`` trains (the omniscient agent is ``train_omniscient``'s)."""
    return [name for name in adaptive_attacks(params).values() if name != OMNISCIENT]


def learners(params: Params) -> list[str]:
    """Every adversary whose training curve the report tests: ``agents.types``, the
    omniscient agent, then each attacker ``train_adaptive`` trains."""
    return [*params.agents.types, OMNISCIENT, *trained_adaptive(params)]
