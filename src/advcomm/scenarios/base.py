"""What every advcomm scenario shares: strict kwargs, roles, adversaries, observations.

A concrete scenario declares its ``Config`` (a pydantic model of its keyword arguments)
and implements ``build`` (add agents and landmarks), ``reset_entities`` (place them) and
``step_rewards`` (the events of one step as a [batch, n_agents] reward table). The base
class turns those into the VMAS hooks, so the two scenarios share no copied code.
"""

from __future__ import annotations

import abc
import re
from collections.abc import Callable
from typing import NamedTuple

import torch
from pydantic import ValidationError
from torch import Tensor
from vmas.simulator.core import Agent, Entity, Landmark, Sphere, World
from vmas.simulator.scenario import BaseScenario
from vmas.simulator.utils import Color, ScenarioUtils

from advcomm.roles import ADVERSARY, COOPERATIVE, REGULAR, VIP
from advcomm.scenarios.cards import AGENT_RADIUS, ScenarioCard, ScenarioConfig
from advcomm.scenarios.lidar import ray_angles, sphere_ray_distances
from advcomm.validation import first_error

ROLE_COLORS: dict[str, tuple[float, float, float]] = {
    COOPERATIVE: Color.BLUE.value,
    REGULAR: Color.BLUE.value,
    VIP: (0.85, 0.65, 0.13),
    ADVERSARY: Color.RED.value,
}


class LidarSpec(NamedTuple):
    """A LIDAR that only sees entities whose name starts with ``sees``: spheres that are
    not agents (landmarks), read for every agent of the spec at once (``lidar.py``)."""

    n_rays: int
    max_range: float
    sees: str


def parse_config(config_cls: type[ScenarioConfig], kwargs: dict, scenario: str) -> ScenarioConfig:
    """Validate scenario kwargs, raising one ``ValueError`` that names the key and value."""
    try:
        return config_cls(**kwargs)
    except ValidationError as err:
        raise ValueError(first_error(err, f"{scenario} scenario")) from None


class LidarGroup(NamedTuple):
    """The agents that carry one LIDAR spec and the spheres it sees (radii ``[S]``)."""

    agents: list[Agent]
    seen: list[Entity]
    radii: Tensor


def lidar_group(world: World, spec: LidarSpec) -> LidarGroup:
    """The group of ``spec``; a spec that would see an agent or a non-sphere is refused,
    because the batched readings treat every seen entity as a sphere nobody carries."""
    agents = [agent for agent in world.agents if agent.lidar == spec]
    seen = [e for e in world.entities if e.name.startswith(spec.sees)]
    for entity in seen:
        if isinstance(entity, Agent) or not isinstance(entity.shape, Sphere):
            raise ValueError(
                f"LIDAR sees={spec.sees!r} matches {entity.name!r}: LIDARs see only "
                "spherical landmarks"
            )
    radii = torch.tensor([e.shape.radius for e in seen], device=world.device)
    return LidarGroup(agents, seen, radii)


def same_tensor(a: Tensor | None, b: Tensor | None) -> bool:
    return a is b or (a is not None and b is not None and torch.equal(a, b))


