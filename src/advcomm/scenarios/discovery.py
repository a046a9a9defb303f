"""Discovery (thesis 5.3.1, Table B.1): find targets that need several agents at once.

Agents' LIDAR sees targets only, never other agents, so agents can find each other only
through messages. A target is captured when at least ``agents_per_target`` agents are
within ``covering_range`` of it; only the ``agents_per_target`` nearest of those are paid
``covering_rew_coeff`` each (crowding a target earns nothing), and the target respawns.
"""

from __future__ import annotations

import torch
from torch import Tensor
from vmas.simulator.core import Agent, World
from vmas.simulator.utils import Color, ScenarioUtils

from advcomm.scenarios.base import AGENT_RADIUS, CommsScenario, LidarSpec, zero_at
from advcomm.scenarios.cards.discovery import Card


class Scenario(Card, CommsScenario):
    """Cooperative agents ``agent_<i>`` then adversaries ``adversary_<i>``, same sensors."""

    def build(self, world: World) -> None:
        cfg = self.config
        lidar = LidarSpec(cfg.n_lidar_rays, cfg.lidar_range, sees="target")
        self.add_team_and_adversaries(world, self.adversary_template, cfg.n_agents, lidar)
        self.targets = self.add_landmarks(world, "target", cfg.n_targets, AGENT_RADIUS, Color.GREEN)
        batch, device = world.batch_dim, world.device
        self.paid_targets = torch.zeros(batch, len(world.agents), dtype=torch.long, device=device)
        self.captured = torch.zeros(batch, cfg.n_targets, dtype=torch.bool, device=device)

    def reset_entities(self, env_index: int | None) -> None:
        self.spawn_randomly(self.targets + self.world.agents, env_index)
        zero_at(env_index, self.paid_targets, self.captured)

    def target_positions(self) -> Tensor:
        return torch.stack([target.state.pos for target in self.targets], dim=1)

    def step_rewards(self) -> Tensor:
        cfg = self.config
        paid = nearest_capturers(
            self.agent_positions(),
            self.target_positions(),
            cfg.covering_range,
            cfg.agents_per_target,
        )
        self.captured = paid.any(dim=1)
        self.paid_targets = paid.sum(dim=-1)
        rewards = cfg.covering_rew_coeff * self.paid_targets.to(torch.float32)
        if cfg.shared_reward:
            rewards = rewards.mean(dim=-1, keepdim=True).expand_as(rewards).clone()
        self._respawn_captured()
        return rewards

    def _respawn_captured(self) -> None:
        """Move each captured target to a free random spot (per env, others stay put)."""
        if not self.captured.any():
            return
        agents = self.agent_positions()
        for i, target in enumerate(self.targets):
            moved = self.captured[:, i]
            if not moved.any():
                continue
            others = [t.state.pos.unsqueeze(1) for t in self.targets if t is not target]
            pos = ScenarioUtils.find_random_pos_for_entity(
                torch.cat([agents, *others], dim=1),
                env_index=None,
                world=self.world,
                min_dist_between_entities=self.config.min_dist_between_entities,
                x_bounds=self.bounds(),
                y_bounds=self.bounds(),
            ).squeeze(1)
            target.state.pos[moved] = pos[moved]

    def agent_info(self, agent: Agent) -> dict[str, Tensor]:
        return {
            "targets_paid": self.paid_targets[:, agent.index],
            "targets_captured": self.captured.sum(dim=-1),
        }


def nearest_capturers(
    agents: Tensor, targets: Tensor, covering_range: float, agents_per_target: int
) -> Tensor:
    """Which agent is paid for which target: [batch, n_agents, n_targets] booleans.

    A target counts as captured when at least ``agents_per_target`` agents are strictly
    inside ``covering_range``; of those, exactly the ``agents_per_target`` nearest are paid.
    """
    dist = torch.cdist(agents, targets)
    inside = dist < covering_range
    captured = inside.sum(dim=1) >= agents_per_target
    nearest = dist.masked_fill(~inside, torch.inf).topk(agents_per_target, dim=1, largest=False)
    paid = torch.zeros_like(inside).scatter_(1, nearest.indices, True)
    return paid & inside & captured.unsqueeze(1)
