"""The stats stage on synthetic logs with known answers: smooth vs white-noise messages."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from advcomm.messages import write_log
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.tables import load_ours, per_seed
from advcomm.report.thesis_numbering import THESIS_TABLES

ROOT = Path(__file__).resolve().parents[2]
TYPES = ["faulty", "self_interested", "disruptive", "malicious", "omniscient"]
LABELS = ["Faulty", "Self-interested", "Disruptive", "Malicious", "Omniscient"]
SEEDS = [0, 1]


def synthetic_messages(agent_type: str, rng: np.random.Generator, noisy: bool):
    """Smooth sinusoids (autocorrelation near 1), the last agent white noise if noisy."""
    episodes, steps, dims = 4, 60, 3
    roles = ("cooperative",) * 3 + ((agent_type,) if agent_type != "cooperative" else ())
    t = np.arange(steps)[None, :, None, None]
    phase = rng.uniform(0, 2 * np.pi, size=(episodes, 1, len(roles), dims))
    messages = np.sin(2 * np.pi * t / steps + phase)
    if agent_type != "cooperative" and noisy:
        messages[:, :, -1] = rng.normal(size=(episodes, steps, dims))
    return messages, roles


def run_stats(tmp_path: Path, logs: Path) -> subprocess.CompletedProcess:
    params = tmp_path / "params.yaml"
    raw = yaml.safe_load((ROOT / "params.yaml").read_text())
    params.write_text(yaml.safe_dump({**raw, "seeds": SEEDS}))
    return subprocess.run(
        [
            sys.executable,
            str(ROOT / "stages" / "stats.py"),
            "--params",
            str(params),
            "--scenario",
            "discovery",
            "--logs",
            str(logs),
            "--tables",
            str(tmp_path / "tables"),
            "--metrics",
            str(tmp_path / "metrics.json"),
            "--figure",
            str(tmp_path / "decay.png"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture(scope="module")
def stats_outputs(tmp_path_factory, message_log):
    tmp = tmp_path_factory.mktemp("stats")
    rng = np.random.default_rng(0)
    for agent_type in ["cooperative", *TYPES]:
        for seed in SEEDS:
            messages, roles = synthetic_messages(agent_type, rng, noisy=agent_type == "faulty")
            log = message_log(messages, roles)
            write_log(tmp / "logs" / agent_type / f"seed_{seed}.npz", log)
    result = run_stats(tmp, tmp / "logs")
    assert result.returncode == 0, result.stderr[-3000:]
    return tmp


@pytest.mark.parametrize("seed", SEEDS)
def test_white_noise_is_less_coherent_than_smooth_messages(stats_outputs, seed):
    table = pd.read_csv(stats_outputs / "tables" / f"seed_{seed}" / "statistics.csv")
    table = table.set_index("row")
    assert list(table.index[:2]) == ["Cooperative messages", "Faulty messages"]
    cooperative, faulty = table.loc["Cooperative messages"], table.loc["Faulty messages"]
    assert cooperative["autocorrelation_mean"] > 0.9
    assert abs(faulty["autocorrelation_mean"]) < 0.2
    assert faulty["entropy_mean"] > cooperative["entropy_mean"] + 0.3


def test_the_report_cuts_the_thesis_tables_with_their_rows_and_columns(stats_outputs, tmp_path):
    reference = pd.read_csv(ROOT / "reference" / "thesis_tables.csv", dtype={"table": str})
    scenarios = tmp_path / "scenarios"
    (scenarios / "discovery").mkdir(parents=True)
    (scenarios / "discovery" / "stats").symlink_to(stats_outputs / "tables")
    for table in ("6.1", "6.2", "6.5"):
        cells = per_seed(scenarios, table, THESIS_TABLES[table], SEEDS)
        assert sorted(set(cells.seed)) == SEEDS
        ours = load_ours(cells, Bootstrap())
        assert set(ours.n_seeds) == {len(SEEDS)}
        thesis = reference[reference.table == table]
        assert list(dict.fromkeys(ours["row"])) == list(dict.fromkeys(thesis.row))
        assert list(dict.fromkeys(ours["column"])) == list(dict.fromkeys(thesis.column))


def test_metrics_team_and_decay_outputs(stats_outputs):
    metrics = json.loads((stats_outputs / "metrics.json").read_text())
    assert set(metrics) == {f"seed_{seed}" for seed in SEEDS}
    assert set(metrics["seed_1"]) == {f"{t} messages" for t in ("Cooperative", *LABELS)}
    team = json.loads((stats_outputs / "tables" / "team.json").read_text())
    assert team["team_rows"] == ["Cooperative messages"]
    decay = pd.read_csv(stats_outputs / "decay.csv")
    assert sorted(decay["lag"].unique()) == list(range(1, 11))
    assert (stats_outputs / "decay.png").stat().st_size > 0


def test_missing_log_exits_2(tmp_path):
    result = run_stats(tmp_path, tmp_path / "nowhere")
    assert result.returncode == 2
    assert "cooperative/seed_0.npz" in result.stderr
