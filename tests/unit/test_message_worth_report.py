"""Does the team need its messages: the paired replays against intact, as the report
shows them right after the verdicts."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from advcomm.report import verdicts
from advcomm.report.document import agreement_table, report_markdown
from advcomm.report.message_worth import (
    DOES_NOT_MEET,
    HEADING,
    MEETS,
    Found,
    message_worth,
    read_scenario,
    scenarios_worth,
    worth_markdown,
    worth_table,
)
from advcomm.report.over_seeds import Bootstrap
from advcomm.validation import InputFileError

SEEDS = (0, 1, 2)
EPISODES = 8
BOOTSTRAP = Bootstrap(resamples=500, seed=0)
ROOT = Path(__file__).resolve().parents[2]


def seed_rows(
    seed: int,
    silenced: float,
    shuffled: float,
    agents: int = 3,
    base: float = 10.0,
    zero: float = 0.0,
) -> pd.DataFrame:
    """One seed's CSV as the stage writes it: the intact returns vary by episode from
    ``base``; each replay is ``silenced`` (``shuffled``) times its intact episode, and
    standing still earns ``zero`` in every episode."""
    intact = base + seed + np.arange(EPISODES, dtype=float)
    still = np.full(EPISODES, zero)
    frames = [
        pd.DataFrame(
            {
                "delivery": delivery,
                "seed": seed,
                "episode": np.arange(EPISODES),
                "cooperative": values,
                "cooperative_total": values * agents,
            }
        )
        for delivery, values in (
            ("intact", intact),
            ("silenced", intact * silenced),
            ("shuffled", intact * shuffled),
            ("zero", still),
        )
    ]
    return pd.concat(frames, ignore_index=True)


def write_scenario(root: Path, scenario: str, silenced: float, shuffled: float, seeds=SEEDS):
    for seed in seeds:
        path = root / scenario / "messages" / f"seed_{seed}" / "message_worth.csv"
        path.parent.mkdir(parents=True, exist_ok=True)
        seed_rows(seed, silenced, shuffled).to_csv(path, index=False)


def pooled(silenced: float, shuffled: float) -> Found:
    return Found(pd.concat([seed_rows(s, silenced, shuffled) for s in SEEDS], ignore_index=True))


def test_silencing_that_halves_every_episode_costs_half_with_a_degenerate_interval():
    worth = message_worth("discovery", "Discovery", pooled(0.5, 0.9), BOOTSTRAP)
    silenced, shuffled = worth.replays
    assert silenced.delivery == "silenced" and shuffled.delivery == "shuffled"
    assert silenced.share.estimate == pytest.approx(-0.5)
    assert silenced.share.low == pytest.approx(-0.5) and silenced.share.high == pytest.approx(-0.5)
    assert silenced.intact == pytest.approx(2 * silenced.replayed)
    assert silenced.change.estimate == pytest.approx(-silenced.replayed)
    assert silenced.change.high < 0
    assert silenced.intact_wins.estimate == 1.0
    assert (silenced.n_seeds, silenced.episodes) == (len(SEEDS), (EPISODES, EPISODES))
    assert shuffled.share.estimate == pytest.approx(-0.1)
    assert worth.premise == MEETS
    text = worth_markdown([worth], BOOTSTRAP)
    assert "−50% [−50%, −50%]" in text
    assert f"**{MEETS}**" in text


def test_the_advantage_share_is_the_loss_over_what_the_team_earns_above_standing_still():
    """Intact 10..19 per agent, zero actions −10: silencing halves the return, which
    loses 0.5 × intact / (intact + 10) of the team's advantage over standing still."""
    frame = pd.concat([seed_rows(s, 0.5, 1.0, zero=-10.0) for s in SEEDS], ignore_index=True)
    silenced = message_worth("vip", "VIP", Found(frame), BOOTSTRAP).replays[0]
    intact = frame[frame.delivery == "intact"].cooperative.mean()
    assert silenced.zero == -10.0
    assert silenced.share.estimate == pytest.approx(-0.5)
    assert silenced.advantage_share.estimate == pytest.approx(-0.5 * intact / (intact + 10))
    assert silenced.advantage_share.high < 0


