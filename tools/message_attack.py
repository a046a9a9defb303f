"""Play a trained team beside one adversary whose messages are the team's, scaled.

Prints one Markdown row per gain: the team's task return per agent and episode (mean and
standard error over ``collect.episodes`` seeded episodes) and the attacker's own. Gain 1
is a cooperative copy, 0 a silent one, −10 negated and amplified messages
(:mod:`advcomm.rollouts.message_attack`). docs/decisions.md quotes this table; run
``.venv/bin/python tools/message_attack.py --scenario discovery --policy
data/discovery/coop/seed_0/policy.pt``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from advcomm.cli import InputError, load_params, require_scenario, run
from advcomm.rollouts.message_attack import AttackOutcome, attack_log
from advcomm.training.policy_file import check_policy_scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", required=True)
    parser.add_argument("--policy", type=Path, required=True, help="a cooperative policy.pt")
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--seed", type=int, help="default: the first of params' seeds")
    parser.add_argument("--gains", type=float, nargs="+", default=[1.0, 0.0, -10.0])
    args = parser.parse_args()
    params = load_params(args.params)
    require_scenario(params, args.scenario, args.params)
    seed = params.seeds[0] if args.seed is None else args.seed
    if seed not in params.seeds:
        raise InputError(f"--seed {seed} is not among {args.params}'s seeds {params.seeds}")
    check_policy_scenario(args.policy, params, args.scenario)
    params = params.for_seed(seed)
    print("| gain | team return per agent | SE | attacker's return |")
    print("|---|---|---|---|")
    for gain in args.gains:
        outcome = AttackOutcome.of(gain, attack_log(params, args.scenario, args.policy, gain))
        print(
            f"| {gain:g} | {outcome.team_return:.2f} | {outcome.team_return_se:.2f} "
            f"| {outcome.attacker_return:.2f} |",
            flush=True,
        )


if __name__ == "__main__":
    run(main)
