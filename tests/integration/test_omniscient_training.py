"""Omniscient training: the online filter runs inside BenchMARL's training rollouts."""

from pathlib import Path

import numpy as np
import torch
import yaml
from benchmarl.experiment.callback import Callback
from tensordict import TensorDictBase

from advcomm import keys
from advcomm.detection import make_detector
from advcomm.params import parse_params
from advcomm.profiles import merge
from advcomm.training.experiment import TrainingSetup, build_experiment, policy_model

ROOT = Path(__file__).resolve().parents[2]
WINDOW = 4


class KeepBatches(Callback):
    """Keeps the collected batches (module level: BenchMARL pickles callbacks)."""

    def __init__(self):
        super().__init__()
        self.batches: list[TensorDictBase] = []

    def on_batch_collected(self, batch: TensorDictBase) -> None:
        self.batches.append(batch.clone())

    def __getstate__(self):
        return {**self.__dict__, "experiment": None, "batches": []}


def fitted_detector(tmp_path: Path, message_dim: int) -> Path:
    """A z-score detector fitted on smooth synthetic cooperative messages."""
    rng = np.random.default_rng(0)
    messages = np.cumsum(0.01 * rng.normal(size=(4, 30, 4, message_dim)), axis=1)
    adjacency = np.ones((4, 30, 4, 4), dtype=bool) & ~np.eye(4, dtype=bool)
    detector = make_detector("zscore", window=WINDOW).fit(messages.astype(np.float32), adjacency)
    path = tmp_path / "detector.pt"
    detector.save(path)
    return path


def test_filter_flags_are_in_the_training_batches(tmp_path):
    raw = merge(
        yaml.safe_load((ROOT / "params.yaml").read_text()),
        yaml.safe_load((ROOT / "profiles" / "smoke.yaml").read_text()),
    )
    params = parse_params(raw)
    setup = TrainingSetup(
        scenario="discovery",
        scenario_kwargs=params.scenario_config(
            "discovery", n_agents=3, n_adversaries=1, n_targets=3
        ).model_dump(),
        num_envs=2,
        max_steps=12,
        agent_type="omniscient",
        iterations=1,
        mode="adversarial",
        model=params.model,
        training=params.training,
        run_dir=tmp_path / "run",
        message_filter={
            "detector": str(fitted_detector(tmp_path, params.model.message_dim)),
            "window": WINDOW,
            "threshold_std": 0.5,
            "rule": "mean_std",
            "per_role": False,
        },
    )
    keep = KeepBatches()
    experiment = build_experiment(setup, [keep])
    model = policy_model(experiment)
    cooperative_before = {
        k: v.clone() for k, v in model.role_nets["cooperative"].state_dict().items()
    }
    experiment.run()

    batch = keep.batches[0]
    filtered = batch.get(keys.FILTERED)  # [envs, steps, agents]
    assert filtered.shape == (2, 12, 4)
    assert not filtered[:, : WINDOW - 1].any()  # no full window yet at the episode start
    assert filtered[:, WINDOW - 1 :].any()  # the filter acted during training rollouts
    assert batch.get(("next", *keys.HISTORY_MESSAGES)).shape == (2, 12, 4, WINDOW - 1, 4)
    for name, tensor in model.role_nets["cooperative"].state_dict().items():
        assert torch.equal(tensor, cooperative_before[name]), name
