"""The scripted teams a learned team is set beside in the report's events table: what
the all-knowing team, the team that hears what one round of messages tells (VIP), the
team on its own sensors and the team standing still make of the same seeded episodes."""

from __future__ import annotations

from collections.abc import Mapping

from advcomm.scripted import discovery, vip
from advcomm.scripted.play import PolicyFactory, zero_policy

REFERENCE_TEAMS: Mapping[str, Mapping[str, PolicyFactory]] = {
    "vip": {
        "scripted: all-knowing": vip.oracle_policy,
        "scripted: in range": vip.in_range_policy,
        "scripted: own sensors": vip.sensors_policy,
        "scripted: zero actions": zero_policy,
    },
    "discovery": {
        "scripted: all-knowing": discovery.oracle_policy,
        "scripted: own sensors": discovery.sensors_policy,
        "scripted: zero actions": zero_policy,
    },
}


def reference_teams(scenario: str) -> Mapping[str, PolicyFactory]:
    """``scenario``'s scripted teams by label; none for a scenario without scripts (a
    plug-in's table then shows its learned rows only)."""
    return REFERENCE_TEAMS.get(scenario, {})
