"""Rebuild what one thesis table or figure needs (`dvc repro <stage>`) and show it.

Usage: python tools/show_table.py 6.4 | python tools/show_table.py --figure 6.1
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from functools import partial
from pathlib import Path

from advcomm.cli import load_params
from advcomm.report.figures import plot_figure
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.tables import load_ours, load_reference, per_seed, side_by_side, to_markdown
from advcomm.report.thesis_numbering import THESIS_FIGURES, THESIS_TABLES
from advcomm.report.verdicts import training_curve_path
from advcomm.scenarios import scenario_class

ROOT = Path(__file__).resolve().parents[1]


def training_stage(scenario: str, agent_type: str) -> str:
    if agent_type == "cooperative":
        return f"train_coop@{scenario}"
    return f"train_adversary@{scenario}-{agent_type}"


def repro(stages: list[str]) -> None:
    result = subprocess.run(["dvc", "repro", *stages], cwd=ROOT)
    if result.returncode:
        sys.exit(result.returncode)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("id", help="e.g. 6.4")
    parser.add_argument("--figure", action="store_true")
    args = parser.parse_args()
    known = THESIS_FIGURES if args.figure else THESIS_TABLES
    if args.id not in known:
        kind = "figure" if args.figure else "table"
        print(f"error: unknown {kind} {args.id!r}; known: {', '.join(known)}", file=sys.stderr)
        sys.exit(2)
    title = scenario_class(known[args.id].scenario).display_title()
    seeds = load_params(ROOT / "params.yaml").seeds
    if args.figure:
        figure = THESIS_FIGURES[args.id]
        repro([training_stage(figure.scenario, t) for t in figure.curves])
        out = ROOT / "reports" / "figures" / f"figure_{args.id}.png"
        curves = partial(training_curve_path, ROOT / "data")
        plot_figure(args.id, figure, title, curves, seeds, out, Bootstrap(seed=seeds[0]))
        print(out)
        return
    table = THESIS_TABLES[args.id]
    repro([table.stage])
    reference = load_reference(ROOT / "reference" / "thesis_tables.csv")
    cells = per_seed(ROOT / "reports" / "scenarios", args.id, table, seeds)
    ours = load_ours(cells, Bootstrap(seed=seeds[0]))
    heading = f"{title}: {table.source.title}"
    print(to_markdown(side_by_side(ours, reference, args.id), args.id, heading))


if __name__ == "__main__":
    main()
