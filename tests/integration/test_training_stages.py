"""Training stages end to end on tiny sizes: outputs, frozen team, resume, bad input."""

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import mlflow
import numpy as np
import pytest
import torch
import yaml

from advcomm.profiles import merge

ROOT = Path(__file__).resolve().parents[2]
TINY = yaml.safe_load((ROOT / "profiles" / "smoke.yaml").read_text())


def write_params(tmp_path: Path, own: dict | None = None, **schedule) -> Path:
    """Tiny params with ``schedule`` counts; ``own``: scenario -> its own counts."""
    raw = merge(yaml.safe_load((ROOT / "params.yaml").read_text()), TINY)
    raw["schedule"].update(schedule)
    for scenario, counts in (own or {}).items():
        raw["scenarios"][scenario]["schedule"] = counts
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def stage(tmp_path: Path, name: str, *args: str, wait: bool = True):
    cmd = [
        sys.executable,
        str(ROOT / "stages" / f"{name}.py"),
        "--params",
        str(tmp_path / "params.yaml"),
        *args,
    ]
    env = {**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{tmp_path / 'mlflow.db'}"}
    if not wait:
        return subprocess.Popen(
            cmd, cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
        )
    return subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)


def outs(tmp: Path, name: str) -> list[str]:
    """A training stage's per-seed output and checkpoint options under ``tmp/name``."""
    return [
        "--out",
        str(tmp / name / "seed_{seed}"),
        "--checkpoints",
        str(tmp / "checkpoints" / name / "seed_{seed}"),
    ]


def curve(path: Path) -> list[dict]:
    with path.open() as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("train")
    # VIP's own adversary count (2) replaces the schedule's (5)
    write_params(
        tmp, {"vip": {"adversary_iterations": 2}}, cooperative_iterations=2, adversary_iterations=5
    )
    coop = stage(tmp, "train_coop", "--scenario", "vip", *outs(tmp, "coop"))
    assert coop.returncode == 0, coop.stderr[-3000:]
    adv = stage(
        tmp,
        "train_adversary",
        "--scenario",
        "vip",
        "--agent-type",
        "malicious",
        "--coop-policy",
        str(tmp / "coop" / "seed_{seed}" / "policy.pt"),
        *outs(tmp, "adv"),
    )
    assert adv.returncode == 0, adv.stderr[-3000:]
    return tmp


def test_curves_have_one_row_per_iteration(trained):
    rows = curve(trained / "adv" / "seed_0" / "curve.csv")
    assert [int(r["iteration"]) for r in rows] == [1, 2]
    assert all(r["adversary_task_return"] != "nan" for r in rows)


def test_cooperative_weights_are_bit_identical_after_adversary_training(trained):
    coop = torch.load(trained / "coop" / "seed_0" / "policy.pt")["roles"]
    adv = torch.load(trained / "adv" / "seed_0" / "policy.pt")["roles"]
    assert set(adv) == {"vip", "regular", "adversary"}
    for role in ("vip", "regular"):
        for name, tensor in coop[role].items():
            assert torch.equal(tensor, adv[role][name]), (role, name)
    # the adversary started as a copy of the regular agents and was trained
    assert any(not torch.equal(coop["regular"][k], adv["adversary"][k]) for k in coop["regular"])


def test_adversary_trains_on_the_rewritten_reward(trained):
    for row in curve(trained / "adv" / "seed_0" / "curve.csv"):
        # malicious: own task return minus the sum of the cooperative agents' returns
        n_coop = 4  # VIP + 3 regular agents
        expected = float(row["adversary_task_return"]) - n_coop * float(row["cooperative_return"])
        assert float(row["adversary_train_return"]) == pytest.approx(expected, abs=1e-3)