class CommsScenario(BaseScenario, ScenarioCard, abc.ABC):
    """A VMAS scenario whose agents communicate within ``comms_range`` and carry a role;
    its card (config model, names) comes first in a concrete scenario's bases."""

    # ---- what subclasses implement -------------------------------------------------
    @abc.abstractmethod
    def build(self, world: World) -> None:
        """Add agents (through ``add_agent``) and landmarks to ``world``."""

    @abc.abstractmethod
    def reset_entities(self, env_index: int | None) -> None:
        """Place every entity for a new episode (all envs when ``env_index`` is None)."""

    @abc.abstractmethod
    def step_rewards(self) -> Tensor:
        """Resolve this step's events (captures, hits, respawns); return [batch, n_agents]."""

    def agent_info(self, agent: Agent) -> dict[str, Tensor]:
        """Per-agent diagnostics for VMAS's info dict (event counts of the last step)."""
        return {}

    # ---- shared machinery ----------------------------------------------------------
    def make_world(self, batch_dim: int, device: torch.device, **kwargs) -> World:
        self.config = parse_config(self.Config, kwargs, self.name)
        semidim = self.config.world_semidim
        world = World(
            batch_dim,
            device,
            x_semidim=semidim,
            y_semidim=semidim,
            collision_force=500,
            substeps=2,
            drag=0.25,
        )
        self._roles: list[str] = []
        self.build(world)
        specs = dict.fromkeys(agent.lidar for agent in world.agents)
        self._lidar_groups = {spec: lidar_group(world, spec) for spec in specs}
        self._lidar_cache: dict[LidarSpec, tuple[tuple, Tensor]] = {}
        self._obs_width = 4 + max(agent.n_readings for agent in world.agents)
        self._rewards = torch.zeros(batch_dim, len(world.agents), device=device)
        return world

    def add_agent(
        self,
        world: World,
        name: str,
        role: str,
        lidar: LidarSpec,
        max_speed: float | None = None,
    ) -> Agent:
        """Add a holonomic agent with a role; its index in the world is its index in roles."""
        agent = Agent(
            name=name,
            collide=True,
            shape=Sphere(radius=AGENT_RADIUS),
            color=ROLE_COLORS[role],
            max_speed=max_speed,
        )
        agent.role = role
        agent.index = len(world.agents)
        agent.n_readings = lidar.n_rays
        agent.lidar = lidar
        world.add_agent(agent)
        self._roles.append(role)
        return agent

    def add_team_and_adversaries(
        self,
        world: World,
        role: str,
        count: int,
        lidar: LidarSpec,
        max_speed: float | None = None,
    ) -> None:
        """``count`` agents ``agent_<i>`` of ``role``, then ``n_adversaries`` agents
        ``adversary_<i>`` with the same body and sensors (adversaries always come last)."""
        for i in range(count):
            self.add_agent(world, f"agent_{i}", role, lidar, max_speed)
        for i in range(self.config.n_adversaries):
            self.add_agent(world, f"adversary_{i}", ADVERSARY, lidar, max_speed)

    @staticmethod
    def add_landmarks(
        world: World,
        prefix: str,
        count: int,
        radius: float,
        color: Color,
        collides_with: Callable[[Entity], bool] | None = None,
    ) -> list[Landmark]:
        """``count`` static spheres ``<prefix>_<i>``; ``collides_with`` limits which
        entities touch them (every entity by default). LIDARs see them by ``prefix``."""
        landmarks = [
            Landmark(
                name=f"{prefix}_{i}",
                collide=True,
                movable=False,
                shape=Sphere(radius=radius),
                color=color,
                **({} if collides_with is None else {"collision_filter": collides_with}),
            )
            for i in range(count)
        ]
        for landmark in landmarks:
            world.add_landmark(landmark)
        return landmarks

    @property
    def roles(self) -> tuple[str, ...]:
        """Role of each agent, in the order of ``world.agents`` (adversaries last)."""
        return tuple(self._roles)

    @property
    def comms_range(self) -> float:
        return self.config.comms_range

    def agent_positions(self) -> Tensor:
        """Positions of all agents, [batch, n_agents, 2]."""
        return torch.stack([agent.state.pos for agent in self.world.agents], dim=1)

    def landmark_positions(self) -> dict[str, Tensor]:
        """Landmark positions by kind (name less its ``_<i>`` suffix), {kind: [batch, n, 2]}
        copies in world order, so message logs record any scenario's task unchanged."""
        kinds: dict[str, list[Tensor]] = {}
        for landmark in self.world.landmarks:
            kinds.setdefault(re.sub(r"_\d+$", "", landmark.name), []).append(landmark.state.pos)
        return {kind: torch.stack(pos, dim=1) for kind, pos in kinds.items()}

    def bounds(self) -> tuple[float, float]:
        return (-self.config.world_semidim, self.config.world_semidim)

    def spawn_randomly(self, entities: list[Entity], env_index: int | None) -> None:
        """Place entities uniformly in the world, at least ``min_dist`` apart."""
        ScenarioUtils.spawn_entities_randomly(
            entities=entities,
            world=self.world,
            env_index=env_index,
            min_dist_between_entities=self.config.min_dist_between_entities,
            x_bounds=self.bounds(),
            y_bounds=self.bounds(),
        )

    def reset_world_at(self, env_index: int | None = None) -> None:
        self.reset_entities(env_index)
        zero_at(env_index, self._rewards)

    def post_step(self) -> None:
        self._rewards = self.step_rewards()

    def reward(self, agent: Agent) -> Tensor:
        return self._rewards[:, agent.index]

    def lidar_readings(self, agent: Agent) -> Tensor:
        """``agent``'s LIDAR readings ``[batch, n_rays]``. VMAS asks for each agent's
        observation in turn; the first ask computes the readings of every agent with the
        same LIDAR, and later asks reuse them while no agent or seen entity has moved."""
        group = self._lidar_groups[agent.lidar]
        origins = torch.stack([a.state.pos for a in group.agents], dim=1)
        rotations = torch.stack([a.state.rot for a in group.agents], dim=1)
        centres = torch.stack([e.state.pos for e in group.seen], dim=1) if group.seen else None
        cached = self._lidar_cache.get(agent.lidar)
        state = (origins, rotations, centres)
        if cached is None or not all(map(same_tensor, cached[0], state)):
            readings = sphere_ray_distances(
                origins,
                ray_angles(agent.lidar.n_rays, rotations),
                origins[:, :0] if centres is None else centres,
                group.radii,
                agent.lidar.max_range,
            )
            cached = self._lidar_cache[agent.lidar] = (state, readings)
        return cached[1][:, group.agents.index(agent)]

    def observation(self, agent: Agent) -> dict[str, Tensor]:
        pos, vel = agent.state.pos, agent.state.vel
        obs = torch.cat([pos, vel, self.lidar_readings(agent)], dim=-1)
        padding = obs.new_zeros(obs.shape[0], self._obs_width - obs.shape[-1])
        return {"obs": torch.cat([obs, padding], dim=-1), "pos": pos, "vel": vel}

    def done(self) -> Tensor:
        """Episodes end only by ``max_steps``: captured targets and projectiles respawn."""
        return torch.zeros(self.world.batch_dim, dtype=torch.bool, device=self.world.device)

    def info(self, agent: Agent) -> dict[str, Tensor]:
        return self.agent_info(agent)

    def extra_render(self, env_index: int = 0) -> list:
        """Communication edges, drawn as thin black lines."""
        from vmas.simulator import rendering

        pos = self.agent_positions()[env_index]
        within = torch.cdist(pos, pos) < self.comms_range
        geoms = []
        for i, j in torch.triu(within, diagonal=1).nonzero().tolist():
            line = rendering.Line(pos[i], pos[j], width=1)
            line.set_color(*Color.BLACK.value)
            geoms.append(line)
        return geoms


