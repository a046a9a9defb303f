"""Rebuild a saved role policy as the same stochastic actor BenchMARL's IPPO trains.

Evaluation must act exactly as training does (same logits -> TanhNormal mapping), so
the actor is assembled from the IPPO config, not from a second hand-written copy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from tensordict.nn import TensorDictModule, TensorDictSequential
from torch import Tensor
from torchrl.data import Composite, Unbounded
from torchrl.envs import EnvBase
from torchrl.modules import IndependentNormal, ProbabilisticActor, TanhNormal
from torchrl.modules.distributions import NormalParamExtractor

from advcomm import keys
from advcomm.models.role_policy import Mode, RolePolicy, RolePolicyConfig
from advcomm.training.experiment import ippo_config


def role_policy(
    env: EnvBase,
    roles: Sequence[str],
    model_meta: Mapping[str, Any],
    comms_range: float,
    role_states: Mapping[str, Mapping[str, Tensor]],
    mode: Mode = "detection",
    adversary_template: str = "cooperative",
    message_filter: Mapping[str, Any] | None = None,
) -> RolePolicy:
    """The policy model for ``env``'s agent group with saved weights loaded."""
    action = env.full_action_spec_unbatched[keys.GROUP, "action"]
    n_agents = len(roles)
    logits = list(action.shape)
    logits[-1] *= 2
    config = RolePolicyConfig(
        roles=tuple(roles),
        message_dim=model_meta["message_dim"],
        num_cells=list(model_meta["num_cells"]),
        activation=model_meta["activation"],
        comms_range=comms_range,
        mode=mode,
        adversary_template=adversary_template,
        message_filter=None if message_filter is None else dict(message_filter),
    )
    observation = env.full_observation_spec_unbatched[keys.OBSERVATION]
    model = config.get_model(
        input_spec=Composite(
            {keys.GROUP: Composite({"observation": observation}, shape=(n_agents,))}
        ),
        output_spec=Composite(
            {keys.GROUP: Composite({"logits": Unbounded(shape=logits)}, shape=(n_agents,))}
        ),
        agent_group=keys.GROUP,
        input_has_agent_dim=True,
        n_agents=n_agents,
        centralised=False,
        share_params=True,
        device=env.device,
        action_spec=env.full_action_spec_unbatched,
    )
    model.load_role_state_dicts(role_states)
    return model


def ippo_actor(env: EnvBase, model: RolePolicy) -> ProbabilisticActor:
    """Wrap ``model`` exactly as our IPPO training does for continuous actions."""
    ippo = ippo_config()
    action = env.full_action_spec_unbatched[keys.GROUP, "action"]
    extractor = TensorDictModule(
        NormalParamExtractor(scale_mapping=ippo.scale_mapping),
        in_keys=[(keys.GROUP, "logits")],
        out_keys=[(keys.GROUP, "loc"), (keys.GROUP, "scale")],
    )
    return ProbabilisticActor(
        module=TensorDictSequential(model, extractor),
        spec=action,
        in_keys=[(keys.GROUP, "loc"), (keys.GROUP, "scale")],
        out_keys=[(keys.GROUP, "action")],
        distribution_class=TanhNormal if ippo.use_tanh_normal else IndependentNormal,
        distribution_kwargs={"low": action.space.low, "high": action.space.high}
        if ippo.use_tanh_normal
        else {},
        return_log_prob=False,
    )