def test_one_mlflow_run_per_stage_with_tags_and_metrics(trained):
    mlflow.set_tracking_uri(f"sqlite:///{trained / 'mlflow.db'}")
    runs = mlflow.search_runs(experiment_names=["advcomm"], output_format="list")
    assert sorted(r.data.tags["stage"] for r in runs) == ["train_adversary", "train_coop"]
    for run in runs:
        assert run.data.tags["scenario"] == "vip"
        assert run.data.tags["seed"] == "0"
        assert run.info.run_name == f"{run.data.tags['stage']}/seed_0"
        assert "git_commit" in run.data.tags
        history = mlflow.MlflowClient().get_metric_history(run.info.run_id, "cooperative_return")
        assert [m.step for m in history] == [1, 2]


def test_seeds_trained_side_by_side_each_log_their_own_run(tmp_path):
    path = write_params(tmp_path, cooperative_iterations=2)
    raw = yaml.safe_load(path.read_text()) | {"seeds": [0, 1], "parallel": {"workers": 2}}
    path.write_text(yaml.safe_dump(raw))

    result = stage(tmp_path, "train_coop", "--scenario", "discovery", *outs(tmp_path, "coop"))

    assert result.returncode == 0, result.stderr[-3000:]
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path / 'mlflow.db'}")
    runs = mlflow.search_runs(experiment_names=["advcomm"], output_format="list")
    assert sorted(run.data.tags["seed"] for run in runs) == ["0", "1"]
    for run in runs:
        assert run.info.status == "FINISHED"
        history = mlflow.MlflowClient().get_metric_history(run.info.run_id, "cooperative_return")
        assert [m.step for m in history] == [1, 2]
    for seed in (0, 1):
        assert len(curve(tmp_path / "coop" / f"seed_{seed}" / "curve.csv")) == 2


def test_killed_training_resumes_from_its_last_checkpoint(tmp_path):
    write_params(tmp_path, cooperative_iterations=400)
    out = tmp_path / "coop" / "seed_0"
    proc = stage(
        tmp_path, "train_coop", "--scenario", "discovery", *outs(tmp_path, "coop"), wait=False
    )
    deadline = time.monotonic() + 300
    while not list((tmp_path / "checkpoints").glob("**/checkpoint_*.pt")):
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() < deadline
        time.sleep(0.2)
    time.sleep(1.0)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done_before = len(curve(out / "curve.csv"))
    assert 0 < done_before < 400
    write_params(tmp_path, cooperative_iterations=done_before + 3)
    result = stage(tmp_path, "train_coop", "--scenario", "discovery", *outs(tmp_path, "coop"))
    assert result.returncode == 0, result.stderr[-3000:]
    iterations = [int(r["iteration"]) for r in curve(out / "curve.csv")]
    assert iterations == list(range(1, done_before + 4))
    assert (out / "policy.pt").is_file()


def corrupt_policy(tmp_path: Path) -> Path:
    path = tmp_path / "corrupt.pt"
    path.write_bytes(b"not a checkpoint")
    return path


@pytest.mark.parametrize(
    ("agent_type", "policy", "message"),
    [
        ("sneaky", lambda tmp: tmp / "missing.pt", "unknown agent type 'sneaky'"),
        ("malicious", lambda tmp: tmp / "missing.pt", "seed 0: input not found"),
        ("malicious", corrupt_policy, "not a readable policy file"),
    ],
)
def test_bad_adversary_input_exits_2_before_compute(tmp_path, agent_type, policy, message):
    write_params(tmp_path)
    result = stage(
        tmp_path,
        "train_adversary",
        "--scenario",
        "discovery",
        "--agent-type",
        agent_type,
        "--coop-policy",
        str(policy(tmp_path)),
        *outs(tmp_path, "adv"),
    )
    assert result.returncode == 2
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "adv").exists()


