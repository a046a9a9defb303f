"""Two seeds of the smoke DAG fanned out on a real two-node Ray cluster on this machine.

The copy runs one scenario (VIP) with two agent types (faulty, for H1, and malicious, for
the omniscient and multi-adversary stages) and two defences at the smoke profile's sizes:
every stage family runs, for both seeds, each seed's work as a Ray task on either node,
in minutes; the whole DAG with one seed is tests/e2e/test_smoke_pipeline.py.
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
import yaml

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.e2e
SEEDS = [0, 1]
TYPES = ["faulty", "malicious"]
DEFENCES = ["none", "oracle"]  # the defences stage family; all six: test_smoke_pipeline.py
NODE_IP = "127.0.0.2"  # loopback that Ray does not map to the network address
RAY = str(Path(sys.executable).parent / "ray")
# Ray 2.60's nodes and drivers authenticate with a token (README, "Seeds"). `ray start
# --head` refuses to start without one, so the cluster gets its own in the environment:
# the test neither needs nor touches ~/.ray/auth_token, whatever ran before it.
ENV = {
    **os.environ,
    "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}",
    "RAY_AUTH_MODE": "token",
    "RAY_AUTH_TOKEN": secrets.token_hex(32),
}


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
        ["dvc", "repro", *args], cwd=copy, capture_output=True, text=True, env=env, timeout=2400
    )


@pytest.fixture(scope="module")
def cluster_copy(scratch_copy, tmp_path_factory, ray_cluster) -> Path:
    dest = scratch_copy(tmp_path_factory.mktemp("cluster"), ENV)
    params = yaml.safe_load((dest / "params.yaml").read_text())
    params["scenarios"] = {"vip": params["scenarios"]["vip"]}
    params["agents"]["types"] = TYPES
    params["defences"]["run"] = DEFENCES
    params |= {"seeds": SEEDS, "parallel": {"workers": 2, "address": ray_cluster}}
    (dest / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    result = repro(dest)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return dest


def runs(copy: Path) -> list:
    mlflow.set_tracking_uri(f"sqlite:///{copy / 'mlflow.db'}")
    return mlflow.search_runs(experiment_names=["advcomm"], output_format="list")


@pytest.mark.parametrize("seed", SEEDS)
def test_every_seed_has_its_own_results(cluster_copy, seed):
    data = cluster_copy / "data" / "vip"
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
    episodes = cluster_copy / "reports" / "scenarios" / "vip" / "stats" / f"seed_{seed}"
    assert set(pd.read_csv(episodes / "episodes.csv").seed) == {seed}


def test_each_seed_ran_on_the_cluster_in_its_own_run_under_its_stage(cluster_copy):
    found = runs(cluster_copy)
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


def test_tables_pool_both_seeds_with_intervals(cluster_copy):
    tables = cluster_copy / "reports" / "tables"
    for table in ("6.8", "6.10", "6.11", "6.12", "6.13"):
        side = pd.read_csv(tables / f"table_{table}.csv").dropna(subset=["mean_ours"])
        assert len(side) and (side.n_seeds == len(SEEDS)).all(), table
        assert (side.low_ours <= side.mean_ours).all() and (side.mean_ours <= side.high_ours).all()
        per_seed = pd.read_csv(tables / "seeds" / f"table_{table}.csv")
        assert sorted(per_seed.seed.unique()) == SEEDS
    report = (cluster_copy / "reports" / "REPORT.md").read_text()
    assert "- seeds pooled: `0, 1`" in report
    assert "] (2) |" in report
    label = re.escape("P(2 adversaries: team reward with filter > without, paired)")
    improvement = label + r" = [^\n]*" + re.escape("(N = 2 seed(s))")
    assert re.search(improvement, report)


def test_a_second_repro_runs_nothing(cluster_copy):
    result = repro(cluster_copy)
    assert result.returncode == 0, result.stderr
    assert "Running stage" not in result.stdout


def test_an_added_seed_runs_only_its_own_work(cluster_copy):
    """Last: it changes the copy's seeds. The stage keeps the finished seeds 0 and 1."""
    params = yaml.safe_load((cluster_copy / "params.yaml").read_text())
    params["seeds"] = [*SEEDS, 2]
    (cluster_copy / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    policy = cluster_copy / "data" / "vip" / "coop" / "seed_0" / "policy.pt"
    before = policy.read_bytes(), policy.stat().st_mtime_ns
    result = repro(cluster_copy, "--single-item", "train_coop@vip")
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert "train_coop: seeds [0, 1] are up to date; running [2]" in result.stdout
    assert (policy.read_bytes(), policy.stat().st_mtime_ns) == before
    assert (policy.parent.parent / "seed_2" / "policy.pt").is_file()
