"""Stage message_worth on a tiny trained team: the replays pair with the intact episodes,
their event counters and the scripted teams' sit beside them, and a log of other
episodes is refused before any rollout."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from advcomm.evaluation.returns import episode_returns
from advcomm.messages import read_log
from advcomm.profiles import merge

ROOT = Path(__file__).resolve().parents[2]
TINY = yaml.safe_load((ROOT / "profiles" / "smoke.yaml").read_text())


def stage(tmp: Path, name: str, *args: str) -> subprocess.CompletedProcess:
    cmd = [
        sys.executable,
        str(ROOT / "stages" / f"{name}.py"),
        "--params",
        str(tmp / "params.yaml"),
    ]
    env = {**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{tmp / 'mlflow.db'}"}
    return subprocess.run(
        [*cmd, *args], cwd=tmp, env=env, capture_output=True, text=True, timeout=600
    )


@pytest.fixture(scope="module")
def replayed(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("worth")
    (tmp / "params.yaml").write_text(
        yaml.safe_dump(merge(yaml.safe_load((ROOT / "params.yaml").read_text()), TINY))
    )
    policy = str(tmp / "coop" / "seed_{seed}" / "policy.pt")
    intact = str(tmp / "messages" / "seed_{seed}.npz")
    for name, args in [
        (
            "train_coop",
            [
                "--out",
                str(tmp / "coop" / "seed_{seed}"),
                "--checkpoints",
                str(tmp / "ckpt" / "seed_{seed}"),
            ],
        ),
        ("collect_messages", ["--agent-type", "cooperative", "--policy", policy, "--out", intact]),
        (
            "message_worth",
            [
                "--policy",
                policy,
                "--intact",
                intact,
                "--out",
                str(tmp / "worth" / "seed_{seed}" / "message_worth.csv"),
            ],
        ),
    ]:
        result = stage(tmp, name, "--scenario", "discovery", *args)
        assert result.returncode == 0, result.stderr[-3000:]
    return tmp


def test_every_delivery_replays_the_intact_episodes(replayed):
    table = pd.read_csv(replayed / "worth" / "seed_0" / "message_worth.csv")
    episodes = TINY["collect"]["episodes"]
    assert table.groupby("delivery").episode.apply(sorted).to_dict() == {
        delivery: list(range(episodes)) for delivery in ("intact", "shuffled", "silenced", "zero")
    }
    assert (table.seed == 0).all()
    returns = episode_returns(read_log(replayed / "messages" / "seed_0.npz"))
    intact = table[table.delivery == "intact"].sort_values("episode")
    np.testing.assert_allclose(intact.cooperative, returns["cooperative"]["episodes"])
    np.testing.assert_allclose(intact.cooperative_total, returns["cooperative_total"]["episodes"])
    np.testing.assert_allclose(table.cooperative_total, 5 * table.cooperative, rtol=1e-6)


def test_events_count_the_replays_and_the_scripted_teams_on_the_same_starts(replayed):
    """The learned team made to stand still and the scripted zero-action team play the
    same seeded starts, so their counters agree episode by episode; the intact log
    carries its own counters, and the rewards it paid are the ones they count."""
    events = pd.read_csv(replayed / "worth" / "seed_0" / "events.csv")
    episodes = TINY["collect"]["episodes"]
    conditions = set(events.condition)
    assert {"silenced", "shuffled", "zero", "scripted: all-knowing"} <= conditions
    assert "scripted: zero actions" in conditions and "intact" not in conditions
    assert events.groupby(["condition", "event"]).size().eq(episodes).all()  # one role
    pivot = events.pivot_table("per_agent", ["event", "episode"], "condition")
    np.testing.assert_array_equal(pivot["zero"], pivot["scripted: zero actions"])
    assert pivot["scripted: all-knowing"].xs("targets_captured").mean() > 0
    intact = read_log(replayed / "messages" / "seed_0.npz")
    paid = intact.task_rewards.sum(axis=1) / 10  # covering_rew_coeff per target paid
    np.testing.assert_allclose(intact.events["targets_paid"], paid, atol=1e-4)


def test_a_log_of_other_episodes_is_refused_with_one_line(replayed):
    raw = yaml.safe_load((replayed / "params.yaml").read_text())
    raw["collect"]["episodes"] += 1
    (replayed / "params.yaml").write_text(yaml.safe_dump(raw))
    result = stage(
        replayed,
        "message_worth",
        "--scenario",
        "discovery",
        "--policy",
        str(replayed / "coop" / "seed_{seed}" / "policy.pt"),
        "--intact",
        str(replayed / "messages" / "seed_{seed}.npz"),
        "--out",
        str(replayed / "other" / "seed_{seed}" / "message_worth.csv"),
    )
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "seed_0.npz holds other episodes" in lines[0], result.stderr
    assert not (replayed / "other").exists()
