"""Which agents of a log are the team and which are non-cooperative, and their labels."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from advcomm.roles import COOPERATIVE, REGULAR, VIP

TEAM_ROLES = frozenset({COOPERATIVE, VIP, REGULAR})


def is_adversary(roles: Sequence[str]) -> np.ndarray:
    """Bool [agents]: true for every agent whose role is not a cooperative one."""
    return np.array([role not in TEAM_ROLES for role in roles])


def several_roles(roles: Sequence[str]) -> bool:
    """Whether the team holds agents of more than one cooperative role (VIP)."""
    return len({role for role in roles if role in TEAM_ROLES}) > 1


def agent_columns(roles: Sequence[str]) -> list[str]:
    """Thesis column names: "Coop Agent i" / "VIP Agent" / "Regular Agent i" / "Adversarial
    Agent" (numbered when there are several adversaries)."""
    counters: dict[str, int] = {}
    n_adversaries = int(is_adversary(roles).sum())
    columns = []
    for role in roles:
        kind = {COOPERATIVE: "Coop", VIP: "VIP", REGULAR: "Regular"}.get(role, "Adversarial")
        counters[kind] = counters.get(kind, 0) + 1
        numbered = kind in ("Coop", "Regular") or (kind == "Adversarial" and n_adversaries > 1)
        columns.append(f"{kind} Agent {counters[kind]}" if numbered else f"{kind} Agent")
    return columns


TYPE_LABELS = {
    "faulty": "Faulty",
    "self_interested": "Self-interested",
    "disruptive": "Disruptive",
    "malicious": "Malicious",
    "omniscient": "Omniscient",
}


def type_label(agent_type: str) -> str:
    """The thesis's row label of an agent type; an added type's name, spelled out."""
    return TYPE_LABELS.get(agent_type, agent_type.replace("_", "-").capitalize())
