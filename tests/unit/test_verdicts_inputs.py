"""The per-episode values the verdicts read, as the table stages write them: statistics
per episode, returns per episode, AUC pair counts, and Table 6.3's per-episode std."""

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from advcomm.cli import InputError
from advcomm.evaluation.detection import detection_rates, score_cells
from advcomm.evaluation.returns import episode_returns
from advcomm.evaluation.tables import (
    MULTI_RUN,
    auc_tables,
    episode_returns_table,
    multi_adversary_rates,
    rates_table,
    score_table,
)
from advcomm.messages import MessageLog
from advcomm.report import verdicts
from advcomm.stats.message_rows import message_statistics, team_summary
from advcomm.stats.tables import episode_statistics, row_statistics, statistics_cells
from advcomm.validation import InputFileError

ROOT = Path(__file__).resolve().parents[2]


def test_table_6_3_std_is_over_per_episode_means_and_the_window_std_is_kept():
    rng = np.random.default_rng(0)
    offsets = np.array([0.0, 1.0, 2.0])[:, None, None]  # episode means 0, 1, 2
    scores = (offsets + 0.5 * rng.standard_normal((3, 400, 2))).astype(np.float32)
    scores[:, :5] = np.nan  # no full window yet
    cells = score_cells(scores, ["cooperative", "faulty"])
    mean, std, window_std = cells["Coop Agent 1"]
    assert mean == pytest.approx(1.0, abs=0.05)
    assert std == pytest.approx(np.std([0.0, 1.0, 2.0]), abs=0.05)
    assert window_std == pytest.approx(np.sqrt(2 / 3 + 0.25), abs=0.05)
    table = score_table({"faulty": {"detectors": {"temporal": {"scores": cells}}}})
    assert table.set_index("column").loc["Adversarial Agent", "std"] == pytest.approx(
        cells["Adversarial Agent"][1]
    )


def test_rates_keep_the_window_spread_and_leave_the_episode_counts_out_of_the_csvs():
    rng = np.random.default_rng(1)
    scores = rng.standard_normal((4, 20, 3)).astype(np.float32)
    scores[..., 2] *= 3.0
    rates = detection_rates(scores, ["cooperative", "cooperative", "malicious"], 1.0, "mean_std")
    assert rates["window_std_adversary"] == pytest.approx(scores[..., 2].std())
    assert rates["window_std_team"] == pytest.approx(scores[..., :2].std())
    assert np.sum(rates["episodes"]["adversary_windows"]) == 80
    scored = {"malicious": {"detectors": {"temporal": {"window": 4, "rates": {"r": rates}}}}}
    returns = {
        "malicious": {
            "with_filtering": {"silenced_fraction": {"cooperative": 0.1, "adversarial": 0.5}}
        }
    }
    frame = rates_table(scored, returns, seed=2)
    assert "episodes" not in frame.columns and "window_std_team" in frame.columns
    multi = multi_adversary_rates({3: {"team_size": 5, "rates": {"r": rates}}}, seed=2)
    assert "episodes" not in multi.columns and list(multi.team_size) == [5]
    assert list(frame.seed) == list(multi.seed) == [2]  # each pooled line keeps its seed


def test_auc_tables_lay_out_the_counts_per_episode_pair():
    rng = np.random.default_rng(2)
    scores = rng.standard_normal((3, 10, 3)).astype(np.float32)
    scores[:, :2] = np.nan
    rates = detection_rates(scores, ["cooperative", "cooperative", "faulty"], 1.0, "mean_std")
    counts, pairs = auc_tables(
        {"faulty": {"detectors": {"temporal": {"rates": {"mean_std": rates}}}}}, seed=7
    )
    assert list(counts.adversary_windows) == [8] * 3 and list(counts.team_windows) == [16] * 3
    assert len(pairs) == 9 and set(pairs.seed) == {7}
    assert pairs.pairs.sum() / (24 * 48) == pytest.approx(rates["auc"])
    stale = {"faulty": {"detectors": {"temporal": {"rates": {"mean_std": {"auc": 0.5}}}}}}
    with pytest.raises(InputFileError, match="re-run the score stage"):
        auc_tables(stale, seed=0)


