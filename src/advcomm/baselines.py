"""Random-policy returns: the floor every trained policy must beat.

Training curves mean little without it: "the cooperative return rises" is checked
against this number, measured on the same scenario settings and seeds.
"""

from __future__ import annotations

import torch
import vmas
from tqdm import trange

from advcomm.scenarios import scenario_class
from advcomm.scenarios.cards import ScenarioConfig


def random_policy_returns(
    scenario: str,
    config: ScenarioConfig,
    num_envs: int,
    max_steps: int,
    episodes: int,
    seed: int,
) -> dict:
    """Episode returns per agent under uniformly random actions, [episodes * num_envs]."""
    torch.manual_seed(seed)
    env = vmas.make_env(
        scenario=scenario_class(scenario)(),
        num_envs=num_envs,
        seed=seed,
        max_steps=max_steps,
        **config.model_dump(),
    )
    returns = []
    for _ in trange(episodes, desc=f"{scenario} random rollouts", unit="episode"):
        env.reset()
        total = torch.zeros(num_envs, len(env.agents))
        for _ in range(max_steps):
            _, rewards, _, _ = env.step(env.get_random_actions())
            total += torch.stack(rewards, dim=-1)
        returns.append(total)
    per_agent = torch.cat(returns)  # [episodes * num_envs, n_agents]
    roles = env.scenario.roles
    return {
        "scenario": scenario,
        "roles": list(roles),
        "observation_width": int(env.observation_space[0]["obs"].shape[0]),
        "action_dim": int(env.action_space[0].shape[0]),
        "episodes": episodes * num_envs,
        "mean_return_per_agent": per_agent.mean(0).tolist(),
        "team_return_mean": float(per_agent.mean(1).mean()),
        "team_return_std": float(per_agent.mean(1).std()),
    }