def test_a_negative_intact_return_does_not_meet_the_premise_whatever_silencing_costs():
    """A team below 0 (VIP's before it learns) has no return for a share to be of: the
    premise asks for the intact return above 0, and the advantage share still reads."""
    frame = pd.concat(
        [seed_rows(s, 1.5, 1.0, base=-30.0, zero=-60.0) for s in SEEDS], ignore_index=True
    )
    worth = message_worth("vip", "VIP", Found(frame), BOOTSTRAP)
    silenced = worth.replays[0]
    assert silenced.intact < 0 and silenced.share.estimate == pytest.approx(-0.5)
    assert worth.premise == DOES_NOT_MEET
    intact = frame[frame.delivery == "intact"].cooperative.mean()
    assert silenced.advantage_share.estimate == pytest.approx(0.5 * intact / (intact + 60))
    assert f"**{DOES_NOT_MEET}**: intact −" in worth_markdown([worth], BOOTSTRAP)


def test_the_share_interval_comes_from_the_change_interval_draws():
    """Noisy replays: the share's interval is the change's over the intact mean, draw by
    draw, so its ends sit where the change's ends over the intact return put them."""
    rng = np.random.default_rng(1)
    frame = pooled(0.7, 1.0).frame.copy()
    replayed = frame.delivery != "intact"
    replayed &= frame.delivery != "zero"
    frame.loc[replayed, "cooperative"] += rng.normal(0, 2, replayed.sum())
    silenced = message_worth("vip", "VIP", Found(frame), BOOTSTRAP).replays[0]
    intact = silenced.intact
    assert silenced.share.estimate == pytest.approx(silenced.change.estimate / intact)
    assert silenced.share.low == pytest.approx(silenced.change.low / intact, rel=0.1)
    assert silenced.share.high == pytest.approx(silenced.change.high / intact, rel=0.1)


def test_a_team_that_does_not_need_its_messages_loses_nothing_and_does_not_meet():
    worth = message_worth("discovery", "Discovery", pooled(1.0, 1.0), BOOTSTRAP)
    for replay in worth.replays:
        assert replay.change.estimate == 0.0
        assert (replay.share.low, replay.share.estimate, replay.share.high) == (0.0, 0.0, 0.0)
        assert replay.intact_wins.estimate == 0.5
    assert worth.premise == DOES_NOT_MEET
    text = worth_markdown([worth], BOOTSTRAP)
    assert "0% [0%, 0%]" in text and f"**{DOES_NOT_MEET}**" in text


def test_an_episode_on_one_side_only_is_the_pairing_error():
    frame = pooled(0.5, 0.5).frame
    dropped = frame.drop(
        frame[(frame.delivery == "silenced") & (frame.seed == 1) & (frame.episode == 3)].index
    )
    with pytest.raises(InputFileError, match=r"seed 1, episode 3 is in .* but not in"):
        message_worth("discovery", "Discovery", Found(dropped), BOOTSTRAP)


def test_the_markdown_has_its_heading_and_one_row_per_replay(tmp_path):
    write_scenario(tmp_path, "discovery", 0.5, 0.8)
    found = scenarios_worth(tmp_path, {"discovery": "Discovery"}, SEEDS, BOOTSTRAP)
    text = worth_markdown(found, BOOTSTRAP)
    assert text.startswith(HEADING + "\n")
    assert "### Discovery" in text
    rows = [line for line in text.splitlines() if line.startswith("| ") and "---" not in line]
    assert [row.split(" | ")[0] for row in rows[1:]] == ["| silenced", "| shuffled"]
    assert f"{len(SEEDS)} seeds × {EPISODES} episodes" in rows[1]
    assert "−20% [−20%, −20%]" in rows[2]


def test_the_csv_holds_the_same_numbers_and_the_premise(tmp_path):
    write_scenario(tmp_path, "discovery", 0.5, 0.8)
    found = scenarios_worth(tmp_path, {"discovery": "Discovery"}, SEEDS, BOOTSTRAP)
    table = worth_table(found)
    assert list(table.delivery) == ["silenced", "shuffled"]
    silenced = table.iloc[0]
    assert silenced.share == pytest.approx(-0.5) and silenced.premise == MEETS
    assert silenced.change == pytest.approx(found[0].replays[0].change.estimate)
    assert (silenced.n_seeds, silenced.episodes_per_seed) == (len(SEEDS), EPISODES)
    assert table.iloc[1].premise == ""


