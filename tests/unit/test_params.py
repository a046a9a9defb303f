"""params.yaml validation: every mistake is named by key and value."""

import copy
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from advcomm.params import ParamsError, parse_params

ROOT = Path(__file__).resolve().parents[2]
PARAMS_FILE = str(ROOT / "params.yaml")


@pytest.fixture(scope="module")
def thesis_params() -> dict:
    return yaml.safe_load((ROOT / "params.yaml").read_text())


def test_repository_params_are_valid(thesis_params):
    params = parse_params(thesis_params)
    assert params.scenarios["discovery"].num_envs == 60
    assert params.scenario_config("vip").vip_penalty == -5


def test_params_match_the_thesis_tables(thesis_params):
    reference = yaml.safe_load((ROOT / "reference" / "thesis_hyperparameters.yaml").read_text())
    discovery = thesis_params["scenarios"]["discovery"]
    for key in ("n_agents", "n_targets", "agents_per_target", "lidar_range", "comms_range"):
        assert discovery["task"][key] == reference["discovery"][key], key
    assert discovery["max_steps"] == reference["discovery"]["max_steps"]
    vip = thesis_params["scenarios"]["vip"]
    for key in ("n_projectiles", "n_vip_targets", "projectile_speed", "vip_penalty"):
        assert vip["task"][key] == reference["vip"][key], key


def test_vip_talks_past_its_lidar_and_table_b2_is_a_named_reading(thesis_params):
    """The owner's communication range is the default; Table B.2's stays one word away."""
    reference = yaml.safe_load((ROOT / "reference" / "thesis_hyperparameters.yaml").read_text())
    owners = parse_params(thesis_params).scenario_config("vip")
    assert owners.comms_range == 1.5 > owners.lidar_range
    raw = copy.deepcopy(thesis_params)
    raw["scenarios"]["vip"]["reading"] = "table_b2"
    table_b2 = parse_params(raw).scenario_config("vip")
    assert table_b2.comms_range == reference["vip"]["comms_range"] == table_b2.lidar_range
    assert table_b2.model_copy(update={"comms_range": 1.5}) == owners


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("sed",), 1, r"invalid sed=1 \(unknown key\)"),
        (("seed",), 0, r"invalid seed=0 \(unknown key\)"),  # seeds, a list, replaced it
        (("seeds",), [], r"invalid seeds=\[\]"),
        (("seeds",), [0, -3], r"invalid seeds\.1=-3"),
        (("seeds",), [1, 1], r"invalid seeds=\[1, 1\].*repeat"),
        (("parallel", "workers"), -1, r"invalid parallel\.workers=-1"),
        (("parallel", "wrokers"), 2, r"invalid parallel\.wrokers=2 \(unknown key\)"),
        (("device",), "tpu", r"invalid device='tpu'"),
        (
            ("training", "adversary_critic"),
            "shared",
            r"invalid training\.adversary_critic='shared'",
        ),
        (
            ("training", "adversary_advantage"),
            "norm",
            r"invalid training\.adversary_advantage='norm'",
        ),
        (
            ("training", "adversary_messages"),
            "noisy",
            r"invalid training\.adversary_messages='noisy'",
        ),
        (("scenarios", "discovery", "num_envs"), 0, r"scenarios\.discovery\.num_envs=0"),
        (
            ("scenarios", "discovery", "task", "comms_range"),
            0,
            r"scenarios\.discovery\.task\.comms_range=0",
        ),
        (
            ("scenarios", "vip", "task", "comms_range"),
            -1.5,
            r"invalid scenarios\.vip\.task\.comms_range=-1\.5",
        ),
        (
            ("scenarios", "vip", "reading"),
            "table_b3",
            r"invalid scenarios\.vip\.reading='table_b3' "
            r"\(unknown reading of vip; known: table_b2\)",
        ),
        (
            ("scenarios", "discovery", "reading"),
            "table_b2",
            r"invalid scenarios\.discovery\.reading='table_b2' "
            r"\(unknown reading of discovery; known: none\)",
        ),
        (("scenarios", "vip", "task", "n_projectiles"), -1, r"task\.n_projectiles=-1"),
        (("scenarios", "vip", "task", "n_agnts"), 2, r"task\.n_agnts=2 \(unknown key\)"),
        (("check", "episodes"), 0, r"check\.episodes=0"),
        (("scenarios", "vip", "multi_adversaries"), [], r"scenarios\.vip\.multi_adversaries=\[\]"),
        (("scenarios", "vip", "multi_adversaries"), [0], r"multi_adversaries\.0=0"),
        (
            ("scenarios", "vip", "schedule"),
            {"adversary_iteration": 20},
            r"invalid scenarios\.vip\.schedule\.adversary_iteration=20 \(unknown key\)",
        ),
        (
            ("scenarios", "vip", "schedule"),
            {"omniscient_iterations": 0},
            r"invalid scenarios\.vip\.schedule\.omniscient_iterations=0",
        ),
    ],
)
def test_invalid_value_is_named(thesis_params, path, value, message):
    raw = copy.deepcopy(thesis_params)
    section = raw
    for key in path[:-1]:
        section = section[key]
    section[path[-1]] = value
    with pytest.raises(ParamsError, match=message):
        parse_params(raw)


