"""Stage learning: did each adversary learn? Gathers a scenario's training curves.

For every adversary type (``agents.types`` and omniscient) and every adaptive attacker
(``defences.adaptive``'s, ``adaptive_<defence>``) it applies the report's test to
the training curve, the mean of the last 10 iterations above the first 10 by more than two
standard errors of the difference, and writes ``seed_<k>/learning.csv`` for each seed;
it copies every curve (the cooperative one included) to ``seed_<k>/curves/<type>.csv``,
so the report reads one folder per scenario and DVC re-runs it whenever a training stage
does. Every curve, the ablation ensemble's team's too, is also written as a DVC plot,
``<plots>/<curve>_seed_<k>.csv`` (``iteration``, ``return``: the training return the
curve is judged by), so ``dvc plots show`` draws a scenario's learning and ``dvc plots
diff`` sets two runs' side by side.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from advcomm.adaptive import learners
from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.report.verdicts import (
    LEARNING_COLUMNS,
    learning,
    learning_table,
    training_curve_path,
)
from advcomm.seed_layout import seed_entry

ENSEMBLE = "ensemble"  # the ablation ensemble's team, fine-tuned from the cooperative one


def read_curve(path: Path) -> pd.DataFrame:
    try:
        return pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise InputError(f"{path}: unreadable ({err.__class__.__name__})") from None


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--data", type=Path, required=True, help="data (the training curves)")
    parser.add_argument("--out", type=Path, required=True, help="folder for the results")
    parser.add_argument("--plots", type=Path, required=True, help="folder for the DVC plots")
    args, params = stage_args(parser)
    trained = ["cooperative", *learners(params)]
    curves = {
        seed: {
            agent_type: read_curve(training_curve_path(args.data, args.scenario, agent_type, seed))
            for agent_type in trained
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
        ensemble = args.data / args.scenario / "ensemble" / f"seed_{seed}" / "curve.csv"
        plotted = {**seed_curves, ENSEMBLE: read_curve(ensemble)}
        args.plots.mkdir(parents=True, exist_ok=True)
        for name, curve in plotted.items():
            plot_frame(curve).to_csv(args.plots / f"{name}_seed_{seed}.csv", index=False)


def plot_frame(curve: pd.DataFrame) -> pd.DataFrame:
    """A curve as its DVC plot: per iteration, the return it is judged by (an adversary's
    training return; a team's, the cooperative one)."""
    column = next(
        (c for c in (*LEARNING_COLUMNS, "cooperative_return") if curve[c].notna().any()), None
    )
    if column is None:
        raise InputError("a training curve without any return column")
    return pd.DataFrame({"iteration": curve["iteration"], "return": curve[column]})


if __name__ == "__main__":
    run(main)