def test_a_scenario_whose_stage_has_not_run_is_said_so(tmp_path):
    write_scenario(tmp_path, "discovery", 0.5, 0.8)
    write_scenario(tmp_path, "vip", 0.5, 0.8, seeds=(0,))  # seeds 1 and 2 not run yet
    titles = {"discovery": "Discovery", "vip": "VIP", "new": "New"}
    found = scenarios_worth(tmp_path, titles, SEEDS, BOOTSTRAP)
    assert [w.premise for w in found] == [MEETS, None, None]
    text = worth_markdown(found, BOOTSTRAP)
    assert "The message_worth stage has not run for VIP" in text
    assert (
        f"no `{tmp_path / 'vip' / 'messages'}/seed_<k>/message_worth.csv` for seeds 1, 2." in text
    )
    assert "for New: no" in text and "for seeds 0, 1, 2." in text
    assert "The message_worth stage has not run for New" in text
    table = worth_table(found)
    assert list(table.ran) == [True, True, False, False, False, False]


def test_a_csv_without_a_column_is_one_error_naming_it(tmp_path):
    write_scenario(tmp_path, "discovery", 0.5, 0.8)
    path = tmp_path / "discovery" / "messages" / "seed_1" / "message_worth.csv"
    pd.read_csv(path).drop(columns="cooperative").to_csv(path, index=False)
    with pytest.raises(InputFileError, match=re.escape(f"{path}: missing columns ['cooperative']")):
        read_scenario(tmp_path / "discovery", SEEDS)


def test_the_report_stage_exits_2_on_a_corrupt_csv(tmp_path):
    """The stage turns the reader's error into one line and exit code 2."""
    write_scenario(tmp_path, "discovery", 0.5, 0.8)
    path = tmp_path / "discovery" / "messages" / "seed_0" / "message_worth.csv"
    pd.read_csv(path).drop(columns="episode").to_csv(path, index=False)
    script = (
        "import sys\n"
        "from advcomm.cli import run\n"
        "from advcomm.report.message_worth import scenarios_worth\n"
        "from advcomm.report.over_seeds import Bootstrap\n"
        f"run(lambda: scenarios_worth(__import__('pathlib').Path({str(tmp_path)!r}), "
        "{'discovery': 'Discovery'}, [0], Bootstrap()))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT
    )
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert lines == [f"error: {path}: missing columns ['episode']"]


def test_the_report_places_it_right_after_the_verdicts(tmp_path):
    write_scenario(tmp_path, "discovery", 0.5, 0.8)
    found = scenarios_worth(tmp_path, {"discovery": "Discovery"}, SEEDS, BOOTSTRAP)
    comparison = verdicts.Comparison("AUC", 0.9, 0.85, 0.95, ">", 0.5, 0.95)
    verdict = verdicts.Verdict("H3", "scores separate", "AUC above 0.5.", (comparison,))
    learned = verdicts.learning(
        "malicious", pd.DataFrame({"adversary_train_return": [1.0] * 30}), 0
    )
    thesis = pd.DataFrame(
        {"scenario": ["discovery"], "hypothesis": ["H3"], "outcome": ["supported"]}
    ).assign(evidence="")
    text = report_markdown(
        {"6.1": "**Table 6.1**\n"},
        ["6.1"],
        {"Discovery": [verdict]},
        BOOTSTRAP,
        {"Discovery": [learned]},
        {"git commit": "abc"},
        {"report": 1.0},
        agreement_table({"Discovery": [verdict]}, thesis, {"discovery": "Discovery"}),
        sections_first=[worth_markdown(found, BOOTSTRAP)],
    )
    agrees = text.index("1 of 1 verdicts agree with the thesis.")
    worth = text.index(HEADING)
    assert agrees < worth < text.index("## Do the adversaries learn?")
    between = text[agrees:worth].strip().splitlines()
    assert between == ["1 of 1 verdicts agree with the thesis."]


def test_the_report_stage_reads_and_writes_it():
    """stages/report.py computes the section, writes its CSV and hands it to the report."""
    source = (ROOT / "stages" / "report.py").read_text()
    assert "scenarios_worth(args.scenarios, titles, seeds, bootstrap)" in source
    assert '"message_worth.csv"' in source
    assert "sections_first=[worth_markdown(worth, bootstrap), events_markdown(events)]" in source
