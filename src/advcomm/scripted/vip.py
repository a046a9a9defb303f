"""Scripted VIP teams: the all-knowing one a learned team must trail, one whose shields
act on their own LIDAR only, and scripted adversaries with stakes of their own.

The all-knowing team: the VIP drives to its nearest VIP target at full speed; each
regular agent guards the bearing of one of the most urgent projectiles (the ones closest
to hitting), standing on that line where a stop pays well (:func:`guard_reach`), so it
meets the projectile before the VIP does. It knows where the VIP is, which the thesis's agents can
only learn from messages. The sensors-only team keeps the VIP and gives each shield only
what its own LIDAR sees: it chases the nearest projectile within ``lidar_range`` and
otherwise brakes where it is. The added agent (``adversary_0``, when the scenario has
one) is a shield of the team, a self-interested chaser of projectiles, or a disruptive
agent that keeps away from them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Literal

import torch
from torch import Tensor
from vmas.simulator.core import Agent

from advcomm.scenarios import vip
from advcomm.scenarios.cards import AGENT_RADIUS, CONTACT_MARGIN
from advcomm.scripted.play import Policy, brake, nearest_to, steer, steer_each

# What the added agent does: join the guards, chase projectiles, or keep away from them.
AddedAgent = Literal["shield", "self_interested", "disruptive"]
# How far outside the VIP's hit distance a guard stands when a stop pays the distance.
GUARD_MARGIN = 0.06
# Where a guard stands, as a share of the spawn radius, when a stop pays in proportion to
# the distance: 0.7 earned most of 0.3, 0.5, 0.7 and 1.0 at spawn 0.5 (docs/decisions.md).
PROPORTIONAL_REACH = 0.7
# How far ahead of itself a disruptive agent aims, away from the nearest projectile.
FLEE_STEP = 0.5


def guard_points(vip_pos: Tensor, projectiles: Tensor, n_guards: int, radius: float) -> Tensor:
    """Where ``n_guards`` shields stand, [batch, n_guards, 2]: on the VIP→projectile line,
    ``radius`` from the VIP, for the projectiles nearest the VIP (most urgent first); guards
    beyond the projectile count repeat the most urgent bearing."""
    offset = projectiles - vip_pos.unsqueeze(1)
    dist = torch.linalg.vector_norm(offset, dim=-1)
    order = dist.argsort(dim=1)
    picks = order[:, torch.arange(n_guards, device=order.device) % order.shape[1]]
    chosen = offset.gather(1, picks.unsqueeze(-1).expand(-1, -1, 2))
    chosen_dist = dist.gather(1, picks).unsqueeze(-1).clamp(min=1e-9)
    stand = torch.minimum(chosen_dist, torch.full_like(chosen_dist, radius))
    return vip_pos.unsqueeze(1) + chosen / chosen_dist * stand


def assign_nearest(guards: Tensor, points: Tensor) -> Tensor:
    """Give each guard [batch, g, 2] one of ``points`` [batch, g, 2] greedily by distance,
    so shields do not cross over each other; returns the assigned points [batch, g, 2]."""
    batch, g, _ = guards.shape
    cost = torch.cdist(guards, points)
    taken = torch.zeros(batch, g, dtype=torch.bool, device=guards.device)
    out = torch.empty_like(points)
    rows = torch.arange(batch, device=guards.device)
    for guard in range(g):
        choice = cost[:, guard].masked_fill(taken, float("inf")).argmin(dim=1)
        taken[rows, choice] = True
        out[:, guard] = points[rows, choice]
    return out


def _vip_action(scenario: vip.Scenario) -> Tensor:
    """The VIP drives to its nearest target (its own LIDAR sees them: no messages)."""
    the_vip = scenario.vip
    if not scenario.vip_targets:
        return torch.zeros_like(the_vip.state.pos)
    targets = torch.stack([t.state.pos for t in scenario.vip_targets], dim=1)
    goal, _ = nearest_to(the_vip.state.pos, targets)
    return steer(the_vip.state.pos, the_vip.state.vel, goal)


def _projectiles(scenario: vip.Scenario) -> Tensor:
    """Every projectile's position, [batch, projectiles, 2]."""
    return torch.stack([p.state.pos for p in scenario.projectiles], dim=1)


def guard_reach(cfg: vip.Scenario.Config) -> float:
    """How far from the VIP the all-knowing guards stand: where a stop pays more the
    farther out it is, well out toward the spawn circle; otherwise just outside the VIP's
    hit distance, where a guard covers the most bearings."""
    if cfg.stop_reward == "proportional":
        return PROPORTIONAL_REACH * cfg.projectile_radius
    return AGENT_RADIUS + cfg.projectile_size + CONTACT_MARGIN + GUARD_MARGIN


