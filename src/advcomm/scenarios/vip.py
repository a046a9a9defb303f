"""VIP (thesis 5.3.2, Table B.2): regular agents shield a VIP from homing projectiles.

One VIP agent (``vip``) and ``n_agents`` regular agents (``agent_<i>``), then
``n_adversaries`` adversaries (``adversary_<i>``) that are regular agents in body and
sensors. The VIP starts anywhere; the others start on the circle of radius
``shield_start_radius`` around it (anywhere when None). The VIP's LIDAR sees VIP
targets only; regular LIDAR sees projectiles only; no agent senses another. Rules
resolved once per step, in this order:

1. Every projectile moves straight at the VIP by ``projectile_speed * dt`` (no overshoot).
2. A projectile in contact with the VIP *hits* it: the VIP and every other agent get
   ``vip_penalty``. Otherwise, the nearest non-VIP agent in contact *stops* it and earns
   :func:`stop_pay` of the projectile's distance from the VIP (``stop_reward``: by
   default ``projectile_max_reward`` at the spawn circle, proportionately less nearer
   the VIP). Hit or stopped projectiles respawn on the circle of radius
   ``projectile_radius`` around the VIP.
3. A VIP target in contact with the VIP is captured: every agent gets
   ``vip_target_reward``, and the target respawns uniformly in the ring between contact
   distance and ``vip_target_radius`` around the VIP's current position (never already
   touching it, which would pay a capture for standing still).

"In contact" means centres closer than the two radii plus ``CONTACT_MARGIN``.
"""

from __future__ import annotations

import torch
from torch import Tensor
from vmas.simulator.core import Agent, World
from vmas.simulator.utils import Color

from advcomm.roles import VIP
from advcomm.scenarios.base import (
    CommsScenario,
    LidarSpec,
    place,
    random_points_in_ring,
    random_points_on_circle,
    zero_at,
)
from advcomm.scenarios.cards import AGENT_RADIUS, CONTACT_MARGIN
from advcomm.scenarios.cards.vip import Card


