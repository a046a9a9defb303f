"""Omniscient training: the online filter runs inside BenchMARL's training rollouts, once
per collected step; PPO's minibatches replay the collected flags."""

from pathlib import Path

import numpy as np
import torch
import yaml
from benchmarl.experiment.callback import Callback
from tensordict import TensorDictBase

from advcomm import keys
from advcomm.comms.filter import SILENCED
from advcomm.detection import ZScoreDetector, make_detector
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


class ScoringPhases(Callback):
    """Detector calls so far at each collection's end and each PPO phase's end, and
    what every PPO minibatch carried."""

    def __init__(self, calls: list[int]):
        super().__init__()
        self.calls = calls
        self.at_collected: list[int] = []
        self.at_trained: list[int] = []
        self.minibatches: list[tuple[bool, bool]] = []

    def on_batch_collected(self, batch: TensorDictBase) -> None:
        self.at_collected.append(len(self.calls))

    def on_train_step(self, batch: TensorDictBase, group: str) -> None:
        flags_replayed = torch.equal(batch.get(SILENCED), batch.get(keys.FILTERED))
        self.minibatches.append((flags_replayed, keys.HISTORY_MESSAGES in batch.keys(True)))

    def on_train_end(self, training_td: TensorDictBase, group: str) -> None:
        self.at_trained.append(len(self.calls))

    def __getstate__(self):
        return {**self.__dict__, "experiment": None}


def fitted_detector(tmp_path: Path, message_dim: int) -> Path:
    """A z-score detector fitted on smooth synthetic cooperative messages."""
    rng = np.random.default_rng(0)
    messages = np.cumsum(0.01 * rng.normal(size=(4, 30, 4, message_dim)), axis=1)
    adjacency = np.ones((4, 30, 4, 4), dtype=bool) & ~np.eye(4, dtype=bool)
    detector = make_detector("zscore", window=WINDOW).fit(messages.astype(np.float32), adjacency)
    path = tmp_path / "detector.pt"
    detector.save(path)
    return path


def test_filter_scores_once_per_collected_step_and_ppo_replays_its_flags(tmp_path, monkeypatch):
    raw = merge(
        yaml.safe_load((ROOT / "params.yaml").read_text()),
        yaml.safe_load((ROOT / "profiles" / "smoke.yaml").read_text()),
    )
    params = parse_params(raw)
    num_envs, max_steps, iterations = 2, 12, 2
    setup = TrainingSetup(
        scenario="discovery",
        scenario_kwargs=params.scenario_config(
            "discovery", n_agents=3, n_adversaries=1, n_targets=3
        ).model_dump(),
        num_envs=num_envs,
        max_steps=max_steps,
        agent_type="omniscient",
        iterations=iterations,
        mode="adversarial",
        model=params.model,
        training=params.training.model_copy(update={"n_minibatch_iters": 3}),
        run_dir=tmp_path / "run",
        message_filter={
            "detector": str(fitted_detector(tmp_path, params.model.message_dim)),
            "window": WINDOW,
            "threshold_std": 0.5,
            "rule": "mean_std",
            "per_role": False,
        },
    )
    calls: list[int] = []  # windows per detector call, wherever a copy of it runs
    score_windows = ZScoreDetector.score_windows

    def counted(self, messages, adjacency):
        calls.append(messages.shape[0])
        return score_windows(self, messages, adjacency)

    monkeypatch.setattr(ZScoreDetector, "score_windows", counted)
    keep, phases = KeepBatches(), ScoringPhases(calls)
    experiment = build_experiment(setup, [keep, phases])
    model = policy_model(experiment)
    cooperative_before = {
        k: v.clone() for k, v in model.role_nets["cooperative"].state_dict().items()
    }
    calls.clear()  # construction may probe the policy
    experiment.run()

    # once per collected step with a full window (all envs in one call), never in PPO
    scored_steps = max_steps - (WINDOW - 1)
    assert phases.at_collected == [scored_steps, 2 * scored_steps]
    assert phases.at_trained == phases.at_collected
    assert calls == [num_envs] * iterations * scored_steps
    minibatches = -(-num_envs * max_steps // params.training.minibatch_size) * 3
    assert phases.minibatches == [(True, False)] * iterations * minibatches

    for batch in keep.batches:
        filtered = batch.get(keys.FILTERED)  # [envs, steps, agents]
        assert filtered.shape == (num_envs, max_steps, 4)
        assert not filtered[:, : WINDOW - 1].any()  # no full window yet at the episode start
        assert filtered[:, WINDOW - 1 :].any()  # the filter acted during training rollouts
        # the flags are what the filter computes on the collected steps
        recomputed = model.message_filter(
            batch.get(keys.MESSAGE),
            batch.get(keys.POS),
            batch.get(keys.HISTORY_MESSAGES),
            batch.get(keys.HISTORY_POS),
            batch.get(keys.HISTORY_LEN),
        )
        assert torch.equal(recomputed, filtered)
    for name, tensor in model.role_nets["cooperative"].state_dict().items():
        assert torch.equal(tensor, cooperative_before[name]), name
