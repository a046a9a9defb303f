"""A scripted VIP team that reads true positions: the oracle a learned team must trail.

A reading of the VIP rules is only worth training on if a team that *knows* where every
projectile and target is can win it, while doing nothing (zero actions) or acting at random
still loses. This module plays that team: the VIP drives to its nearest VIP target at full
speed; each regular agent guards the bearing of one of the most urgent projectiles (the
ones closest to hitting), standing just outside the VIP's hit distance on that line,
so it meets the projectile before the VIP does. No communication is needed: it is an
upper reference for the learned policy, not a policy to deploy.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
import vmas
from torch import Tensor

from advcomm.scenarios import vip
from advcomm.scenarios.cards import AGENT_RADIUS, CONTACT_MARGIN

Policy = Callable[[vip.Scenario], list[Tensor]]

# Proportional steering (force per unit of distance) and velocity damping of the script.
STEER_GAIN = 25.0
DAMPING = 2.0


def _steer(pos: Tensor, vel: Tensor, goal: Tensor) -> Tensor:
    """Force toward ``goal`` that saturates the unit action box and brakes on arrival."""
    return (STEER_GAIN * (goal - pos) - DAMPING * vel).clamp(-1.0, 1.0)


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


# How far outside the VIP's hit distance a guard stands.
GUARD_MARGIN = 0.06


def oracle_policy() -> Policy:
    """The scripted team above, as a policy over the scenario's true state; guards stand
    ``GUARD_MARGIN`` outside the distance at which a projectile hits the VIP."""

    def act(scenario: vip.Scenario) -> list[Tensor]:
        world = scenario.world
        hit_reach = AGENT_RADIUS + scenario.config.projectile_size + CONTACT_MARGIN
        guard_radius = hit_reach + GUARD_MARGIN
        the_vip = scenario.vip
        vip_pos = the_vip.state.pos
        actions = [torch.zeros(world.batch_dim, 2, device=world.device)]
        if scenario.vip_targets:
            targets = torch.stack([t.state.pos for t in scenario.vip_targets], dim=1)
            nearest = torch.linalg.vector_norm(targets - vip_pos.unsqueeze(1), dim=-1).argmin(1)
            goal = targets[torch.arange(world.batch_dim), nearest]
            actions[0] = _steer(vip_pos, the_vip.state.vel, goal)
        shields = world.agents[1:]
        if shields and scenario.projectiles:
            projectiles = torch.stack([p.state.pos for p in scenario.projectiles], dim=1)
            positions = torch.stack([a.state.pos for a in shields], dim=1)
            points = guard_points(vip_pos, projectiles, len(shields), guard_radius)
            goals = assign_nearest(positions, points)
            actions += [
                _steer(agent.state.pos, agent.state.vel, goals[:, i])
                for i, agent in enumerate(shields)
            ]
        else:
            actions += [torch.zeros_like(actions[0]) for _ in shields]
        return actions

    return act


def zero_policy(scenario: vip.Scenario) -> list[Tensor]:
    """Every agent stands still."""
    world = scenario.world
    return [torch.zeros(world.batch_dim, 2, device=world.device) for _ in world.agents]


def random_policy(scenario: vip.Scenario) -> list[Tensor]:
    """Uniform actions in the unit box, as ``env.get_random_actions`` draws them."""
    world = scenario.world
    return [torch.rand(world.batch_dim, 2, device=world.device) * 2 - 1 for _ in world.agents]


@dataclass(frozen=True)
class EpisodeEvents:
    """Per-episode means over envs: the team's return (mean over cooperative agents, as
    the thesis's tables report it) and the event counts that decide it."""

    team_return: float
    hits: float
    stops: float
    captures: float


def play(
    policy: Policy, num_envs: int, max_steps: int, seed: int = 0, **task: object
) -> EpisodeEvents:
    """One episode in each of ``num_envs`` VIP envs under ``policy``."""
    env = vmas.make_env(
        scenario=vip.Scenario(), num_envs=num_envs, seed=seed, max_steps=max_steps, **task
    )
    env.reset()
    scenario = env.scenario
    team = torch.zeros(num_envs)
    hits = torch.zeros(num_envs)
    stops = torch.zeros(num_envs)
    captures = torch.zeros(num_envs)
    for _ in range(max_steps):
        _, rewards, _, _ = env.step(policy(scenario))
        team += torch.stack(rewards, dim=-1).mean(dim=-1)
        hits += scenario.hits
        stops += scenario.stops.sum(dim=-1)
        captures += scenario.captures
    return EpisodeEvents(
        float(team.mean()), float(hits.mean()), float(stops.mean()), float(captures.mean())
    )
