"""The whole DAG on the smoke profile (one seed, run in each stage's process), in a
throw-away copy of this checkout; several seeds on a Ray cluster, with a scenario,
detector and defence added as docs/extending.md shows, are
tests/e2e/test_extension_on_cluster.py."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import mlflow
import pandas as pd
import pytest
import torch
import yaml

from advcomm import adaptive
from advcomm.params import parse_params
from advcomm.report.thesis_numbering import THESIS_TABLES

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.e2e
ENV = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}
# 738 s on the 2-core machine on 2026-12-21, 1620 s on 2026-12-22 (half speed that day)
DAG_TIMEOUT_S = 3600

# every stage that trains, collects messages or rolls out a policy: all build the graph
TRAINING_COLLECTION_ROLLOUTS = re.compile(
    r"(train_(coop|adversary|omniscient)|collect_\w+|filtered_\w+|multi_adversary)@"
)


@pytest.fixture(scope="module")
def smoke_copy(tmp_path_factory) -> Path:
    dest = tmp_path_factory.mktemp("smoke")
    result = subprocess.run(
        [str(ROOT / "tools" / "smoke.sh"), str(dest)],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=DAG_TIMEOUT_S,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return dest


def reference_table(table: str) -> pd.DataFrame:
    reference = pd.read_csv(ROOT / "reference" / "thesis_tables.csv", dtype={"table": str})
    return reference[reference.table == table]


def test_every_declared_output_exists_and_parses(smoke_copy):
    lock = yaml.safe_load((smoke_copy / "dvc.lock").read_text())
    outputs = [
        smoke_copy / out["path"] for stage in lock["stages"].values() for out in stage["outs"]
    ]
    assert len(outputs) > 50
    for path in outputs:
        assert path.exists(), path
        files = sorted(path.rglob("*")) if path.is_dir() else [path]
        for file in files:
            if file.suffix == ".json":
                json.loads(file.read_text())
            elif file.suffix == ".csv":
                pd.read_csv(file)


def test_smoke_profile_was_applied(smoke_copy):
    summary = json.loads((smoke_copy / "data" / "vip" / "random_baseline.json").read_text())
    assert summary["episodes"] == 2  # 1 episode x 2 envs, not the thesis's 60 envs


def smoke_runs(smoke_copy: Path) -> list:
    mlflow.set_tracking_uri(f"sqlite:///{smoke_copy / 'mlflow.db'}")
    return mlflow.search_runs(experiment_names=["advcomm"], output_format="list")


def test_one_finished_mlflow_run_per_stage_execution(smoke_copy):
    lock = yaml.safe_load((smoke_copy / "dvc.lock").read_text())
    runs = smoke_runs(smoke_copy)
    stage_runs = [r for r in runs if "dvc_stage" in r.data.tags]
    assert sorted(r.data.tags["dvc_stage"] for r in stage_runs) == sorted(lock["stages"])
    assert {r.info.status for r in runs} == {"FINISHED"}
    named = [r for r in stage_runs if r.data.tags["dvc_stage"] != "report"]  # it: dvc repro @
    assert all(r.info.run_name == r.data.tags["dvc_stage"] for r in named)
    assert all(r.data.tags["seeds"] == "0" for r in stage_runs)
    seed_runs = [r for r in runs if "dvc_stage" not in r.data.tags]
    assert all(r.info.run_name.endswith("/seed_0") for r in seed_runs)
    trained = [r for r in seed_runs if r.data.tags["stage"].startswith("train_")]
    # per scenario: cooperative, four adversary types, omniscient, detector, ensemble and
    # three adaptive attackers
    assert len(trained) == 2 * (1 + 4 + 1 + 1 + 1 + 3)
    for run in trained:  # the stage's own params and metrics land in its seed's run
        assert run.data.params and run.data.metrics, run.info.run_name
        assert run.data.tags["seed"] == "0", run.info.run_name


def test_report_lists_the_wall_time_of_every_stage_run_before_it(smoke_copy):
    report = (smoke_copy / "reports" / "REPORT.md").read_text()
    runs = smoke_runs(smoke_copy)
    started = next(r.info.start_time for r in runs if r.data.tags["stage"] == "report")
    before = [r for r in runs if r.info.end_time <= started]
    assert len(before) >= len(runs) - 3  # all but the report and, maybe, the animations
    stage_runs = [r.info.run_name for r in before if "dvc_stage" in r.data.tags]
    for family in {name.split("@")[0] for name in stage_runs}:
        count = sum(name.split("@")[0] == family for name in stage_runs)
        line = rf"^- {re.escape(family)}: {count} runs?, [0-9,.]+ s in all, longest [0-9,.]+ s"
        assert re.search(line, report, re.MULTILINE), family
    assert not re.search(r"^- \S+/seed_\d+:", report, re.MULTILINE)  # seeds stay in MLflow


@pytest.mark.parametrize("table", list(THESIS_TABLES))
def test_every_thesis_table_has_our_value_in_every_thesis_cell(smoke_copy, table):
    side = pd.read_csv(smoke_copy / "reports" / "tables" / f"table_{table}.csv")
    reference = reference_table(table)
    cells = set(zip(side.row, side.column, strict=True))
    thesis_cells = set(zip(reference.row, reference.column, strict=True))
    assert thesis_cells <= cells
    ours_only = side[[cell not in thesis_cells for cell in cells_of(side)]]
    assert ours_only.column.str.contains("(team total)", regex=False).all()
    assert ours_only.mean_thesis.isna().all()
    assert side[["mean_ours", "low_ours", "high_ours", "std_ours"]].notna().all().all()
    assert (side.n_seeds == 1).all()


def cells_of(frame: pd.DataFrame) -> list[tuple[str, str]]:
    return list(zip(frame.row, frame.column, strict=True))


def test_report_has_verdicts_for_every_hypothesis_and_both_sides(smoke_copy):
    report = (smoke_copy / "reports" / "REPORT.md").read_text()
    for hypothesis in ("H1", "H2", "H3", "H4", "H5", "H6"):
        assert report.count(f"**{hypothesis}**") == 2  # Discovery and VIP
    assert "profiles/smoke.yaml" in report
    assert "- training device: `cpu`" in report  # from the training runs' tags
    for table in ("6.1", "6.4", "6.13"):
        assert f"**Table {table}**" in report
        side = pd.read_csv(smoke_copy / "reports" / "tables" / f"table_{table}.csv")
        thesis_cells = side[~side.column.str.contains("(team total)", regex=False)]
        assert thesis_cells[["mean_ours", "mean_thesis"]].notna().all().all()


def test_report_is_the_parent_mlflow_run_of_the_stage_runs(smoke_copy):
    """The run that stands for the whole dvc repro is named for it and its commit, holds
    the headline metrics, and every stage's run nests under it."""
    runs = smoke_runs(smoke_copy)
    report = [r for r in runs if r.data.tags["stage"] == "report"]
    assert len(report) == 1
    assert report[0].info.run_name == f"dvc repro @ {report[0].data.tags['git_commit'][:7]}"
    assert "mlflow.parentRunId" not in report[0].data.tags
    assert report[0].data.metrics["vip.verdicts_compared"] == 6
    stage_runs = [r for r in runs if "dvc_stage" in r.data.tags]
    before = [r for r in stage_runs if r.info.end_time <= report[0].info.start_time]
    assert len(before) >= len(stage_runs) - 3  # all but the report and, maybe, animations
    assert all(r.data.tags["mlflow.parentRunId"] == report[0].info.run_id for r in before)
    parents = {r.info.run_id for r in stage_runs}
    seed_runs = [r for r in runs if "seed" in r.data.tags]
    assert seed_runs and all(r.data.tags["mlflow.parentRunId"] in parents for r in seed_runs)


