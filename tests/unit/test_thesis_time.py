"""The thesis-time benchmark: what it runs, in which order, and how it scales."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

import pytest

from advcomm.cli import InputError, load_params
from advcomm.params import parse_params
from advcomm.profiles import applied

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("thesis_time", ROOT / "benchmarks/thesis_time.py")
thesis_time = importlib.util.module_from_spec(spec)
sys.modules["thesis_time"] = thesis_time  # dataclasses look their module up
spec.loader.exec_module(thesis_time)

STAGES = ["report", "train_coop@a", "train_adversary@a-x", "collect@a-x", "train_coop@b"]
NEEDS = {
    "report": {"collect@a-x", "train_coop@b"},
    "train_coop@a": set(),
    "train_adversary@a-x": {"train_coop@a"},
    "collect@a-x": {"train_adversary@a-x"},
    "train_coop@b": set(),
}


def test_run_order_puts_dependencies_first():
    order = thesis_time.run_order(STAGES, NEEDS, set())
    assert sorted(order) == sorted(STAGES)
    for stage in order:
        assert all(order.index(up) < order.index(stage) for up in NEEDS[stage])


def test_only_selects_stages_and_everything_they_need():
    assert thesis_time.run_order(STAGES, NEEDS, {"collect"}) == [
        "train_coop@a",
        "train_adversary@a-x",
        "collect@a-x",
    ]
    assert thesis_time.run_order(STAGES, NEEDS, {"train_coop"}) == ["train_coop@a", "train_coop@b"]


def test_projection_adds_the_skipped_units_at_the_measured_rate():
    timed = thesis_time.StageTime(
        "train_coop@a", 100.0, "iteration", measured_units=3, thesis_units=1000, per_unit_s=30.0
    )
    assert timed.projected_s == pytest.approx(100.0 + 997 * 30.0)
    assert thesis_time.StageTime("stats@a", 12.5).projected_s == 12.5


def test_timing_profile_cuts_only_iteration_counts_and_epochs():
    """Per-unit times scale to the thesis only if every size that sets a unit's cost is kept."""
    thesis = load_params(ROOT / "params.yaml").model_dump()
    timing = parse_params(applied(ROOT / "params.yaml", ROOT / "profiles/timing.yaml")).model_dump()
    changed = {
        f"{section}.{key}"
        for section in thesis
        if isinstance(thesis[section], dict)
        for key in thesis[section]
        if thesis[section][key] != timing[section][key]
    }
    assert changed == {
        "schedule.cooperative_iterations",
        "schedule.adversary_iterations",
        "schedule.omniscient_iterations",
        "schedule.adaptive_iterations",
        "detection.epochs",
    }
    top = {k: v for k, v in thesis.items() if not isinstance(v, dict)}
    assert top == {
        **{k: v for k, v in timing.items() if not isinstance(v, dict)},
        "seeds": top["seeds"],
    }
    assert timing["seeds"] == [0]  # one seed's time: a seed's cost does not depend on its number


def test_a_profile_with_one_iteration_is_rejected_before_anything_runs():
    with pytest.raises(InputError, match=re.escape("schedule.adversary_iterations must be >= 2")):
        thesis_time.check_profile(Path("profiles/smoke.yaml"), set())


def test_an_unknown_stage_is_rejected():
    with pytest.raises(InputError, match="unknown stage 'train_coo'"):
        thesis_time.check_profile(Path("profiles/timing.yaml"), {"train_coo"})
