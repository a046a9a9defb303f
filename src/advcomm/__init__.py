"""advcomm: adversarial communication in MARL, detected on temporal communication graphs."""

import os

# One intra-op thread unless the user says otherwise: our tensors are tiny (a few agents
# per env), and OpenMP hand-offs between threads cost more than they save. On this
# project's 2-core CPU one thread ran a Discovery training iteration 7.5x faster (3.4 s
# against 25 s, the same returns). Set before torch or numpy is imported where possible;
# ``advcomm.cli.run`` applies it to a torch imported earlier.
os.environ.setdefault("OMP_NUM_THREADS", "1")
# No pooled MLflow database connections: a stage's jobs are forked children of its process
# (``advcomm.engine``), and a SQLite connection must not be carried across a fork; each
# store call opens its own instead.
os.environ.setdefault("MLFLOW_SQLALCHEMYSTORE_POOLCLASS", "NullPool")
# Nor MLflow's telemetry thread (it would be carried across that fork, and a research run
# on a machine without network has nothing to report to).
os.environ.setdefault("MLFLOW_DISABLE_TELEMETRY", "true")

__version__ = "0.1.0"
