"""A scenario, a detector and a defence added as docs/extending.md shows (one module each,
plus the scenario's params.yaml section and the defence's name), run unedited through the
smoke DAG with two seeds fanned out on a real two-node Ray cluster on this machine.

The copy's params hold only the example scenario at the smoke profile's sizes, two agent
types (faulty, for H1, and malicious, for the omniscient and multi-adversary stages) and
three defences: every stage family runs, for both seeds, each seed's work as a Ray task on
either node. The thesis scenarios' whole DAG with one seed is
tests/e2e/test_smoke_pipeline.py. One DAG run covers both concerns because each run's cost
is its stages' start-up, not their work.
"""

import contextlib
import os
import re
import secrets
import socket
import subprocess
import sys
from pathlib import Path

import mlflow
import pandas as pd
import psutil
import pytest
import torch
import yaml

from docs_examples import module_blocks, params_section

pytestmark = pytest.mark.e2e
SCENARIO = "rendezvous"
SEEDS = [0, 1]
TYPES = ["faulty", "malicious"]
DEFENCES = ["none", "oracle", "norm_clip"]  # all six built-in ones: test_smoke_pipeline.py
KINDS = ("statistics", "scores", "filtering", "omniscient", "multi_adversary")
NODE_IP = "127.0.0.2"  # loopback that Ray does not map to the network address
RAY = str(Path(sys.executable).parent / "ray")
# Ray 2.60's nodes and drivers authenticate with a token (docs/seeds-and-parallel.md). `ray start
# --head` refuses to start without one, so the cluster gets its own in the environment:
# the test neither needs nor touches ~/.ray/auth_token, whatever ran before it.
ENV = {
    **os.environ,
    "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}",
    "RAY_AUTH_MODE": "token",
    "RAY_AUTH_TOKEN": secrets.token_hex(32),
}
# a DAG run's wall time on the 2-core machine was up to 2.2x that of other days (2026-12-22)
REPRO_TIMEOUT_S = 3600


