"""Small role policies and their inputs, built by hand for the unit tests (no env)."""

from __future__ import annotations

import torch
from tensordict import TensorDict
from torchrl.data import Composite, Unbounded

from advcomm import keys
from advcomm.models.role_policy import RolePolicy, RolePolicyConfig

OBS_DIM = 19
OUT_DIM = 4
MESSAGE_DIM = 4
COMMS_RANGE = 0.35
LOGITS = (keys.GROUP, "logits")


def make_model(
    roles=("cooperative", "cooperative", "adversary"),
    mode="cooperative",
    comms_range=COMMS_RANGE,
    seed=0,
    is_critic=False,
    **config_kwargs,
) -> RolePolicy:
    n = len(roles)
    input_spec = Composite(
        {
            keys.GROUP: Composite(
                {
                    "observation": Composite(
                        {"obs": Unbounded(shape=(n, OBS_DIM)), "pos": Unbounded(shape=(n, 2))},
                        shape=(n,),
                    )
                },
                shape=(n,),
            )
        }
    )
    output_spec = Composite(
        {keys.GROUP: Composite({"logits": Unbounded(shape=(n, OUT_DIM))}, shape=(n,))}
    )
    action_spec = Composite(
        {keys.GROUP: Composite({"action": Unbounded(shape=(n, 2))}, shape=(n,))}
    )
    config = RolePolicyConfig(
        roles=tuple(roles),
        message_dim=MESSAGE_DIM,
        num_cells=[16],
        comms_range=comms_range,
        mode=mode,
        **config_kwargs,
    )
    config.is_critic = is_critic
    return seeded_model(config, input_spec, output_spec, action_spec, seed=seed)


def seeded_model(
    config,
    input_spec: Composite,
    output_spec: Composite,
    action_spec: Composite,
    *,
    seed: int,
    centralised: bool = False,
):
    """``config``'s model for the agent group of ``input_spec`` (parameters shared, on the
    CPU), its weights drawn from ``seed``: what BenchMARL's experiment would build."""
    torch.manual_seed(seed)
    return config.get_model(
        input_spec=input_spec,
        output_spec=output_spec,
        agent_group=keys.GROUP,
        input_has_agent_dim=True,
        n_agents=input_spec[keys.GROUP].shape[0],
        centralised=centralised,
        share_params=True,
        device="cpu",
        action_spec=action_spec,
    )


def make_td(obs: torch.Tensor, pos: torch.Tensor) -> TensorDict:
    return TensorDict({keys.OBS: obs, keys.POS: pos}, batch_size=obs.shape[:-2])


def random_obs(n: int, lead=(), seed=1) -> torch.Tensor:
    return torch.randn(*lead, n, OBS_DIM, generator=torch.Generator().manual_seed(seed))


def close_together(n: int, lead=()) -> torch.Tensor:
    """Everybody within COMMS_RANGE of everybody."""
    pos = torch.stack([torch.arange(n) * COMMS_RANGE / (2 * n), torch.zeros(n)], -1)
    return pos.expand(*lead, n, 2).clone()


def outputs(model: RolePolicy, obs: torch.Tensor, pos: torch.Tensor, **extra) -> torch.Tensor:
    """The model's action parameters for (obs, pos), with ``extra`` tensors set under the
    ``advcomm.keys`` they name (a recorded step's replays), without gradients."""
    td = make_td(obs, pos)
    for key, value in extra.items():
        td.set(getattr(keys, key), value)
    with torch.no_grad():
        return model(td).get(model.out_key)
