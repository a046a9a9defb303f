"""Show one thesis table or figure: this checkout's, rebuilt with `dvc repro <stage>`, or,
where this checkout has made none, the committed CPU run's at once.

A fresh checkout has no results, and rebuilding them on the thesis profile (params.yaml)
trains for days on a CPU, so there it prints the committed run's table (or its figure's
path), labelled with that run's commit and profile, and the commands that rebuild it
here; ``--build`` (`make table-6.N BUILD=1`) rebuilds anyway. A table counts as made here
once the report wrote ``reports/tables/table_6.N.md`` or its stage wrote the folder it is
read from (``reports/scenarios/<s>/<folder>/``); a figure once ``reports/figures/`` holds it.

Usage: python tools/show_table.py [--build] 6.4 | python tools/show_table.py [--build] --figure 6.1
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from functools import partial
from pathlib import Path
from typing import NoReturn

from committed_run import ROOT, committed_run, shown
from readme_results import ResultsError

from advcomm.report.thesis_numbering import THESIS_FIGURES, THESIS_TABLES


def training_stage(scenario: str, agent_type: str) -> str:
    if agent_type == "cooperative":
        return f"train_coop@{scenario}"
    return f"train_adversary@{scenario}-{agent_type}"


def needed_stages(name: str, figure: bool) -> list[str]:
    """The DVC stages a table or figure is made from."""
    if figure:
        curves = THESIS_FIGURES[name]
        return [training_stage(curves.scenario, t) for t in curves.curves]
    return [THESIS_TABLES[name].stage]


def result_file(name: str, figure: bool) -> Path:
    """Where a run's report puts it, relative to ``reports/`` (docs/results/cpu/ alike)."""
    return Path("figures", f"figure_{name}.png") if figure else Path("tables", f"table_{name}.md")


def made_here(name: str, figure: bool) -> bool:
    """Whether this checkout has built the table or figure (see the module docstring)."""
    if (ROOT / "reports" / result_file(name, figure)).exists():
        return True
    if figure:
        return False
    table = THESIS_TABLES[name]
    return (ROOT / "reports" / "scenarios" / table.scenario / table.source.folder).is_dir()


def fail(message: str) -> NoReturn:
    """The tools' contract for bad input: one line on stderr, exit code 2."""
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def show_committed(name: str, figure: bool) -> None:
    """The committed run's table (or figure's path) and how to rebuild it here."""
    kind = "figure" if figure else "table"
    try:
        run = committed_run()
    except ResultsError as err:
        fail(f"no committed run to show: {err}")
    committed = run.folder / result_file(name, figure)
    if not committed.is_file():
        fail(f"{shown(committed)} is missing; `make {kind}-{name} BUILD=1` builds it here")
    print(
        f"{kind.capitalize()} {name} of {run.label()}: this checkout has no "
        f"reports/{result_file(name, figure)} yet."
    )
    print(
        shown(committed) if figure else f"{shown(committed)}:\n\n{committed.read_text().rstrip()}\n"
    )
    stages = " ".join(needed_stages(name, figure))
    print(
        f"Rebuild it here on the thesis profile (params.yaml, training included; "
        f"`make reproduce` prints its projected time): make {kind}-{name} BUILD=1 "
        f"(dvc repro {stages}).\nOr on the CPU profile: {run.faster_target()}."
    )


def repro(stages: list[str]) -> None:
    result = subprocess.run(["dvc", "repro", *stages], cwd=ROOT)
    if result.returncode:
        sys.exit(result.returncode)


def build(name: str, figure: bool) -> None:
    """`dvc repro` what is stale, then the table (or figure) from it. The imports wait
    until DVC is done: the committed run's table shows without them (MLflow, matplotlib)."""
    repro(needed_stages(name, figure))
    from advcomm.cli import load_params
    from advcomm.report.figures import plot_figure
    from advcomm.report.over_seeds import Bootstrap
    from advcomm.report.tables import (
        load_ours,
        load_reference,
        per_seed,
        side_by_side,
        to_markdown,
    )
    from advcomm.report.verdicts import training_curve_path
    from advcomm.scenarios import scenario_class

    known = THESIS_FIGURES if figure else THESIS_TABLES
    title = scenario_class(known[name].scenario).display_title()
    seeds = load_params(ROOT / "params.yaml").seeds
    if figure:
        out = ROOT / "reports" / result_file(name, figure)
        curves = partial(training_curve_path, ROOT / "data")
        plot_figure(name, THESIS_FIGURES[name], title, curves, seeds, out, Bootstrap(seed=seeds[0]))
        print(out)
        return
    table = THESIS_TABLES[name]
    reference = load_reference(ROOT / "reference" / "thesis_tables.csv")
    cells = per_seed(ROOT / "reports" / "scenarios", name, table, seeds)
    ours = load_ours(cells, Bootstrap(seed=seeds[0]))
    heading = f"{title}: {table.source.title}"
    print(to_markdown(side_by_side(ours, reference, name), name, heading))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("id", help="e.g. 6.4")
    parser.add_argument("--figure", action="store_true")
    parser.add_argument(
        "--build", action="store_true", help="rebuild here even where nothing is built yet"
    )
    args = parser.parse_args()
    known = THESIS_FIGURES if args.figure else THESIS_TABLES
    if args.id not in known:
        kind = "figure" if args.figure else "table"
        fail(f"unknown {kind} {args.id!r}; known: {', '.join(known)}")
    if args.build or made_here(args.id, args.figure):
        build(args.id, args.figure)
    else:
        show_committed(args.id, args.figure)


if __name__ == "__main__":
    main()
