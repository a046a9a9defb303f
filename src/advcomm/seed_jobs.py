"""A stage's work, once per seed: each seed's paths, its reuse stamp, its MLflow run.

DVC runs one stage at a time per workspace, so seeds can only run side by side inside a
stage: a stage covers every seed of ``seeds`` and its path options carry ``{seed}``. Each
seed's job gets those paths filled in and params holding that one seed. A finished job
leaves ``<out>.done`` holding a key of everything its result depends on (the stage, its
options, the params keys the stage declares, the source of the package and of the stage,
the bytes of every input), so when DVC re-runs the stage (a seed added, an input
changed) only the seeds whose key differs are computed again (docs/decisions.md,
"Seeds").
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path

from advcomm.engine import run_jobs
from advcomm.params import Params
from advcomm.seed_layout import SEED, seed_path
from advcomm.validation import InputFileError

# the path options a job writes; every other path option is one it reads
OUTPUT_OPTIONS = ("out", "out_log", "checkpoints")


@dataclass(frozen=True)
class SeedJob:
    """One seed's share of a stage: its options with ``{seed}`` filled in, its params."""

    stage: str
    seed: int
    args: argparse.Namespace
    params: Params
    # Files the job reads beyond its path options (a stage that reads a folder of other
    # seeds' files names this seed's own, so only they key its result).
    extra_inputs: tuple[Path, ...] = ()

    @property
    def out(self) -> Path:
        return self.args.out

    @property
    def stamp(self) -> Path:
        return self.out.with_name(self.out.name + ".done")

    @property
    def inputs(self) -> list[Path]:
        options = [
            value
            for name, value in vars(self.args).items()
            if isinstance(value, Path) and name != "params" and name not in OUTPUT_OPTIONS
        ]
        return [*options, *self.extra_inputs]


def source_fingerprint() -> str:
    """A hash of every source file of the ``advcomm`` package: a result is reused, and a
    checkpoint resumed, only by the code that wrote it."""
    import advcomm

    package = Path(advcomm.__file__).parent
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def seed_jobs(stage: str, args: argparse.Namespace, params: Params) -> list[SeedJob]:
    """One job per seed of ``params``; ``--out`` must name a path per seed."""
    if SEED not in str(args.out):
        raise InputFileError(f"--out {args.out}: holds no {SEED}, so seeds would overwrite it")
    jobs = []
    for seed in params.seeds:
        options = {
            name: seed_path(value, seed) if isinstance(value, Path) and name != "params" else value
            for name, value in vars(args).items()
        }
        jobs.append(SeedJob(stage, seed, argparse.Namespace(**options), params.for_seed(seed)))
    return jobs


def _hash_path(digest, path: Path) -> None:
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    for file in files:
        digest.update(file.as_posix().encode())
        digest.update(file.read_bytes())


def _script_digest() -> str:
    """The running stage script's hash (empty where Python runs no script file)."""
    script = getattr(sys.modules.get("__main__"), "__file__", None)
    return hashlib.sha256(Path(script).read_bytes()).hexdigest() if script else ""


def job_key(job: SeedJob, params_keys: Iterable[str], fingerprint: str) -> str:
    """Everything the job's result depends on, hashed."""
    described = {
        "stage": job.stage,
        "seed": job.seed,
        "script": _script_digest(),
        "source": fingerprint,
        "options": {k: str(v) for k, v in sorted(vars(job.args).items()) if k != "params"},
        "params": job.params.sections(params_keys),
    }
    digest = hashlib.sha256(json.dumps(described, sort_keys=True).encode())
    for path in job.inputs:
        _hash_path(digest, path)
    return digest.hexdigest()


def finished(job: SeedJob, key: str) -> bool:
    try:
        return job.out.exists() and json.loads(job.stamp.read_text())["key"] == key
    except (OSError, ValueError, KeyError):
        return False


def check_inputs(job: SeedJob) -> None:
    """Every input the job reads exists, before any job starts."""
    for path in job.inputs:
        if not path.exists():
            raise InputFileError(f"seed {job.seed}: input not found: {path}")


def _seed_run(job: SeedJob, parent_run_id: str | None, work: Callable[[SeedJob], None]) -> None:
    """The job inside its own MLflow run, a child of the stage's, tagged with its seed."""
    import mlflow

    from advcomm.tracking import tracking_uri, use_store

    use_store(tracking_uri())
    name = f"{os.environ.get('DVC_STAGE') or job.stage}/seed_{job.seed}"
    tags = {"seed": str(job.seed), "stage": job.stage}
    with mlflow.start_run(run_name=name, nested=True, parent_run_id=parent_run_id, tags=tags):
        work(job)


def run_per_seed(
    stage: str,
    args: argparse.Namespace,
    params: Params,
    work: Callable[[SeedJob], None],
    *,
    params_keys: Sequence[str],
    check: Callable[[SeedJob], None] | None = None,
    inputs: Callable[[SeedJob], Sequence[Path]] | None = None,
) -> list[SeedJob]:
    """Run ``work`` for every seed whose result is missing or stale, side by side on the
    engine (:func:`advcomm.engine.run_jobs`); each seed's inputs (its path options and
    what ``inputs`` names) are checked first, all of them before any compute. Returns
    every seed's job."""
    import mlflow

    jobs = seed_jobs(stage, args, params)
    if inputs is not None:
        jobs = [replace(job, extra_inputs=tuple(inputs(job))) for job in jobs]
    for job in jobs:
        check_inputs(job)
        if check is not None:
            check(job)
    fingerprint = source_fingerprint()
    keys = [job_key(job, params_keys, fingerprint) for job in jobs]
    pending = [(job, key) for job, key in zip(jobs, keys, strict=True) if not finished(job, key)]
    done = sorted(set(params.seeds) - {job.seed for job, _ in pending})
    if done:
        print(f"{stage}: seeds {done} are up to date; running {[j.seed for j, _ in pending]}")
    for job, _ in pending:
        job.stamp.unlink(missing_ok=True)
    parent = mlflow.active_run()
    parent_id = parent.info.run_id if parent is not None else None
    if parent is None:  # create the store here, before the jobs open it side by side
        from advcomm.tracking import tracking_uri, use_store

        use_store(tracking_uri())

    def stamp(index: int) -> None:
        job, key = pending[index]
        job.stamp.parent.mkdir(parents=True, exist_ok=True)
        job.stamp.write_text(json.dumps({"seed": job.seed, "key": key}) + "\n")

    run_jobs(
        [partial(_seed_run, job, parent_id, work) for job, _ in pending],
        [f"{stage} seed {job.seed}" for job, _ in pending],
        params.parallel,
        on_done=stamp,
    )
    return jobs