def returns_log(message_log, task: np.ndarray) -> MessageLog:
    """A log of 2 team agents and 1 malicious one with the given per-step task rewards."""
    log = message_log(
        np.zeros((*task.shape, 2), dtype=np.float32), ["cooperative", "cooperative", "malicious"]
    )
    fields = {f: getattr(log, f) for f in ("messages", "positions", "adjacency", "roles")}
    return MessageLog(
        **fields,
        task_rewards=task.astype(np.float32),
        train_rewards=(-task).astype(np.float32),
        metadata={**log.metadata, "seed": 5},
    )


def test_episode_returns_keep_every_episode_and_the_seed(message_log):
    task = np.zeros((3, 4, 3))
    task[:, 0, 0] = [1.0, 2.0, 3.0]  # the first team agent's return per episode
    task[:, 1, 2] = [5.0, 6.0, 7.0]  # the adversary's
    summary = episode_returns(returns_log(message_log, task))
    assert summary["seed"] == 5
    assert summary["cooperative"]["episodes"] == [0.5, 1.0, 1.5]
    assert summary["adversarial"]["episodes"] == [5.0, 6.0, 7.0]
    assert summary["adversarial"]["mean"] == pytest.approx(6.0)
    frame = episode_returns_table(
        {("malicious", 1): {"with_filtering": summary, "without_filtering": summary}}
    )
    assert list(frame.filtering) == ["With filtering"] * 3 + ["Without filtering"] * 3
    assert list(frame.adversarial[:3]) == [5.0, 6.0, 7.0] and set(frame.seed) == {5}


def test_results_from_before_per_episode_returns_are_an_input_file_error():
    old = {"cooperative": {"mean": 1.0, "std": 0.0}, "adversarial": {"mean": 1.0, "std": 0.0}}
    with pytest.raises(InputFileError, match="no per-episode returns"):
        episode_returns_table({("faulty", 1): {"with_filtering": old, "without_filtering": old}})


def test_episode_statistics_average_the_rows_agents_in_each_episode(message_log):
    rng = np.random.default_rng(3)
    messages = rng.standard_normal((3, 40, 3, 2))
    messages[:, :, :2] = np.sin(np.arange(40) / 6)[None, :, None, None] + 0.01 * messages[:, :, :2]
    values = row_statistics([("Team", messages, [0, 1]), ("Faulty", messages, [2])])
    episodes = episode_statistics(values)
    ac, en = values["Team"]
    team = episodes[episodes.row == "Team"]
    np.testing.assert_allclose(team.autocorrelation, ac.mean(axis=1))
    np.testing.assert_allclose(team.entropy, en.mean(axis=1))
    cells = statistics_cells(values).set_index("row")
    assert cells.loc["Team", "autocorrelation_mean"] == pytest.approx(ac.mean())

    logs = {
        "cooperative": message_log(messages[:, :, :2], ["cooperative"] * 2),
        "faulty": message_log(messages, ["cooperative"] * 2 + ["faulty"]),
    }
    table, per_episode = message_statistics("discovery", logs)
    assert list(table.row) == ["Cooperative messages", "Faulty messages"]
    assert list(table.agent_type) == ["cooperative", "faulty"]
    assert list(per_episode.columns) == ["row", "seed", "episode", "autocorrelation", "entropy"]
    assert len(per_episode) == 6 and set(per_episode.seed) == {0}
    faulty = per_episode[per_episode.row == "Faulty messages"]
    assert table.set_index("row").loc["Faulty messages", "autocorrelation_mean"] == pytest.approx(
        faulty.autocorrelation.mean()
    )
    assert team_summary("discovery", logs) == {
        "scenario": "discovery",
        "title": "Discovery",
        "team_rows": ["Cooperative messages"],
        "impersonated": "Cooperative messages",
    }


def test_vip_team_rows_come_from_the_scenario_class(message_log):
    messages = np.zeros((2, 10, 4, 2))
    logs = {"cooperative": message_log(messages, ["vip", "regular", "regular", "regular"])}
    assert team_summary("vip", logs) == {
        "scenario": "vip",
        "title": "VIP",
        "team_rows": ["VIP messages", "Regular messages"],
        "impersonated": "Regular messages",
    }


