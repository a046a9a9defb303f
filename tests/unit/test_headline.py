"""The run's headline metrics: a handful of numbers per scenario, from the report's own
results, with known answers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from advcomm.report.defences import Attack, Defended, ScenarioDefences
from advcomm.report.headline import defences_headline, headline, learning_headline
from advcomm.report.message_worth import Found, message_worth
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.verdicts import Comparison, Learning

BOOTSTRAP = Bootstrap(resamples=200, seed=0)


def comparison(value: float) -> Comparison:
    return Comparison("x", value, value - 1, value + 1, ">", 0.0, 0.95)


def defended(defence: str, change: float) -> Defended:
    return Defended(defence, comparison(0.0), comparison(change), comparison(0.5), None, None)


def attack(name: str, changes: dict[str, float]) -> Attack:
    rows = tuple(defended(d, c) for d, c in {"none": 0.0, **changes}.items())
    return Attack(name, 1, comparison(0.0), rows, 3, (8, 8))


def test_a_defence_reads_its_mean_change_over_the_attacks_not_the_team_alone():
    found = ScenarioDefences(
        "vip",
        "VIP",
        (
            attack("none", {"filter": -5.0, "oracle": 0.0}),
            attack("malicious", {"filter": 2.0, "oracle": 6.0}),
            attack("disruptive", {"filter": 4.0, "oracle": 2.0}),
        ),
        Path("unused"),
    )
    assert defences_headline(found) == {"filter": 3.0, "oracle": 4.0}


def test_seeds_that_rose_are_counted_per_learner_type():
    def result(agent_type, seed, last):
        return Learning(agent_type, seed, "adversary_train_return", 60, 10, 0.0, last, 1.0)

    results = [result("malicious", 0, 5.0), result("malicious", 1, 1.0), result("faulty", 0, 9)]
    assert learning_headline(results) == {"malicious": 1, "faulty": 1}


def test_the_headline_holds_the_return_what_silencing_costs_and_the_verdicts():
    episodes = np.arange(8)
    intact = 20.0 + episodes
    frame = pd.concat(
        pd.DataFrame(
            {
                "delivery": delivery,
                "seed": 0,
                "episode": episodes,
                "cooperative": values,
                "cooperative_total": values * 3,
            }
        )
        for delivery, values in (
            ("intact", intact),
            ("silenced", intact / 2),
            ("shuffled", intact),
            ("zero", np.zeros(8)),
        )
    )
    worth = [message_worth("vip", "VIP", Found(frame), BOOTSTRAP)]
    agreement = pd.DataFrame(
        {"scenario": ["vip"] * 3, "agree": [True, False, None], "hypothesis": ["H1", "H2", "H3"]}
    )
    out = headline(worth, agreement, {"vip": []}, [])
    assert out["vip"]["team_return"] == pytest.approx(intact.mean())
    assert out["vip"]["silenced_share_of_return"] == pytest.approx(-0.5)
    assert out["vip"]["silenced_share_of_advantage"] == pytest.approx(-0.5)
    assert out["vip"]["needs_its_messages"] is True
    assert (out["vip"]["verdicts_agree"], out["vip"]["verdicts_compared"]) == (1, 2)
    assert "defence_gain_over_none" not in out["vip"]


def test_a_share_of_nothing_is_null_not_nan():
    episodes = np.arange(4)
    frame = pd.concat(
        pd.DataFrame(
            {
                "delivery": delivery,
                "seed": 0,
                "episode": episodes,
                "cooperative": np.zeros(4),
                "cooperative_total": np.zeros(4),
            }
        )
        for delivery in ("intact", "silenced", "shuffled", "zero")
    )
    worth = [message_worth("discovery", "Discovery", Found(frame), BOOTSTRAP)]
    agreement = pd.DataFrame({"scenario": [], "agree": [], "hypothesis": []})
    out = headline(worth, agreement, {}, [])["discovery"]
    assert out["team_return"] == 0.0 and out["silenced_share_of_return"] is None