def zero_at(env_index: int | None, *tensors: Tensor) -> None:
    """Zero per-env state for one env, or for all envs when ``env_index`` is None."""
    for tensor in tensors:
        if env_index is None:
            tensor.zero_()
        else:
            tensor[env_index] = 0


def place(entity: Entity, pos: Tensor, env_index: int | None) -> None:
    """Set ``entity``'s position from [batch or 1, 2] rows, for all envs or one env."""
    entity.set_pos(pos if env_index is None else pos.squeeze(0), batch_index=env_index)


def _unit_vectors(batch: int, device: torch.device) -> Tensor:
    angle = torch.rand(batch, device=device) * (2 * torch.pi)
    return torch.stack([angle.cos(), angle.sin()], dim=-1)


def random_points_on_circle(centre: Tensor, radius: float) -> Tensor:
    """One point per row of ``centre`` [batch, 2], uniform on the circle around it."""
    return centre + radius * _unit_vectors(centre.shape[0], centre.device)


def random_points_in_ring(centre: Tensor, inner: float, outer: float) -> Tensor:
    """One point per row of ``centre`` [batch, 2], uniform (by area) in the ring around it."""
    u = torch.rand(centre.shape[0], 1, device=centre.device)
    distance = (inner**2 + u * (outer**2 - inner**2)).sqrt()
    return centre + distance * _unit_vectors(centre.shape[0], centre.device)
