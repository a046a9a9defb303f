"""Scripted Discovery teams: one that knows every target and teammate, one on its own
LIDAR only.

The all-knowing team pairs agents up each step: of the targets not yet taken, the one
whose two nearest free agents are closest in all gets those two, until fewer than
``agents_per_target`` agents are free; a leftover agent heads for the nearest target
not taken. It knows where its teammates are, which the thesis's agents can only learn
from messages. The sensors-only team gives each agent what its own LIDAR sees: it goes
to the nearest target within ``lidar_range`` and waits there for a partner to find it;
seeing none, it explores on a straight heading, turning inward at the walls.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor

from advcomm.scenarios import discovery
from advcomm.scenarios.cards import AGENT_RADIUS
from advcomm.scripted.play import Policy, nearest_to, steer, steer_each

# How far ahead of itself an exploring agent aims, and how near a wall it turns.
EXPLORE_STEP = 0.5
WALL_MARGIN = 0.15


def pair_up(agents: Tensor, targets: Tensor, per_target: int) -> Tensor:
    """Each agent's goal [batch, n_agents, 2]: targets handed out greedily to the
    ``per_target`` free agents nearest them (the cheapest target first); agents left
    over go to their nearest target not handed out."""
    batch, n_agents, _ = agents.shape
    rows = torch.arange(batch, device=agents.device)
    dist = torch.cdist(targets, agents)  # [batch, targets, agents]
    free = torch.ones(batch, n_agents, dtype=torch.bool, device=agents.device)
    open_targets = torch.ones(batch, targets.shape[1], dtype=torch.bool, device=agents.device)
    goals = agents.clone()
    for _ in range(n_agents // per_target):
        near = dist.masked_fill(~free.unsqueeze(1), math.inf).topk(per_target, largest=False)
        cost = near.values.sum(-1).masked_fill(~open_targets, math.inf)  # [batch, targets]
        target = cost.argmin(dim=1)
        chosen = near.indices[rows, target]  # [batch, per_target]
        for k in range(per_target):
            goals[rows, chosen[:, k]] = targets[rows, target]
            free[rows, chosen[:, k]] = False
        open_targets[rows, target] = False
    leftover = dist.masked_fill(~open_targets.unsqueeze(-1), math.inf).argmin(dim=1)
    spare = targets.gather(1, leftover.unsqueeze(-1).expand(-1, -1, 2))  # [batch, agents, 2]
    return torch.where(free.unsqueeze(-1), spare, goals)


def oracle_policy() -> Policy:
    """The all-knowing team above, as a policy over the scenario's true state."""

    def act(scenario: discovery.Scenario) -> list[Tensor]:
        agents = scenario.world.agents
        goals = pair_up(
            scenario.agent_positions(),
            scenario.target_positions(),
            scenario.config.agents_per_target,
        )
        return steer_each(agents, goals)

    return act


def sensors_policy(seed: int = 0) -> Policy:
    """The team without messages: each agent on its own LIDAR, exploring when it sees no
    target (headings drawn from ``seed``, kept between steps)."""
    generator = torch.Generator().manual_seed(seed)
    headings: list[Tensor] = []

    def turn_inward(pos: Tensor, heading: Tensor, bound: float) -> Tensor:
        """A fresh random heading wherever the agent is at a wall and heads out."""
        draw = torch.rand(pos.shape[0], generator=generator) * 2 * math.pi
        fresh = torch.stack([draw.cos(), draw.sin()], dim=-1).to(pos)
        fresh = torch.where(pos.sign() * fresh > 0, -fresh, fresh)  # point it inward
        at_wall = (pos.abs() > bound) & (pos.sign() * heading > 0)
        return torch.where(at_wall.any(-1, keepdim=True), fresh, heading)

    def act(scenario: discovery.Scenario) -> list[Tensor]:
        agents = scenario.world.agents
        if not headings:
            draw = torch.rand(len(agents), scenario.world.batch_dim, generator=generator)
            angle = draw * 2 * math.pi
            headings.extend(torch.stack([angle.cos(), angle.sin()], dim=-1))
        targets = scenario.target_positions()
        bound = scenario.config.world_semidim - AGENT_RADIUS - WALL_MARGIN
        actions = []
        for i, agent in enumerate(agents):
            pos, vel = agent.state.pos, agent.state.vel
            headings[i] = turn_inward(pos, headings[i].to(pos), bound)
            seen_goal, seen = nearest_to(pos, targets, scenario.config.lidar_range)
            explore = (pos + EXPLORE_STEP * headings[i]).clamp(-bound, bound)
            goal = torch.where(seen.unsqueeze(-1), seen_goal, explore)
            actions.append(steer(pos, vel, goal))
        return actions

    return act
