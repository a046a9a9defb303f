"""Rebuild what one thesis table or figure needs (`dvc repro <stage>`) and show it.

Usage: python tools/show_table.py 6.4 | python tools/show_table.py --figure 6.1
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from advcomm.report.figures import FIGURES, plot_figure
from advcomm.report.tables import SOURCES, load_ours, load_reference, side_by_side, to_markdown

ROOT = Path(__file__).resolve().parents[1]
FIGURE_STAGES = {
    "6.1": ["train_coop@discovery"],
    "6.2": ["train_adversary@discovery-faulty"],
    "6.3": [
        f"train_adversary@discovery-{t}" for t in ("self_interested", "disruptive", "malicious")
    ],
    "6.4": ["train_coop@vip"],
    "6.5": ["train_adversary@vip-faulty"],
}


def repro(stages: list[str]) -> None:
    result = subprocess.run(["dvc", "repro", *stages], cwd=ROOT)
    if result.returncode:
        sys.exit(result.returncode)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("id", help="e.g. 6.4")
    parser.add_argument("--figure", action="store_true")
    args = parser.parse_args()
    known = FIGURES if args.figure else SOURCES
    if args.id not in known:
        kind = "figure" if args.figure else "table"
        print(f"error: unknown {kind} {args.id!r}; known: {', '.join(known)}", file=sys.stderr)
        sys.exit(2)
    if args.figure:
        repro(FIGURE_STAGES[args.id])
        out = ROOT / "reports" / "figures" / f"figure_{args.id}.png"
        plot_figure(args.id, ROOT / "data", out)
        print(out)
        return
    repro([SOURCES[args.id][2]])
    reference = load_reference(ROOT / "reference" / "thesis_tables.csv")
    ours = load_ours(ROOT / "reports" / "tables", args.id)
    print(to_markdown(side_by_side(ours, reference, args.id), args.id, SOURCES[args.id][0]))


if __name__ == "__main__":
    main()
