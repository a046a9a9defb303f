"""The training stages' shared body: params -> trained policy, curve and MLflow run."""

from __future__ import annotations

import hashlib
import json
import math
import shutil
from pathlib import Path

import mlflow

from advcomm.devices import resolve_device
from advcomm.models.role_policy import ADVERSARY, Mode
from advcomm.params import Params
from advcomm.scenarios import scenario_class
from advcomm.seed_jobs import source_fingerprint
from advcomm.tracking import stage_run
from advcomm.training.adaptive import AdaptiveTraining
from advcomm.training.experiment import TrainingSetup, train
from advcomm.training.policy_file import (
    check_policy_task,
    load_policy,
    save_policy,
    task_digest,
    task_rules,
)


def adversary_template(scenario: str) -> str:
    """The cooperative role an adversary's sub-network is copied from: the scenario's."""
    return scenario_class(scenario).adversary_template


def training_keys(scenario: str, iterations: str, *extra: str) -> tuple[str, ...]:
    """The params keys a training stage's result depends on (its dvc.yaml params less
    ``seeds``): the seed job's reuse key (:mod:`advcomm.seed_jobs`)."""
    return (
        "device",
        "model",
        "training",
        f"schedule.{iterations}",
        f"scenarios.{scenario}",
        *extra,
    )


def checkpoint_dir(root: Path, setup: dict) -> Path:
    """``root/<hash of everything but the iteration count>``; other folders are removed.

    Raising the iteration count resumes from the last checkpoint; any other change
    (lr, scenario, seed, the code: :func:`source_fingerprint`, ...) starts afresh instead
    of continuing a different run.
    """
    digest = hashlib.sha256(json.dumps(setup, sort_keys=True).encode()).hexdigest()[:12]
    if root.is_dir():
        for stale in root.iterdir():
            if stale.name != digest:
                shutil.rmtree(stale) if stale.is_dir() else stale.unlink()
    return root / digest


def training_stage(
    *,
    stage: str,
    params: Params,
    scenario: str,
    agent_type: str,
    mode: Mode,
    iterations: int,
    out_dir: Path,
    checkpoints: Path,
    tracking_uri: str,
    init_policy: Path | None = None,
    n_adversaries: int = 0,
    message_filter: dict | None = None,
    message_ablation: dict | None = None,
    adaptive: AdaptiveTraining | None = None,
) -> Path:
    """Train one policy; write ``policy.pt`` and ``curve.csv`` to ``out_dir`` and the
    resumable state to ``checkpoints``.

    With ``adaptive`` the adversary trains against a defence as it is deployed (its filter,
    delivery, team weights and ablation: :class:`AdaptiveTraining`); the saved policy
    keeps ``init_policy``'s team, so that every defence deploys its own team beside it, and
    records the defence under ``adaptive_to``."""
    if adaptive is not None:
        message_filter, message_ablation = adaptive.message_filter, adaptive.message_ablation
    section = params.scenarios[scenario]
    num_envs = params.training_envs(scenario, mode)
    training = params.training_of(scenario)
    config = params.scenario_config(scenario, n_adversaries=n_adversaries)
    init_roles = saved_team = None
    if init_policy is not None:
        init_roles, init_meta = load_policy(init_policy)
        check_policy_task(init_policy, init_meta, scenario, config.model_dump())
        saved_team = {role: w for role, w in init_roles.items() if role != ADVERSARY}
    team_policy = None if adaptive is None else adaptive.team_policy
    if team_policy is not None and init_roles is not None:
        team_roles, team_meta = load_policy(team_policy)
        check_policy_task(team_policy, team_meta, scenario, config.model_dump())
        init_roles = {**init_roles, **{r: w for r, w in team_roles.items() if r != ADVERSARY}}
    out_dir.mkdir(parents=True, exist_ok=True)
    logged = {
        "scenario": config.model_dump(),
        "num_envs": num_envs,
        "max_steps": section.max_steps,
        "agent_type": agent_type,
        "seed": params.seed,
        "model": params.model.model_dump(),
        "training": training.model_dump(),
        "agent_params": dict(params.agents.params_of(agent_type)),
        "source_sha256": source_fingerprint(),
    }
    if message_filter is not None:
        logged["message_filter"] = dict(message_filter)
        logged["detector_sha256"] = hashlib.sha256(
            Path(message_filter["detector"]).read_bytes()
        ).hexdigest()
    if message_ablation is not None:
        logged["message_ablation"] = dict(message_ablation)
    if init_policy is not None:  # a retrained cooperative team invalidates the adversary
        logged["init_policy_sha256"] = hashlib.sha256(init_policy.read_bytes()).hexdigest()
    if adaptive is not None:
        logged["adaptive_to"] = adaptive.adaptive_to
        logged["team_delivery"] = adaptive.team_delivery
        if team_policy is not None:
            logged["team_policy_sha256"] = hashlib.sha256(team_policy.read_bytes()).hexdigest()
    setup = TrainingSetup(
        scenario=scenario,
        scenario_kwargs=config.model_dump(),
        num_envs=num_envs,
        max_steps=section.max_steps,
        agent_type=agent_type,
        agent_params=params.agents.params_of(agent_type),
        iterations=iterations,
        mode=mode,
        model=params.model,
        training=training,
        run_dir=checkpoint_dir(checkpoints, logged),
        seed=params.seed,
        device=params.device,
        adversary_template=adversary_template(scenario),
        message_filter=message_filter,
        message_ablation=message_ablation,
        team_delivery=logged.get("team_delivery"),
    )
    logged["iterations"] = iterations
    tags = {
        "scenario": scenario,
        "agent_type": agent_type,
        "mode": mode,
        "device": resolve_device(params.device),  # where it ran: the report lists these
    }
    with stage_run(tracking_uri, stage, logged, tags, run_name=f"{stage}:{scenario}:{agent_type}"):
        model = train(
            setup,
            out_dir / "curve.csv",
            init_roles=init_roles,
            on_row=lambda row: mlflow.log_metrics(
                {k: v for k, v in row.items() if k != "iteration" and not math.isnan(v)},
                step=row["iteration"],
            ),
        )
        policy = out_dir / "policy.pt"
        states = model.role_state_dicts()
        if team_policy is not None:  # the team it met in training is the defence's own
            states.update(saved_team)
        save_policy(
            policy,
            states,
            meta={
                "scenario": scenario,
                "agent_type": agent_type,
                "roles": list(setup.roles),
                "model": params.model.model_dump(),
                "comms_range": config.comms_range,
                "task": task_rules(config.model_dump()),
                "task_digest": task_digest(config.model_dump()),
                "iterations": iterations,
                "message_ablation": message_ablation,
                "adaptive_to": logged.get("adaptive_to"),
            },
        )
        mlflow.log_artifact(str(out_dir / "curve.csv"))
    return policy
