"""advcomm: adversarial communication in MARL, detected on temporal communication graphs."""

import os

# One intra-op thread unless the user says otherwise: our tensors are tiny (a few agents
# per env), and OpenMP hand-offs between threads cost more than they save. On this
# project's 2-core CPU one thread ran a Discovery training iteration 7.5x faster (3.4 s
# against 25 s, the same returns). Set before torch or numpy is imported where possible;
# ``advcomm.cli.run`` applies it to a torch imported earlier.
os.environ.setdefault("OMP_NUM_THREADS", "1")

__version__ = "0.1.0"