def dvc(copy: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(ROOT / ".venv" / "bin" / "dvc"), *args],
        cwd=copy,
        capture_output=True,
        text=True,
        env=ENV,
        timeout=600,
    )


def learners(copy: Path) -> list[str]:
    """Every type whose curve the report tests: params' agent types, the omniscient agent,
    then each adaptive attacker."""
    return adaptive.learners(parse_params(yaml.safe_load((copy / "params.yaml").read_text())))


def test_dvc_metrics_show_prints_the_headline_and_no_per_seed_statistic(smoke_copy):
    result = dvc(smoke_copy, "metrics", "show", "--json")
    assert result.returncode == 0, result.stderr
    shown = json.loads(result.stdout)
    files = {name for run in shown.values() for name in run["data"]}
    assert files == {"reports/metrics/headline.json"}
    headline = shown[next(iter(shown))]["data"]["reports/metrics/headline.json"]["data"]
    for scenario in ("discovery", "vip"):
        entry = headline[scenario]
        # a share of a return of 0 is null, which DVC leaves out: the counts are always there
        assert {"team_return", "verdicts_agree", "verdicts_compared"} <= set(entry)
        assert list(entry["seeds_rose"]) == learners(smoke_copy)
        assert "filter" in entry["defence_gain_over_none"]


