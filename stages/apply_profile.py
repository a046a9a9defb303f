"""Write params.yaml merged with a profile's overrides (used on throw-away copies)."""

from __future__ import annotations

import argparse
from pathlib import Path

import yaml

from advcomm.cli import InputError, load_params, run
from advcomm.profiles import applied


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("profile", type=Path, help="override file, e.g. profiles/smoke.yaml")
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    args = parser.parse_args()
    if not args.profile.is_file():
        raise InputError(f"profile not found: {args.profile}")
    load_params(args.params)  # the base must be valid before it is changed
    try:
        merged = applied(args.params, args.profile)
    except ValueError as err:
        raise InputError(f"{args.profile}: {err}") from None
    args.params.write_text(
        f"# {args.profile} applied onto this file\n" + yaml.safe_dump(merged, sort_keys=False)
    )
    load_params(args.params)


if __name__ == "__main__":
    run(main)
