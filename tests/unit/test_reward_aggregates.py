"""The reward tables' two aggregates of the team's reward: the per-agent mean the thesis's
numbers stand beside, and the team's total, ours only."""

import numpy as np
import pandas as pd
import pytest

from advcomm.evaluation.returns import episode_returns
from advcomm.evaluation.tables import (
    EPISODE_RETURN_COLUMNS,
    TEAM_TOTAL,
    episode_returns_table,
    filtering_table,
    multi_adversary_table,
    omniscient_table,
)
from advcomm.messages import MessageLog
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.tables import AGGREGATES, NOT_IN_THESIS, load_ours, side_by_side, to_markdown
from advcomm.validation import InputFileError

ROLES = ["cooperative", "cooperative", "cooperative", "malicious"]


def rewarded_log(message_log, task: np.ndarray) -> MessageLog:
    """A log of three team agents and one malicious one with the given task rewards."""
    log = message_log(np.zeros((*task.shape, 2), dtype=np.float32), ROLES)
    fields = {f: getattr(log, f) for f in ("messages", "positions", "adjacency", "roles")}
    return MessageLog(
        **fields,
        task_rewards=task.astype(np.float32),
        train_rewards=task.astype(np.float32),
        metadata=log.metadata,
    )


@pytest.fixture
def result(message_log) -> dict:
    """Both sides of a rollout result from one hand-built log (3 episodes, 5 steps)."""
    task = np.random.default_rng(0).integers(-3, 4, size=(3, 5, 4)).astype(float)
    summary = episode_returns(rewarded_log(message_log, task))
    return {"task": task, "with_filtering": summary, "without_filtering": summary}


def test_the_team_total_is_the_sum_over_the_cooperative_agents(result):
    task = result["task"]
    per_agent_return = task.sum(axis=1)  # [episodes, agents]
    expected = per_agent_return[:, :3].sum(axis=1)  # the three team agents, not the adversary
    summary = result["with_filtering"]
    np.testing.assert_allclose(summary["cooperative_total"]["episodes"], expected)
    np.testing.assert_allclose(summary["cooperative"]["episodes"], expected / 3)
    frame = episode_returns_table({("malicious", 1): result})
    assert list(frame.columns) == EPISODE_RETURN_COLUMNS
    assert list(frame.columns[:7]) == [
        "run",
        "adversaries",
        "filtering",
        "seed",
        "episode",
        "cooperative",
        "adversarial",
    ]  # what other readers of episode_returns.csv rely on
    np.testing.assert_allclose(frame.cooperative_total, np.tile(expected, 2))
    np.testing.assert_allclose(frame.cooperative, frame.cooperative_total / 3)


def test_every_reward_table_carries_both_aggregates(result):
    tables = [
        filtering_table({"malicious": result}),
        omniscient_table(result, result),
        multi_adversary_table({3: result}),
    ]
    for table in tables:
        cooperative = table[table.column.str.startswith("Cooperative reward")]
        per_agent = cooperative[~cooperative.column.str.startswith(TEAM_TOTAL)]
        total = cooperative[cooperative.column.str.startswith(TEAM_TOTAL)]
        assert len(total) == len(per_agent) > 0
        np.testing.assert_allclose(total["mean"], 3 * per_agent["mean"].to_numpy())


def test_the_thesis_stands_beside_the_per_agent_mean_and_the_team_total_is_ours_only(result):
    seed = filtering_table({"malicious": result}).assign(table="6.4", seed=0)
    reference = pd.DataFrame(
        [("6.4", "Malicious", "Cooperative reward / With filtering", 17.06, 1.68)],
        columns=["table", "row", "column", "mean", "std"],
    )
    merged = side_by_side(load_ours(seed, Bootstrap()), reference, "6.4")
    thesis = merged.dropna(subset=["mean_thesis"])
    assert list(thesis.column) == ["Cooperative reward / With filtering"]
    assert list(merged.column[-2:]) == [
        f"{TEAM_TOTAL} / With filtering",
        f"{TEAM_TOTAL} / Without filtering",
    ]
    text = to_markdown(merged, "6.4")
    row = next(line for line in text.splitlines() if line.startswith("| Malicious |"))
    cells = row.strip("|").split(" | ")
    assert cells[2] == "17.06 ± 1.68"  # the thesis beside our per-agent mean
    assert cells[-1].strip() == NOT_IN_THESIS  # the team total's thesis cell
    assert AGGREGATES in text


def test_a_table_without_reward_columns_says_nothing_of_aggregates():
    frame = pd.DataFrame(
        {
            "row": ["Faulty"],
            "column": ["Adversarial Agent"],
            "mean_ours": [1.0],
            "low_ours": [1.0],
            "high_ours": [1.0],
            "n_seeds": [1],
            "mean_thesis": [1.2],
            "std_thesis": [0.1],
        }
    )
    assert AGGREGATES not in to_markdown(frame, "6.3")


def test_a_result_from_before_the_team_total_is_an_input_file_error(result):
    old = {side: dict(result[side]) for side in ("with_filtering", "without_filtering")}
    for side in old.values():
        del side["cooperative_total"]
    with pytest.raises(InputFileError, match=r"cooperative_total.*re-run"):
        filtering_table({"malicious": old})
    with pytest.raises(InputFileError, match=r"cooperative_total.*re-run"):
        episode_returns_table({("malicious", 1): old})