@pytest.mark.parametrize(
    ("section", "entry", "value", "merged"),
    [
        ("schedule", "adversary_iterations", 20, "schedule_of"),
        ("training", "n_minibatch_iters", 7, "training_of"),
    ],
)
def test_a_scenario_replaces_only_the_entries_it_names(
    thesis_params, section, entry, value, merged
):
    raw = copy.deepcopy(thesis_params)
    raw["scenarios"]["vip"][section] = {entry: value}
    params = parse_params(raw)

    vip, discovery = getattr(params, merged)("vip"), getattr(params, merged)("discovery")

    assert getattr(vip, entry) == value
    assert getattr(discovery, entry) == raw[section][entry]
    shared = getattr(params, section)
    assert vip.model_copy(update={entry: raw[section][entry]}) == discovery == shared


def test_the_team_trains_at_its_own_width_and_adversaries_at_num_envs(thesis_params):
    raw = copy.deepcopy(thesis_params)
    raw["scenarios"]["vip"]["cooperative_num_envs"] = 128
    params = parse_params(raw)

    assert params.training_envs("vip", "cooperative") == 128
    assert params.training_envs("vip", "adversarial") == raw["scenarios"]["vip"]["num_envs"]
    assert (
        params.training_envs("discovery", "cooperative")
        == raw["scenarios"]["discovery"]["num_envs"]
    )


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ({"n_minibatch_iters": 0}, r"scenarios\.vip\.training\.n_minibatch_iters=0 "),
        ({"gamma": 1.5}, r"scenarios\.vip\.training\.gamma=1\.5 "),
        ({"minibatches": 3}, r"scenarios\.vip\.training\.minibatches=3 \(unknown key\)"),
    ],
)
def test_a_scenario_training_entry_is_checked_as_the_shared_one(thesis_params, entry, message):
    raw = copy.deepcopy(thesis_params)
    raw["scenarios"]["vip"]["training"] = entry
    with pytest.raises(ParamsError, match=message):
        parse_params(raw)


def test_unknown_scenario_section(thesis_params):
    raw = copy.deepcopy(thesis_params)
    raw["scenarios"]["disco"] = raw["scenarios"].pop("discovery")
    with pytest.raises(ParamsError, match=r"unknown scenario scenarios\.disco"):
        parse_params(raw)


def test_cross_field_rule_names_the_key(thesis_params):
    raw = copy.deepcopy(thesis_params)
    raw["scenarios"]["discovery"]["task"]["agents_per_target"] = 9
    with pytest.raises(ParamsError, match=r"agents_per_target=9"):
        parse_params(raw)


def test_names_are_checked_against_the_registries_when_validating(thesis_params):
    from advcomm.registries import AGENT_TYPES, DETECTORS

    raw = copy.deepcopy(thesis_params)
    raw["detection"]["detector"] = "planted"
    raw["agents"]["types"] = ["faulty", "planted"]
    with pytest.raises(ParamsError, match=r"invalid agents\.types=\['faulty', 'planted'\]"):
        parse_params(raw)
    AGENT_TYPES["planted"] = "advcomm.agents.rewards:Malicious"
    with pytest.raises(ParamsError, match=r"invalid detection\.detector='planted'"):
        parse_params(raw)
    DETECTORS["planted"] = "advcomm.detection.zscore:ZScoreDetector"
    try:
        params = parse_params(raw)  # an entry added after import is accepted
    finally:
        AGENT_TYPES.pop("planted")
        DETECTORS.pop("planted", None)
    assert params.detection.detector == "planted"
    assert params.agents.types == ["faulty", "planted"]


def test_table_and_report_stages_import_no_simulator_or_learning_stack():
    """Stages that only read and write tables start at once: no torch, VMAS, TorchRL or
    PyGOD behind params validation (which checks every scenario's kwargs), the table
    builders, the statistics' row names or the report."""
    script = (
        "import sys\n"
        "import advcomm.cli, advcomm.evaluation.tables, advcomm.stats.tables\n"
        "import advcomm.report.tables, advcomm.report.verdicts, advcomm.devices\n"
        "import advcomm.stats.message_rows\n"
        f"params = advcomm.cli.load_params(__import__('pathlib').Path({PARAMS_FILE!r}))\n"
        "assert params.scenario_config('vip').n_agents == 3\n"
        "card = advcomm.stats.message_rows.scenario_card('vip')\n"
        "assert (card.display_title(), card.role_title('vip')) == ('VIP', 'VIP')\n"
        "heavy = ('torch', 'vmas', 'torchrl', 'pygod', 'benchmarl', 'tensordict')\n"
        "print(','.join(m for m in heavy if m in sys.modules))\n"
    )
    loaded = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert loaded == ""