@pytest.fixture(scope="module")
def stage():
    """stages/report.py as a module (registered, so its dataclass can resolve itself)."""
    spec = importlib.util.spec_from_file_location("report_stage", ROOT / "stages" / "report.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]


def sides(rng: np.random.Generator, n: int = 6) -> dict:
    """A with/without-filtering result holding only the per-episode returns."""
    return {
        side: {
            "seed": 0,
            "cooperative": {"episodes": list(rng.normal(size=n))},
            "adversarial": {"episodes": list(rng.normal(size=n))},
            "cooperative_total": {"episodes": list(rng.normal(size=n))},
        }
        for side in ("with_filtering", "without_filtering")
    }


TEAMS = {
    "discovery": {
        "title": "Discovery",
        "team_rows": ["Cooperative messages"],
        "impersonated": "Cooperative messages",
    },
    "vip": {
        "title": "VIP",
        "team_rows": ["VIP messages", "Regular messages"],
        "impersonated": "Regular messages",
    },
}


# The AUC counts' team readings (``team_role``): VIP's adversary impersonates a regular
# agent, and H3 ranks it against those, the pooled reading beside it.
READINGS = {"discovery": [verdicts.POOLED], "vip": [verdicts.POOLED, "regular"]}


def write_tables(root: Path) -> None:
    """Every CSV the report's verdicts read, for both scenarios, from the producers."""
    rng = np.random.default_rng(4)
    rows = [
        "Cooperative messages",
        "VIP messages",
        "Regular messages",
        *(f"{t} messages" for t in ("Faulty", "Self-interested", "Disruptive", "Malicious")),
        "Omniscient messages",
    ]
    values = {row: (rng.random((6, 1)), rng.random((6, 1))) for row in rows}
    scores = rng.standard_normal((6, 12, 3)).astype(np.float32)
    rates = detection_rates(scores, ["cooperative", "cooperative", "faulty"], 1.0, "mean_std")
    scored = {
        t: {"detectors": {"temporal": {"rates": {"mean_std": rates}}}}
        for t in ("faulty", "malicious")
    }
    returns = {t: sides(rng) for t in ("faulty", "malicious")}
    for scenario in ("discovery", "vip"):
        for folder in ("stats", "detection", "adversaries"):
            (root / scenario / folder / "seed_0").mkdir(parents=True)
        episodes = episode_statistics(values).assign(seed=0)
        episodes.to_csv(root / scenario / "stats" / "seed_0" / "episodes.csv", index=False)
        (root / scenario / "stats" / "team.json").write_text(json.dumps(TEAMS[scenario]))
        detection = root / scenario / "detection" / "seed_0"
        episode_returns_table({(t, 1): r for t, r in returns.items()}).to_csv(
            detection / "episode_returns.csv", index=False
        )
        counts, pairs = (
            pd.concat([frame.assign(team_role=r) for r in READINGS[scenario]], ignore_index=True)
            for frame in auc_tables(scored, seed=0)
        )
        counts.to_csv(detection / "auc_episodes.csv", index=False)
        pairs.to_csv(detection / "auc_pairs.csv", index=False)
        pd.DataFrame(
            [
                {
                    "agent_type": t,
                    "seed": 0,
                    "detector": "temporal",
                    "rule": "mean_std",
                    "tpr": 0.5,
                    "fpr": 0.1,
                }
                for t in scored
            ]
        ).to_csv(detection / "detection_rates.csv", index=False)
        adversaries = root / scenario / "adversaries" / "seed_0"
        runs = {key: sides(rng) for key in (("omniscient", 1), ("malicious", 1), (MULTI_RUN, 3))}
        episode_returns_table(runs).to_csv(adversaries / "episode_returns.csv", index=False)
        pd.DataFrame(
            {
                "adversaries": [3],
                "seed": [0],
                "team_size": [4],
                "rule": ["mean_std"],
                "tpr": [0.4],
                "fpr": [0.2],
            }
        ).to_csv(adversaries / "multi_adversary_rates.csv", index=False)


def test_the_report_reads_every_per_episode_csv_into_six_verdicts_per_scenario(stage, tmp_path):
    write_tables(tmp_path)
    teams = {s: stage.read_team(tmp_path, s) for s in TEAMS}
    tables = stage.episode_tables(tmp_path, list(TEAMS), [0])
    found = stage.scenario_verdicts(tables, teams, verdicts.Bootstrap(200))
    assert list(found) == ["Discovery", "VIP"]
    for scenario_verdicts in found.values():
        assert [v.hypothesis for v in scenario_verdicts] == ["H1", "H2", "H3", "H4", "H5", "H6"]
        assert all(v.comparisons for v in scenario_verdicts)
    assert len(found["VIP"][0].comparisons) == 4  # against the VIP and the regular rows
    assert found["VIP"][2].comparisons[0].label.endswith("AUC against the regular agents")


def test_a_team_of_several_roles_needs_the_own_role_auc_counts(stage, tmp_path):
    write_tables(tmp_path)
    for name in ("auc_episodes.csv", "auc_pairs.csv"):
        path = tmp_path / "vip" / "detection" / "seed_0" / name
        frame = pd.read_csv(path)
        frame[frame.team_role == verdicts.POOLED].to_csv(path, index=False)
    teams = {s: stage.read_team(tmp_path, s) for s in TEAMS}
    tables = stage.episode_tables(tmp_path, list(TEAMS), [0])
    with pytest.raises(InputFileError, match="no own-role rows"):
        stage.scenario_verdicts(tables, teams, verdicts.Bootstrap(200))


@pytest.mark.parametrize("damage", ["missing", "column", "nan", "garbage"])
def test_a_missing_or_corrupt_per_episode_csv_is_an_input_error(stage, tmp_path, damage):
    write_tables(tmp_path)
    path = tmp_path / "vip" / "detection" / "seed_0" / "episode_returns.csv"
    frame = pd.read_csv(path)
    if damage == "missing":
        path.unlink()
    elif damage == "column":
        frame.drop(columns="adversarial").to_csv(path, index=False)
    elif damage == "nan":
        frame.assign(cooperative=np.nan).to_csv(path, index=False)
    else:
        path.write_bytes(b'\x00\x01 not, a\n csv,,,\n"')
    with pytest.raises(InputFileError, match=r"episode_returns\.csv"):  # exit 2, one line
        stage.episode_tables(tmp_path, list(TEAMS), [0])


def test_adversary_learning_reads_every_types_curve_of_every_seed(stage, tmp_path):
    for scenario in TEAMS:
        for seed, slope in ((0, 1.0), (1, 0.0)):
            folder = tmp_path / scenario / "learning" / f"seed_{seed}" / "curves"
            folder.mkdir(parents=True)
            for agent_type in ("faulty", "omniscient"):
                pd.DataFrame({"adversary_train_return": slope * np.arange(25.0)}).to_csv(
                    folder / f"{agent_type}.csv", index=False
                )
    found = stage.adversary_learning(tmp_path, list(TEAMS), ["faulty", "omniscient"], [0, 1])
    assert [(r.agent_type, r.seed, r.outcome) for r in found["vip"]] == [
        ("faulty", 0, "rose"),
        ("faulty", 1, "did not rise"),
        ("omniscient", 0, "rose"),
        ("omniscient", 1, "did not rise"),
    ]
    (tmp_path / "vip" / "learning" / "seed_1" / "curves" / "omniscient.csv").unlink()
    with pytest.raises(InputError, match="seed_1/curves/omniscient"):
        stage.adversary_learning(tmp_path, list(TEAMS), ["faulty", "omniscient"], [0, 1])


@pytest.mark.parametrize("damage", ["missing", "garbage", "key"])
def test_a_missing_or_corrupt_team_file_is_an_input_error(stage, tmp_path, damage):
    write_tables(tmp_path)
    path = tmp_path / "vip" / "stats" / "team.json"
    if damage == "missing":
        path.unlink()
    elif damage == "garbage":
        path.write_text("{not json")
    else:
        path.write_text(json.dumps({"title": "VIP"}))
    with pytest.raises(InputError, match=r"team\.json"):
        stage.read_team(tmp_path, "vip")
