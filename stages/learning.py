"""Stage learning: did each adversary learn? Gathers a scenario's training curves.

For every adversary type (``agents.types`` and omniscient) it applies the report's test to
the training curve, the mean of the last 10 iterations above the first 10 by more than two
standard errors of the difference, and writes ``seed_<k>/learning.csv`` for each seed;
it copies every curve (the cooperative one included) to ``seed_<k>/curves/<type>.csv``,
so the report reads one folder per scenario and DVC re-runs it whenever a training stage
does.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from advcomm.cli import InputError, logged_types, run, stage_args, stage_parser
from advcomm.report.verdicts import learning, learning_table, training_curve_path
from advcomm.seed_layout import seed_entry


def read_curve(path: Path) -> pd.DataFrame:
    try:
        return pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise InputError(f"{path}: unreadable ({err.__class__.__name__})") from None


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--data", type=Path, required=True, help="data (the training curves)")
    parser.add_argument("--out", type=Path, required=True, help="folder for the results")
    args, params = stage_args(parser)
    curves = {
        seed: {
            agent_type: read_curve(training_curve_path(args.data, args.scenario, agent_type, seed))
            for agent_type in logged_types(params)
        }
        for seed in params.seeds
    }
    for seed, seed_curves in curves.items():
        folder = seed_entry(args.out, seed)
        (folder / "curves").mkdir(parents=True, exist_ok=True)
        tests = [learning(t, curve, seed) for t, curve in seed_curves.items() if t != "cooperative"]
        for agent_type, curve in seed_curves.items():
            curve.to_csv(folder / "curves" / f"{agent_type}.csv", index=False)
        learning_table(tests).to_csv(folder / "learning.csv", index=False)


if __name__ == "__main__":
    run(main)