def test_dvc_plots_show_draws_every_training_curve(smoke_copy, tmp_path):
    """The learning stage's plots: one file a curve and seed, cooperative, each type,
    omniscient, each adaptive attacker and the ablation ensemble's team, drawn into one
    page by dvc plots show."""
    curves = ["cooperative", *learners(smoke_copy), "ensemble"]
    for scenario in ("discovery", "vip"):
        folder = smoke_copy / "reports" / "scenarios" / scenario / "curves"
        assert {path.stem for path in folder.glob("*.csv")} == {f"{c}_seed_0" for c in curves}
        frame = pd.read_csv(folder / "malicious_seed_0.csv")
        assert list(frame.columns) == ["iteration", "return"] and frame["return"].notna().all()
    result = dvc(smoke_copy, "plots", "show", "--json", "reports/scenarios/vip/curves")
    assert result.returncode == 0, result.stderr
    shown = json.loads(result.stdout)["data"]
    assert any("malicious_seed_0.csv" in name for name in shown), list(shown)[:5]


def test_make_table_prints_ours_and_the_thesis(smoke_copy):
    result = subprocess.run(
        [sys.executable, "tools/show_table.py", "6.4"],
        cwd=smoke_copy,
        capture_output=True,
        text=True,
        env=ENV,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert "**Table 6.4**" in result.stdout
    assert "Cooperative reward / With filtering — ours" in result.stdout
    assert "Cooperative reward / With filtering — thesis" in result.stdout


@pytest.mark.parametrize(("scenario", "k", "team"), [("discovery", 6, 5), ("vip", 4, 4)])
def test_multi_adversary_runs_add_k_adversaries_to_the_unchanged_team(
    smoke_copy, scenario, k, team
):
    from advcomm.messages import read_log

    log = read_log(smoke_copy / "data" / scenario / "multi" / "seed_0" / f"{k}_filtered.npz")
    assert len(log.roles) == team + k
    assert log.roles[team:] == ("malicious",) * k
    assert log.metadata["policy"].endswith("adv/malicious/seed_0/policy.pt")


def test_second_repro_runs_nothing(smoke_copy):
    result = subprocess.run(
        ["dvc", "repro"], cwd=smoke_copy, capture_output=True, text=True, env=ENV, timeout=300
    )
    assert result.returncode == 0, result.stderr
    assert "Running stage" not in result.stdout
    assert "Data and pipelines are up to date" in result.stdout


def test_a_change_to_the_communication_graph_makes_every_dependent_stage_stale(smoke_copy):
    graph = smoke_copy / "src" / "advcomm" / "comms" / "graph.py"
    original = graph.read_text()
    try:
        graph.write_text(original + "\n# an edit\n")
        result = subprocess.run(
            ["dvc", "status"], cwd=smoke_copy, capture_output=True, text=True, env=ENV
        )
        assert result.returncode == 0, result.stderr
        stale = set(re.findall(r"^(\S+):", result.stdout, re.MULTILINE))
    finally:
        graph.write_text(original)
    lock = yaml.safe_load((smoke_copy / "dvc.lock").read_text())
    expected = {s for s in lock["stages"] if TRAINING_COLLECTION_ROLLOUTS.match(s)}
    n_types = len(yaml.safe_load((smoke_copy / "params.yaml").read_text())["agents"]["types"])
    per_scenario = (1 + n_types + 1) * 2 + (n_types + 1) + 1  # train, collect, rollouts, multi
    assert len(expected) == 2 * per_scenario
    assert expected <= stale


def test_the_report_opens_with_what_messages_are_worth(smoke_copy):
    """Stage message_worth replayed each scenario's team silenced and shuffled, and
    played it standing still, paired with its intact episodes, and the report shows it
    right after the verdicts."""
    episodes = yaml.safe_load((smoke_copy / "params.yaml").read_text())["collect"]["episodes"]
    for scenario in ("discovery", "vip"):
        table = pd.read_csv(
            smoke_copy
            / "reports"
            / "scenarios"
            / scenario
            / "messages"
            / "seed_0"
            / "message_worth.csv"
        )
        assert table.groupby("delivery").size().to_dict() == {
            "intact": episodes,
            "shuffled": episodes,
            "silenced": episodes,
            "zero": episodes,
        }
    report = (smoke_copy / "reports" / "REPORT.md").read_text()
    assert report.index("Does the team need its messages?") < report.index("## Provenance")
    worth = pd.read_csv(smoke_copy / "reports" / "tables" / "message_worth.csv")
    assert set(worth.scenario) == {"discovery", "vip"}
    assert report.index("Does the team need its messages?") < report.index("## What the team does")
    events = pd.read_csv(smoke_copy / "reports" / "tables" / "events.csv")
    assert set(events.scenario) == {"discovery", "vip"}
    vip = events[events.scenario == "vip"]
    assert {"learned team, intact", "learned team, silenced", "malicious"} <= set(vip.condition)
    assert {"scripted: all-knowing", "scripted: in range"} <= set(vip.condition)
    assert {"vip_hits", "vip_targets_captured", "projectiles_stopped"} <= set(vip.event)


def test_every_defence_met_every_attack_on_the_same_episodes(smoke_copy):
    """Stage defences: each defence of params, per scenario, against the team alone, each
    type, the omniscient agent and each multi-adversary count, the same episodes under
    each; the report's Defences table and figure, and a run tagged with each defence."""
    params = yaml.safe_load((smoke_copy / "params.yaml").read_text())
    defences, episodes = params["defences"]["run"], params["collect"]["episodes"]
    assert len(defences) == 6
    for scenario, section in params["scenarios"].items():
        folder = smoke_copy / "reports" / "scenarios" / scenario / "defences"
        played = {d: pd.read_csv(folder / d / "seed_0.csv") for d in defences}
        attacks = {("none", 0), *((t, 1) for t in [*params["agents"]["types"], "omniscient"])}
        attacks |= {("malicious", k) for k in section["multi_adversaries"]}
        attacks |= {(f"adaptive_{d}", 1) for d in params["defences"]["adaptive"]}
        for frame in played.values():
            assert set(zip(frame.attack, frame.adversaries, strict=True)) == attacks
            assert (frame.groupby(["attack", "adversaries"]).size() == episodes).all()
        alone = {
            d: frame[frame.attack == "none"].reset_index(drop=True) for d, frame in played.items()
        }
        assert alone["none"].adversarial.isna().all()
        # with nobody to silence the oracle plays the very episodes of no defence
        pd.testing.assert_series_equal(alone["oracle"].cooperative, alone["none"].cooperative)
        assert (smoke_copy / "reports" / "figures" / f"defences_{scenario}.png").is_file()
    table = pd.read_csv(smoke_copy / "reports" / "tables" / "defences.csv")
    assert set(table.scenario) == set(params["scenarios"])
    report = (smoke_copy / "reports" / "REPORT.md").read_text()
    assert report.index("## Defences") < report.index("## Provenance")
    tagged = {
        (r.data.tags["dvc_stage"], r.data.tags.get("defence"))
        for r in smoke_runs(smoke_copy)
        if r.data.tags.get("dvc_stage", "").startswith("defences@")
    }
    assert tagged == {(f"defences@{s}-{d}", d) for s in params["scenarios"] for d in defences}


def test_every_trainable_defence_has_its_adaptive_stage_and_row(smoke_copy):
    """Each defence an attacker can be trained against: its stage (the filter's is
    train_omniscient), an attacker that keeps the malicious policy's team and records what
    it was trained against, the Defences table's adaptive row, the transfer matrix and
    the learning table's entry."""
    from advcomm.adaptive import adaptive_attacks
    from advcomm.defences import defence
    from advcomm.params import parse_params
    from advcomm.training.policy_file import load_policy

    params = parse_params(yaml.safe_load((smoke_copy / "params.yaml").read_text()))
    stages = yaml.safe_load((smoke_copy / "dvc.lock").read_text())["stages"]
    by_defence = adaptive_attacks(params)
    trainable = [d for d in params.defences.run if type(defence(d)).trainable()]
    assert list(by_defence) == trainable and len(trainable) == 4
    table = pd.read_csv(smoke_copy / "reports" / "tables" / "defences.csv")
    transfer = pd.read_csv(smoke_copy / "reports" / "tables" / "adaptive_transfer.csv")
    report = (smoke_copy / "reports" / "REPORT.md").read_text()
    for scenario in params.scenarios:
        data = smoke_copy / "data" / scenario / "adv"
        malicious, _ = load_policy(data / "malicious" / "seed_0" / "policy.pt")
        for target, attack in by_defence.items():
            stage = "train_omniscient" if attack == "omniscient" else "train_adaptive"
            name = f"{stage}@{scenario}" + ("" if attack == "omniscient" else f"-{target}")
            assert name in stages
            roles, meta = load_policy(data / attack / "seed_0" / "policy.pt")
            assert meta["adaptive_to"]["defence"] == target
            for role, weights in malicious.items():
                if role != "adversary":  # the team it is deployed beside is every defence's
                    assert all(torch.equal(weights[k], roles[role][k]) for k in weights)
            own = table[(table.scenario == scenario) & (table.defence == target) & table.adaptive]
            assert list(own.attack) == [attack]
            met = transfer[(transfer.scenario == scenario) & (transfer.trained_against == target)]
            assert set(met.deployed) == set(params.defences.run)
            assert list(met[met.own].deployed) == [target]
        learning = pd.read_csv(
            smoke_copy / "reports/scenarios" / scenario / "learning/seed_0/learning.csv"
        )
        assert set(by_defence.values()) <= set(learning.agent_type)
    assert report.count("| adaptive (against the attacker trained against") == 2
    assert report.count("Transfer, ") == 2


@pytest.mark.parametrize("name", ["none", "filter"])
def test_the_logs_a_defence_reads_hold_the_episodes_it_would_play(smoke_copy, name):
    """``none`` and ``filter`` read other stages' logs instead of playing (recorded): a
    replay of those attacks gives the very rows of their stage."""
    from advcomm.defences import DefenceInputs, defence, defended_log
    from advcomm.evaluation.defence_rows import defence_rows
    from advcomm.params import parse_params

    params = parse_params(yaml.safe_load((smoke_copy / "params.yaml").read_text()))
    data, scenario = smoke_copy / "data" / "discovery", "discovery"
    inputs = DefenceInputs(detector=data / "detector" / "seed_0" / "detector.pt")
    rows = pd.read_csv(smoke_copy / "reports/scenarios/discovery/defences" / name / "seed_0.csv")
    for k in (1, max(params.scenarios[scenario].multi_adversaries)):
        policy = data / "adv" / "malicious" / "seed_0" / "policy.pt"
        log = defended_log(defence(name), params, scenario, "malicious", policy, inputs, k)
        replayed = defence_rows("malicious", k, name, log)
        recorded = rows[(rows.attack == "malicious") & (rows.adversaries == k)]
        for column in ("cooperative", "adversarial"):
            assert replayed[column].tolist() == pytest.approx(recorded[column].tolist()), k


def test_dvc_exp_run_records_the_param_beside_the_headline_and_refuses_a_bad_value(smoke_copy):
    """Last in the module: it changes the copy's params. An experiment on a small target
    shows its param and the headline metric in dvc exp show; a bad value fails in the
    first stage with the params' one line and exit code 2."""
    committed = subprocess.run(  # as a user commits a run's headline before comparing
        "git add reports/metrics/headline.json && git -c user.name=t -c user.email=t@t "
        "commit -qm 'the smoke run' -- reports/metrics/headline.json",
        shell=True,
        cwd=smoke_copy,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert committed.returncode == 0, committed.stderr
    ran = dvc(
        smoke_copy,
        "exp",
        "run",
        "-n",
        "more-checks",
        "-S",
        "check.episodes=3",
        "random_baseline@discovery",
    )
    assert ran.returncode == 0, ran.stdout[-2000:] + ran.stderr[-2000:]
    shown = dvc(smoke_copy, "exp", "show", "--json")
    assert shown.returncode == 0, shown.stderr
    experiments = [
        rev
        for row in json.loads(shown.stdout)
        for experiment in row.get("experiments") or []
        for rev in experiment["revs"]
        if rev["name"] == "more-checks"
    ]
    assert len(experiments) == 1
    data = experiments[0]["data"]
    assert data["params"]["params.yaml"]["data"]["check"]["episodes"] == 3
    headline = data["metrics"]["reports/metrics/headline.json"]["data"]
    assert isinstance(headline["discovery"]["team_return"], float)
    bad = dvc(
        smoke_copy, "exp", "run", "-S", "scenarios.vip.task.comms_range=0", "random_baseline@vip"
    )
    assert bad.returncode != 0
    said = bad.stdout + bad.stderr
    assert "error: params.yaml: params: invalid scenarios.vip.task.comms_range=0" in said
    assert "exited with 2" in said