def free_port() -> int:
    with socket.socket() as s:
        s.bind((NODE_IP, 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def ray_cluster():
    """A head node and a second node, one CPU each: two workers on two nodes."""
    port = free_port()
    common = [f"--node-ip-address={NODE_IP}", "--num-cpus=1", "--disable-usage-stats"]
    nodes = (
        ["--head", f"--port={port}", "--include-dashboard=false"],
        [f"--address={NODE_IP}:{port}"],
    )
    try:
        for extra in nodes:
            started = subprocess.run(
                [RAY, "start", *extra, *common],
                capture_output=True,
                text=True,
                env=ENV,
                timeout=180,
            )
            assert started.returncode == 0, started.stdout[-2000:] + started.stderr[-2000:]
        yield f"{NODE_IP}:{port}"
    finally:
        stop_cluster(port)


def stop_cluster(port: int) -> None:
    """Stop this cluster's processes only. ``ray stop`` would stop every Ray on the
    machine, a user's running stage included. Each node's daemons name the head's GCS
    address or port on their command line (a whole number: port 5025 is not 50255, and
    the local Ray instances of other test workers also run on NODE_IP); workers and agents
    are their children."""
    mark = re.compile(rf"(?:{re.escape(NODE_IP)}:|port=){port}(?!\d)")
    daemons = [
        proc
        for proc in psutil.process_iter(["cmdline"])
        if mark.search(" ".join(proc.info["cmdline"] or ()))
    ]
    procs = set(daemons)
    for proc in daemons:
        with contextlib.suppress(psutil.NoSuchProcess):
            procs.update(proc.children(recursive=True))
    for proc in procs:
        with contextlib.suppress(psutil.NoSuchProcess):
            proc.terminate()
    _, alive = psutil.wait_procs(list(procs), timeout=30)
    for proc in alive:
        with contextlib.suppress(psutil.NoSuchProcess):
            proc.kill()


def repro(copy: Path, *args: str) -> subprocess.CompletedProcess:
    env = {
        **ENV,
        "MLFLOW_TRACKING_URI": f"sqlite:///{copy / 'mlflow.db'}",
        "PYTHONPATH": str(copy / "src"),  # the copy's code, on every node
    }
    return subprocess.run(
        ["dvc", "repro", *args],
        cwd=copy,
        capture_output=True,
        text=True,
        env=env,
        timeout=REPRO_TIMEOUT_S,
    )


@pytest.fixture(scope="module")
def extended_copy(scratch_copy, tmp_path_factory, ray_cluster) -> Path:
    dest = scratch_copy(tmp_path_factory.mktemp("extended"), ENV)
    modules = module_blocks()
    assert sorted(modules) == [
        "src/advcomm/defences/norm_clip.py",
        "src/advcomm/detection/norm.py",
        f"src/advcomm/scenarios/{SCENARIO}.py",
    ]
    for path, code in modules.items():
        (dest / path).write_text(code)
    params = yaml.safe_load((dest / "params.yaml").read_text())
    section = params_section()["scenarios"][SCENARIO]
    params["scenarios"] = {SCENARIO: {**section, "num_envs": 2, "max_steps": 16}}
    params["detection"].update(detector="norm", options={})
    params["defences"]["run"] = DEFENCES
    params["defences"]["adaptive"] = []  # norm_clip keeps the default: not trainable against
    params["agents"]["types"] = TYPES
    params |= {"seeds": SEEDS, "parallel": {"workers": 2, "address": ray_cluster}}
    (dest / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    result = repro(dest)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return dest


def runs(copy: Path) -> list:
    mlflow.set_tracking_uri(f"sqlite:///{copy / 'mlflow.db'}")
    return mlflow.search_runs(experiment_names=["advcomm"], output_format="list")


def test_the_new_scenarios_stages_ran_with_the_new_detector_and_defence(extended_copy):
    lock = yaml.safe_load((extended_copy / "dvc.lock").read_text())["stages"]
    expected = {
        f"train_coop@{SCENARIO}",
        f"train_omniscient@{SCENARIO}",
        f"train_detector@{SCENARIO}",
        f"learning@{SCENARIO}",
        "report",
        *(f"train_adversary@{SCENARIO}-{t}" for t in TYPES),
        *(f"filtered_rollouts@{SCENARIO}-{t}" for t in TYPES),
        *(f"defences@{SCENARIO}-{d}" for d in DEFENCES),
    }
    assert expected <= set(lock)
    for seed in SEEDS:
        saved = torch.load(
            extended_copy / "data" / SCENARIO / "detector" / f"seed_{seed}" / "detector.pt",
            weights_only=True,
        )
        assert saved["detector"] == "norm"
        played = pd.read_csv(
            extended_copy / f"reports/scenarios/{SCENARIO}/defences/norm_clip/seed_{seed}.csv"
        )
        assert set(played.attack) == {"none", *TYPES, "omniscient"}
        assert (played.defence == "norm_clip").all()


@pytest.mark.parametrize("seed", SEEDS)
def test_every_seed_has_its_own_results(extended_copy, seed):
    data = extended_copy / "data" / SCENARIO
    for path in (
        f"coop/seed_{seed}/policy.pt",
        f"adv/malicious/seed_{seed}/policy.pt",
        f"adv/omniscient/seed_{seed}/policy.pt",
        f"messages/faulty/seed_{seed}.npz",
        f"detector/seed_{seed}/detector.pt",
        f"scores/malicious/seed_{seed}.json",
        f"rollouts/omniscient/seed_{seed}_filtered.npz",
        f"multi/seed_{seed}/4.json",
    ):
        assert (data / path).is_file(), path
    episodes = extended_copy / "reports" / "scenarios" / SCENARIO / "stats" / f"seed_{seed}"
    assert set(pd.read_csv(episodes / "episodes.csv").seed) == {seed}


def test_each_seed_ran_on_the_cluster_in_its_own_run_under_its_stage(extended_copy):
    found = runs(extended_copy)
    stage_runs = {r.info.run_id: r for r in found if "dvc_stage" in r.data.tags}
    assert all(r.data.tags["seeds"] == "0,1" for r in stage_runs.values())
    seed_runs = [r for r in found if "seed" in r.data.tags]
    assert {r.info.status for r in seed_runs} == {"FINISHED"}
    for run in seed_runs:
        stage = stage_runs[run.data.tags["mlflow.parentRunId"]]
        assert run.info.run_name == f"{stage.info.run_name}/seed_{run.data.tags['seed']}"
    trained = [r for r in seed_runs if r.data.tags["stage"].startswith("train_")]
    # cooperative, two adversary types, omniscient, detector, ensemble; per seed
    assert len(trained) == (1 + len(TYPES) + 1 + 1 + 1) * len(SEEDS)
    assert all(r.data.params and r.data.metrics for r in trained)


@pytest.mark.parametrize("kind", KINDS)
def test_tables_pool_both_seeds_marked_not_in_the_thesis(extended_copy, kind):
    tables = extended_copy / "reports" / "tables"
    ours = pd.read_csv(tables / f"table_{SCENARIO}-{kind}.csv").dropna(subset=["mean_ours"])
    assert len(ours) and ours["mean_thesis"].isna().all()
    assert (ours.n_seeds == len(SEEDS)).all()
    assert (ours.low_ours <= ours.mean_ours).all() and (ours.mean_ours <= ours.high_ours).all()
    per_seed = pd.read_csv(tables / "seeds" / f"table_{SCENARIO}-{kind}.csv")
    assert sorted(per_seed.seed.unique()) == SEEDS
    assert "not in the thesis" in (tables / f"table_{SCENARIO}-{kind}.md").read_text()


def test_the_report_has_the_scenarios_rows_verdicts_and_pooled_seeds(extended_copy):
    tables = extended_copy / "reports" / "tables"
    rows = set(pd.read_csv(tables / f"table_{SCENARIO}-statistics.csv").row)
    assert {"Cooperative messages", "Faulty messages", "Omniscient messages"} <= rows
    report = (extended_copy / "reports" / "REPORT.md").read_text()
    assert "Rendezvous" in report and report.count("**H1**") == 1
    assert "- seeds pooled: `0, 1`" in report
    assert "] (2) |" in report
    label = re.escape("P(2 adversaries: team reward with filter > without, paired)")
    assert re.search(label + r" = [^\n]*" + re.escape("(N = 2 seed(s))"), report)
    figures = extended_copy / "reports" / "figures"
    assert (figures / f"figure_{SCENARIO}-curves.png").is_file()
    assert (tables / f"learning_{SCENARIO}.csv").is_file()


def test_a_second_repro_runs_nothing(extended_copy):
    result = repro(extended_copy)
    assert result.returncode == 0, result.stderr
    assert "Running stage" not in result.stdout


def test_an_added_seed_runs_only_its_own_work(extended_copy):
    """Last: it changes the copy's seeds. The stage keeps the finished seeds 0 and 1."""
    params = yaml.safe_load((extended_copy / "params.yaml").read_text())
    params["seeds"] = [*SEEDS, 2]
    (extended_copy / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    policy = extended_copy / "data" / SCENARIO / "coop" / "seed_0" / "policy.pt"
    before = policy.read_bytes(), policy.stat().st_mtime_ns
    result = repro(extended_copy, "--single-item", f"train_coop@{SCENARIO}")
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert "train_coop: seeds [0, 1] are up to date; running [2]" in result.stdout
    assert (policy.read_bytes(), policy.stat().st_mtime_ns) == before
    assert (policy.parent.parent / "seed_2" / "policy.pt").is_file()
