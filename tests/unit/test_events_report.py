"""What the team does: event counters per role, from the stages' per-seed CSVs to the
report's table, on counts with known answers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from advcomm.evaluation.events import COLUMNS, FILE, event_rows
from advcomm.report.events import (
    HEADING,
    events_csv,
    events_markdown,
    events_table,
    scenarios_events,
)
from advcomm.validation import InputFileError

ROLES = ("vip", "regular", "regular", "regular")


def test_a_role_reads_its_agents_mean_so_a_shared_event_reads_as_its_count():
    hits = np.array([[4.0, 4.0, 4.0, 4.0], [2.0, 2.0, 2.0, 2.0]], dtype=np.float32)
    stops = np.array([[0.0, 3.0, 0.0, 0.0], [0.0, 1.0, 2.0, 3.0]], dtype=np.float32)
    rows = event_rows("intact", 7, ROLES, {"vip_hits": hits, "projectiles_stopped": stops})
    assert tuple(rows.columns) == COLUMNS
    shields = rows[(rows.role == "regular") & (rows.event == "projectiles_stopped")]
    np.testing.assert_allclose(shields.per_agent, [1.0, 2.0])
    vip_hits = rows[(rows.role == "vip") & (rows.event == "vip_hits")]
    np.testing.assert_allclose(vip_hits.per_agent, [4.0, 2.0])
    assert set(rows.seed) == {7} and list(shields.episode) == [0, 1]


def test_no_counters_make_no_rows():
    assert event_rows("intact", 0, ROLES, {}).empty


def seed_rows(condition: str, seed: int, roles, hits: float, stops: float) -> pd.DataFrame:
    episodes = 3
    counts = {
        "vip_hits": np.full((episodes, len(roles)), hits, np.float32),
        "projectiles_stopped": np.full((episodes, len(roles)), stops, np.float32),
    }
    return event_rows(condition, seed, roles, counts)


def test_the_table_averages_seeds_and_names_an_adversary_column():
    rows = pd.concat(
        [
            seed_rows("cooperative", 0, ROLES, hits=10, stops=1),
            seed_rows("cooperative", 1, ROLES, hits=20, stops=3),
            seed_rows("malicious", 0, (*ROLES, "malicious"), hits=30, stops=0),
        ]
    )
    table = events_table(rows)
    assert list(table.index) == ["learned team, intact", "malicious"]
    assert table.loc["learned team, intact", ("vip", "vip_hits")] == pytest.approx(15.0)
    assert table.loc["learned team, intact", ("regular", "projectiles_stopped")] == 2.0
    assert table.loc["malicious", ("adversary", "vip_hits")] == 30.0
    assert np.isnan(table.loc["learned team, intact", ("adversary", "vip_hits")])


def write(root, scenario, source, seed, frame):
    folder = root / scenario / source / f"seed_{seed}"
    folder.mkdir(parents=True, exist_ok=True)
    frame.to_csv(folder / FILE, index=False)


def test_the_report_reads_both_stages_files_and_says_which_are_missing(tmp_path):
    for seed in (0, 1):
        write(tmp_path, "vip", "stats", seed, seed_rows("cooperative", seed, ROLES, 10, 1))
        write(tmp_path, "vip", "messages", seed, seed_rows("silenced", seed, ROLES, 16, 0))
    write(tmp_path, "discovery", "stats", 0, seed_rows("cooperative", 0, ROLES, 1, 1))
    found = scenarios_events(tmp_path, {"vip": "VIP", "discovery": "Discovery"}, (0, 1))
    text = events_markdown(found)
    assert text.startswith(HEADING + "\n")
    rows = [line for line in text.splitlines() if line.startswith("| learned team")]
    assert rows == [
        "| learned team, intact | 10.0 | 1.0 | 10.0 | 1.0 |",
        "| learned team, silenced | 16.0 | 0.0 | 16.0 | 0.0 |",
    ]
    assert "| condition | vip: vip hits | vip: projectiles stopped | regular: vip hits |" in text
    assert "### Discovery\n\nNot yet counted: no `" in text and "(and 1 more)" in text
    long = events_csv(found)
    assert set(long.scenario) == {"vip"} and len(long) == 8


def test_a_csv_without_a_column_is_one_error_naming_it(tmp_path):
    write(
        tmp_path, "vip", "stats", 0, seed_rows("cooperative", 0, ROLES, 1, 1).drop(columns="role")
    )
    write(tmp_path, "vip", "messages", 0, seed_rows("silenced", 0, ROLES, 1, 1))
    with pytest.raises(InputFileError, match=r"events.csv: missing columns \['role'\]"):
        scenarios_events(tmp_path, {"vip": "VIP"}, (0,))
