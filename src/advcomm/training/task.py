"""A BenchMARL task for advcomm scenarios (BenchMARL's own VMAS task takes only names).

``config`` holds ``max_steps``, ``scenario_kwargs``, ``agent_type``, ``agent_params`` and,
when the online filter runs, ``message_history`` (``window``, ``message_dim``);
the agent type becomes a TorchRL transform on the environment, so a scenario never
knows which kind of adversary it hosts.
"""

from __future__ import annotations

from collections.abc import Callable

import vmas
from benchmarl.environments.common import TaskClass
from torchrl.data import Composite
from torchrl.envs import EnvBase, Transform
from torchrl.envs.libs.vmas import VmasEnv
from torchrl.envs.utils import MarlGroupMapType

from advcomm import keys
from advcomm.agents import make_agent_transform
from advcomm.comms.history import MessageHistory
from advcomm.scenarios import scenario_class


def scenario_roles(scenario: str, scenario_kwargs: dict) -> tuple[str, ...]:
    """Roles of the agents a scenario builds with these kwargs (one tiny env)."""
    env = vmas.make_env(scenario=scenario_class(scenario)(), num_envs=1, **scenario_kwargs)
    return env.scenario.roles


class AdvcommTask(TaskClass):
    """``name`` is the scenario name; every env gets a fresh Scenario instance."""

    def get_env_fun(
        self, num_envs: int, continuous_actions: bool, seed: int | None, device
    ) -> Callable[[], EnvBase]:
        scenario = self.name
        kwargs = dict(self.config["scenario_kwargs"])
        max_steps = self.config["max_steps"]
        return lambda: VmasEnv(
            scenario=scenario_class(scenario)(),
            num_envs=num_envs,
            continuous_actions=continuous_actions,
            seed=seed,
            device=device,
            categorical_actions=True,
            clamp_actions=True,
            max_steps=max_steps,
            # one group: cross-role messages need a single communication graph
            group_map=MarlGroupMapType.ALL_IN_ONE_GROUP,
            **kwargs,
        )

    def get_env_transforms(self, env: EnvBase) -> list[Transform]:
        scenario = env._env.scenario
        transforms: list[Transform] = [
            make_agent_transform(
                self.config["agent_type"],
                scenario.roles,
                scenario,
                **self.config.get("agent_params", {}),
            )
        ]
        history = self.config.get("message_history")  # present when the filter is on
        if history is not None:
            transforms.append(MessageHistory(history["window"], history["message_dim"]))
        return transforms

    def supports_continuous_actions(self) -> bool:
        return True

    def supports_discrete_actions(self) -> bool:
        return False

    def has_render(self, env: EnvBase) -> bool:
        return False

    def max_steps(self, env: EnvBase) -> int:
        return self.config["max_steps"]

    def group_map(self, env: EnvBase) -> dict[str, list[str]]:
        return env.group_map

    def state_spec(self, env: EnvBase) -> Composite | None:
        return None

    def action_mask_spec(self, env: EnvBase) -> Composite | None:
        return None

    def observation_spec(self, env: EnvBase) -> Composite:
        """The agents' observation, never the task reward, the info counters or the
        message history: models read the history by key (the filter does), while an MLP
        critic concatenates every spec'd input and must not get a [W, D] window."""
        spec = env.full_observation_spec_unbatched
        observation = spec[keys.OBSERVATION].clone()
        for key in (keys.HISTORY_MESSAGES, keys.HISTORY_POS, keys.HISTORY_LEN):
            if key[-1] in observation:
                del observation[key[-1]]
        return Composite(
            {keys.GROUP: Composite({"observation": observation}, shape=spec[keys.GROUP].shape)}
        )

    def info_spec(self, env: EnvBase) -> Composite | None:
        spec = env.full_observation_spec_unbatched
        info = (keys.GROUP, "info")
        if info not in spec.keys(True):
            return None
        return Composite(
            {keys.GROUP: Composite({"info": spec[info]}, shape=spec[keys.GROUP].shape)}
        )

    def action_spec(self, env: EnvBase) -> Composite:
        return env.full_action_spec_unbatched

    @staticmethod
    def env_name() -> str:
        return "advcomm"
