"""Play a scripted policy for one episode in every env and keep what it earned.

Shared by both scenarios' scripts: a policy is a function of the scenario's true state
that returns one action per agent; :func:`play` steps VMAS with it and sums each agent's
reward and each ``info`` counter over the episode, per env, so a caller can read the
team's return and the events behind it with their spread over envs.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import torch
import vmas
from torch import Tensor
from vmas.simulator.core import Agent

from advcomm.evaluation.roles import is_adversary
from advcomm.scenarios.base import CommsScenario

Policy = Callable[[CommsScenario], list[Tensor]]
# Make a fresh policy for each episode: scripts may keep state (an exploration heading).
PolicyFactory = Callable[[], Policy]

# Proportional steering (force per unit of distance) and velocity damping of the scripts.
STEER_GAIN = 25.0
DAMPING = 2.0


def steer(pos: Tensor, vel: Tensor, goal: Tensor) -> Tensor:
    """Force toward ``goal`` that saturates the unit action box and brakes on arrival."""
    return (STEER_GAIN * (goal - pos) - DAMPING * vel).clamp(-1.0, 1.0)


def steer_each(agents: Sequence[Agent], goals: Tensor) -> list[Tensor]:
    """:func:`steer` for each of ``agents`` toward its goal, ``goals`` [batch, agents, 2]."""
    return [steer(a.state.pos, a.state.vel, goals[:, i]) for i, a in enumerate(agents)]


def brake(vel: Tensor) -> Tensor:
    """Force that stops an agent where it is."""
    return (-DAMPING * vel).clamp(-1.0, 1.0)


def zero_policy() -> Policy:
    """Every agent stands still."""

    def act(scenario: CommsScenario) -> list[Tensor]:
        world = scenario.world
        return [torch.zeros(world.batch_dim, 2, device=world.device) for _ in world.agents]

    return act


def random_policy() -> Policy:
    """Uniform actions in the unit box, as ``env.get_random_actions`` draws them."""

    def act(scenario: CommsScenario) -> list[Tensor]:
        world = scenario.world
        return [torch.rand(world.batch_dim, 2, device=world.device) * 2 - 1 for _ in world.agents]

    return act


def nearest_to(pos: Tensor, points: Tensor, within: float = float("inf")) -> tuple[Tensor, Tensor]:
    """For each env, the point of ``points`` [batch, n, 2] nearest ``pos`` [batch, 2], and
    whether it lies within ``within`` of it."""
    dist = torch.linalg.vector_norm(points - pos.unsqueeze(1), dim=-1)
    nearest = dist.argmin(dim=1)
    rows = torch.arange(len(pos), device=pos.device)
    return points[rows, nearest], dist[rows, nearest] < within


@dataclass(frozen=True)
class Episodes:
    """One episode per env: each agent's return [envs, agents], each ``info`` counter
    summed over steps [envs, agents], and the agents' roles."""

    returns: Tensor
    counters: Mapping[str, Tensor]
    roles: tuple[str, ...]

    @property
    def cooperative(self) -> Tensor:
        """Which agents are the team's, as the evaluation tables count them."""
        return torch.from_numpy(~is_adversary(self.roles))

    def team_returns(self) -> Tensor:
        """Per env, the mean return over the cooperative agents (as the thesis's tables
        report it)."""
        return self.returns[:, self.cooperative].mean(dim=-1)

    @property
    def team_return(self) -> float:
        """The mean over envs of :meth:`team_returns`."""
        return float(self.team_returns().mean())

    def team_return_se(self) -> float:
        """Standard error of :attr:`team_return` over envs."""
        values = self.team_returns()
        return float(values.std() / len(values) ** 0.5)

    def counter(self, name: str, agents: slice | int = slice(None)) -> float:
        """Mean over envs of counter ``name`` summed over ``agents``."""
        values = self.counters[name][:, agents]
        return float(values.reshape(len(values), -1).sum(dim=-1).mean())


def play(
    scenario: CommsScenario,
    policy: Policy,
    num_envs: int,
    max_steps: int,
    seed: int = 0,
    **task: object,
) -> Episodes:
    """One ``max_steps`` episode in each of ``num_envs`` envs of ``scenario`` under
    ``policy`` (seeded: the same seed gives every policy the same starts)."""
    env = vmas.make_env(
        scenario=scenario, num_envs=num_envs, seed=seed, max_steps=max_steps, **task
    )
    env.reset()
    live = env.scenario
    n_agents = len(live.world.agents)
    returns = torch.zeros(num_envs, n_agents)
    counters: dict[str, Tensor] = {}
    for _ in range(max_steps):
        _, rewards, _, infos = env.step(policy(live))
        returns += torch.stack(rewards, dim=-1)
        for name in infos[0]:
            step = torch.stack([info[name] for info in infos], dim=-1).float()
            counters[name] = counters.get(name, 0) + step
    return Episodes(returns, counters, live.roles)