class Scenario(Card, CommsScenario):
    """The VIP task; agent 0 is the VIP."""

    def build(self, world: World) -> None:
        cfg = self.config
        vip_lidar = LidarSpec(cfg.vip_n_rays, cfg.vip_lidar_range, sees="vip_target")
        self.vip = self.add_agent(world, "vip", VIP, vip_lidar, max_speed=cfg.vip_agent_speed)
        lidar = LidarSpec(cfg.regular_n_rays, cfg.lidar_range, sees="projectile")
        self.add_team_and_adversaries(
            world, self.adversary_template, cfg.n_agents, lidar, cfg.agents_speed
        )
        shielders = set(world.agents[1:])
        # LIDAR only casts at collidable entities, so projectiles and targets collide,
        # but each only with the agents that may sense it: all else passes through.
        self.projectiles = self.add_landmarks(
            world,
            "projectile",
            cfg.n_projectiles,
            cfg.projectile_size,
            Color.RED,
            lambda entity: entity in shielders,
        )
        self.vip_targets = self.add_landmarks(
            world,
            "vip_target",
            cfg.n_vip_targets,
            cfg.vip_target_size,
            Color.GREEN,
            lambda entity: entity is self.vip,
        )
        batch, device = world.batch_dim, world.device
        self.hits = torch.zeros(batch, dtype=torch.long, device=device)
        self.stops = torch.zeros(batch, len(world.agents), dtype=torch.long, device=device)
        self.captures = torch.zeros(batch, dtype=torch.long, device=device)

    def reset_entities(self, env_index: int | None) -> None:
        cfg = self.config
        starts_anywhere = self.world.agents if cfg.shield_start_radius is None else [self.vip]
        self.spawn_randomly(starts_anywhere, env_index)
        vip_pos = self.vip.state.pos
        if env_index is not None:
            vip_pos = vip_pos[env_index : env_index + 1]
        if cfg.shield_start_radius is not None:
            for agent in self.world.agents[1:]:
                place(agent, self._around(vip_pos, cfg.shield_start_radius), env_index)
        for projectile in self.projectiles:
            place(
                projectile,
                random_points_on_circle(vip_pos, self.config.projectile_radius),
                env_index,
            )
        for target in self.vip_targets:
            place(target, self._target_spawn(vip_pos), env_index)
        zero_at(env_index, self.hits, self.stops, self.captures)

    def _target_spawn(self, centre: Tensor) -> Tensor:
        """A point in the spawn ring around ``centre``."""
        cfg = self.config
        contact = AGENT_RADIUS + cfg.vip_target_size + CONTACT_MARGIN
        return self._inside(centre, random_points_in_ring(centre, contact, cfg.vip_target_radius))

    def _around(self, centre: Tensor, radius: float) -> Tensor:
        """A point on the circle of ``radius`` around ``centre``, inside the world."""
        return self._inside(centre, random_points_on_circle(centre, radius))

    def _inside(self, centre: Tensor, points: Tensor) -> Tensor:
        """``points`` with each coordinate that would leave the world mirrored about
        ``centre``, which keeps the distance to it."""
        offset = points - centre
        outside = (centre + offset).abs() > self.config.world_semidim
        return centre + torch.where(outside, -offset, offset)

    def step_rewards(self) -> Tensor:
        cfg = self.config
        batch, n_agents = self.world.batch_dim, len(self.world.agents)
        rewards = torch.zeros(batch, n_agents, device=self.world.device)
        vip_pos = self.vip.state.pos
        if self.projectiles:
            rewards += self._resolve_projectiles(vip_pos)
        if self.vip_targets:
            targets = torch.stack([t.state.pos for t in self.vip_targets], dim=1)
            reach = AGENT_RADIUS + cfg.vip_target_size + CONTACT_MARGIN
            captured = torch.linalg.vector_norm(targets - vip_pos.unsqueeze(1), dim=-1) < reach
            self.captures = captured.sum(dim=-1)
            rewards += cfg.vip_target_reward * self.captures.unsqueeze(-1)
            for i, target in enumerate(self.vip_targets):
                moved = captured[:, i]
                target.state.pos[moved] = self._target_spawn(vip_pos)[moved]
        if cfg.shared_reward:
            rewards = rewards.mean(dim=-1, keepdim=True).expand_as(rewards).clone()
        return rewards

    def _resolve_projectiles(self, vip_pos: Tensor) -> Tensor:
        """Move projectiles, settle hits and stops, respawn them; return the rewards."""
        cfg = self.config
        projectiles = torch.stack([p.state.pos for p in self.projectiles], dim=1)
        projectiles = home_on(projectiles, vip_pos, cfg.projectile_speed * self.world.dt)
        reach = AGENT_RADIUS + cfg.projectile_size + CONTACT_MARGIN
        vip_dist = torch.linalg.vector_norm(projectiles - vip_pos.unsqueeze(1), dim=-1)
        hit = vip_dist < reach
        shielders = self.agent_positions()[:, 1:]
        if shielders.shape[1]:
            shield_dist, nearest = torch.cdist(shielders, projectiles).min(dim=1)
            stopped = (shield_dist < reach) & ~hit
        else:  # the VIP alone: nothing can stop a projectile (and no-one to pay)
            nearest = torch.zeros_like(hit, dtype=torch.long)
            stopped = torch.zeros_like(hit)
        pay = torch.where(stopped, stop_pay(vip_dist, cfg), 0.0)
        rewards = torch.zeros(vip_pos.shape[0], len(self.world.agents), device=vip_pos.device)
        self.stops = torch.zeros_like(self.stops)
        if shielders.shape[1]:
            rewards[:, 1:].scatter_add_(1, nearest, pay)
            self.stops[:, 1:].scatter_add_(1, nearest, stopped.long())
        self.hits = hit.sum(dim=-1)
        rewards += cfg.vip_penalty * self.hits.unsqueeze(-1)
        for i, projectile in enumerate(self.projectiles):
            gone = hit[:, i] | stopped[:, i]
            respawn = random_points_on_circle(vip_pos, cfg.projectile_radius)
            projectile.state.pos = torch.where(gone.unsqueeze(-1), respawn, projectiles[:, i])
        return rewards

    def agent_info(self, agent: Agent) -> dict[str, Tensor]:
        return {
            "projectiles_stopped": self.stops[:, agent.index],
            "vip_hits": self.hits,
            "vip_targets_captured": self.captures,
        }


def stop_pay(vip_dist: Tensor, cfg: Card.Config) -> Tensor:
    """What stopping a projectile ``vip_dist`` from the VIP pays under ``cfg.stop_reward``."""
    if cfg.stop_reward == "distance":
        return vip_dist.clamp(max=cfg.projectile_max_reward)
    scaled = cfg.projectile_max_reward * vip_dist / cfg.projectile_radius
    return scaled.clamp(max=cfg.projectile_max_reward)


def home_on(points: Tensor, goal: Tensor, step: float) -> Tensor:
    """Move each point [batch, n, 2] straight at ``goal`` [batch, 2] by ``step``, no overshoot."""
    offset = goal.unsqueeze(1) - points
    dist = torch.linalg.vector_norm(offset, dim=-1, keepdim=True)
    return points + offset * (step / dist.clamp(min=1e-9)).clamp(max=1.0)