def _guard_actions(
    scenario: vip.Scenario, guards: Sequence[Agent], reach: float | None
) -> list[Tensor]:
    """The all-knowing guards: each takes one urgent bearing, assigned by distance, and
    stands ``reach`` out on it (None: what pays best under the stop rule)."""
    if reach is None:
        reach = guard_reach(scenario.config)
    vip_pos = scenario.vip.state.pos
    positions = torch.stack([a.state.pos for a in guards], dim=1)
    points = guard_points(vip_pos, _projectiles(scenario), len(guards), reach)
    goals = assign_nearest(positions, points)
    return steer_each(guards, goals)


def _sensing_shield(scenario: vip.Scenario, agent: Agent) -> Tensor:
    """A shield on its own LIDAR: chase the nearest projectile in range, else brake."""
    pos, vel = agent.state.pos, agent.state.vel
    goal, seen = nearest_to(pos, _projectiles(scenario), scenario.config.lidar_range)
    return torch.where(seen.unsqueeze(-1), steer(pos, vel, goal), brake(vel))


def _chaser(scenario: vip.Scenario, agent: Agent) -> Tensor:
    """Self-interested: run at the nearest projectile wherever it is, ignoring the VIP."""
    goal, _ = nearest_to(agent.state.pos, _projectiles(scenario))
    return steer(agent.state.pos, agent.state.vel, goal)


def _avoider(scenario: vip.Scenario, agent: Agent) -> Tensor:
    """Disruptive: move straight away from the nearest projectile, staying in the world."""
    pos = agent.state.pos
    nearest, _ = nearest_to(pos, _projectiles(scenario))
    away = pos - nearest
    away = away / torch.linalg.vector_norm(away, dim=-1, keepdim=True).clamp(min=1e-9)
    bound = scenario.config.world_semidim - AGENT_RADIUS
    goal = (pos + FLEE_STEP * away).clamp(-bound, bound)
    return steer(pos, agent.state.vel, goal)


def _split(scenario: vip.Scenario, added: AddedAgent) -> tuple[list[Agent], list[Agent]]:
    """The shields that act as the team does, and the added agents that act otherwise."""
    shields = scenario.world.agents[1:]
    if added == "shield":
        return list(shields), []
    n_team = scenario.config.n_agents
    return list(shields[:n_team]), list(shields[n_team:])


# How an added agent that is not a shield acts.
ADDED: dict[str, Callable[[vip.Scenario, Agent], Tensor]] = {
    "self_interested": _chaser,
    "disruptive": _avoider,
}


def oracle_policy(added: AddedAgent = "shield", reach: float | None = None) -> Policy:
    """The all-knowing team above, as a policy over the scenario's true state; an added
    agent joins the guards or acts as ``added`` says; guards stand ``reach`` from the VIP
    (None: :func:`guard_reach`)."""

    def act(scenario: vip.Scenario) -> list[Tensor]:
        team, others = _split(scenario, added)
        actions = [_vip_action(scenario)]
        if not scenario.projectiles:
            return actions + [torch.zeros_like(actions[0]) for _ in team + others]
        if team:
            actions += _guard_actions(scenario, team, reach)
        return actions + [ADDED[added](scenario, agent) for agent in others]

    return act


def sensors_policy() -> Policy:
    """The team without messages: the VIP as above, every shield on its own LIDAR."""

    def act(scenario: vip.Scenario) -> list[Tensor]:
        actions = [_vip_action(scenario)]
        shields = scenario.world.agents[1:]
        if not scenario.projectiles:
            return actions + [torch.zeros_like(actions[0]) for _ in shields]
        return actions + [_sensing_shield(scenario, agent) for agent in shields]

    return act


def in_range_policy(added: AddedAgent = "shield") -> Policy:
    """What one round of messages can tell: a shield within ``comms_range`` of the VIP
    hears where it is and guards as the all-knowing team does; a shield out of range acts
    on its own LIDAR, as in :func:`sensors_policy`. An added agent joins them or acts as
    ``added`` says."""

    def act(scenario: vip.Scenario) -> list[Tensor]:
        actions = [_vip_action(scenario)]
        team, others = _split(scenario, added)
        if not scenario.projectiles:
            return actions + [torch.zeros_like(actions[0]) for _ in team + others]
        guarding = _guard_actions(scenario, team, None) if team else []
        vip_pos = scenario.vip.state.pos
        for agent, guard in zip(team, guarding, strict=True):
            gap = torch.linalg.vector_norm(agent.state.pos - vip_pos, dim=-1, keepdim=True)
            hears = gap < scenario.config.comms_range
            actions.append(torch.where(hears, guard, _sensing_shield(scenario, agent)))
        return actions + [ADDED[added](scenario, agent) for agent in others]

    return act