def test_collected_log_is_byte_identical_for_the_same_seed(trained):
    from advcomm.messages import read_log

    logs = []
    for name in ("a", "b"):
        out = trained / "messages" / name / "seed_{seed}.npz"
        result = stage(
            trained,
            "collect_messages",
            "--scenario",
            "vip",
            "--agent-type",
            "malicious",
            "--policy",
            str(trained / "adv" / "seed_{seed}" / "policy.pt"),
            "--out",
            str(out),
        )
        assert result.returncode == 0, result.stderr[-3000:]
        logs.append(Path(str(out).replace("{seed}", "0")))
    assert logs[0].read_bytes() == logs[1].read_bytes()
    log = read_log(logs[0])
    assert log.roles == ("vip", "regular", "regular", "regular", "malicious")
    assert log.n_episodes == 3 and log.message_dim == 4
    assert not log.filtered.any()
    # the log's rewards are the rewritten ones for the adversary only
    cooperative = log.task_rewards[..., :4].sum(-1)
    np.testing.assert_allclose(
        log.train_rewards[..., 4], log.task_rewards[..., 4] - cooperative, atol=1e-4
    )


def collect_team(trained: Path, where: Path, scenario: str):
    """collect_messages with ``where``'s params on the team ``trained`` holds."""
    return stage(
        where,
        "collect_messages",
        "--scenario",
        scenario,
        "--agent-type",
        "cooperative",
        "--policy",
        str(trained / "coop" / "seed_{seed}" / "policy.pt"),
        "--out",
        str(where / "x" / "seed_{seed}.npz"),
    )


def test_collect_refuses_a_policy_of_another_scenario(trained):
    result = collect_team(trained, trained, "discovery")
    assert result.returncode == 2
    assert "was trained on vip" in result.stderr


def test_collect_refuses_a_policy_trained_on_another_comms_range(trained, tmp_path):
    """Table B.2's reading changes VIP's comms_range: the team trained on the owner's
    range is refused before any episode, with the key and both values named."""
    raw = yaml.safe_load((trained / "params.yaml").read_text())
    raw["scenarios"]["vip"]["reading"] = "table_b2"
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(raw))
    result = collect_team(trained, tmp_path, "vip")
    assert result.returncode == 2
    line = result.stderr.strip().splitlines()[-1]
    assert "trained on other vip rules (comms_range=1.5, params 0.65)" in line
    assert not (tmp_path / "x").exists()


def test_message_attack_scales_only_the_attackers_messages(trained):
    from advcomm.cli import load_params
    from advcomm.rollouts.message_attack import ATTACKER, AttackOutcome, attack_log

    params = load_params(trained / "params.yaml")
    policy = trained / "coop" / "seed_0" / "policy.pt"
    logs = {gain: attack_log(params, "vip", policy, gain) for gain in (1.0, 0.0, -10.0)}
    copy = logs[1.0]
    assert copy.roles == ("vip", "regular", "regular", "regular", ATTACKER)
    # step 0 is the same seeded scene under every gain: only the attacker's message differs
    first = {gain: log.messages[:, 0] for gain, log in logs.items()}
    np.testing.assert_allclose(first[-10.0][:, -1], -10 * first[1.0][:, -1], rtol=1e-5, atol=1e-6)
    np.testing.assert_array_equal(first[-10.0][:, :-1], first[1.0][:, :-1])
    assert first[1.0][:, -1].any()
    assert not logs[0.0].messages[..., -1, :].any()  # silenced at every step
    outcome = AttackOutcome.of(0.0, logs[0.0])
    returns = logs[0.0].task_rewards.sum(axis=1)
    assert outcome.team_return == pytest.approx(returns[:, :-1].mean())
    assert outcome.attacker_return == pytest.approx(returns[:, -1].mean())


def test_message_attack_tool_prints_a_row_per_gain_and_refuses_bad_input(trained):
    tool = [sys.executable, str(ROOT / "tools" / "message_attack.py")]
    common = ["--params", str(trained / "params.yaml")]
    policy = str(trained / "coop" / "seed_0" / "policy.pt")
    ok = subprocess.run(
        [*tool, *common, "--scenario", "vip", "--policy", policy, "--gains", "1", "-10"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert ok.returncode == 0, ok.stderr[-3000:]
    rows = [line for line in ok.stdout.splitlines() if line.startswith("| 1 ") or "| -10 " in line]
    assert len(rows) == 2
    wrong = subprocess.run(
        [*tool, *common, "--scenario", "discovery", "--policy", policy],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert wrong.returncode == 2 and "was trained on vip" in wrong.stderr
