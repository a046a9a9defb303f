"""Defence ``ablation_ensemble`` (Sun et al., "Certifiably Robust Policy Learning against
Adversarial Multi-Agent Communication", ICLR 2023): the team's policy, trained by stage
``train_ensemble`` to act on ``k`` random messages of those it hears, acts at deployment
on the coordinate-wise median of its actions over ``samples`` such subsets. While most
subsets hold no adversary's message, the median stays with the clean ones. The attack's
adversary keeps its own trained weights.

An attacker trained against it meets the ensemble's team in its training rollouts, acting
on the median over ``samples`` subsets as deployed; each collected step's subsets travel
with the batch, so PPO replays every step on the subsets it was acted on."""

from __future__ import annotations

from advcomm.comms.ablation import MessageAblation
from advcomm.defences.base import AdaptiveTraining, DefenceInputs, MessageDefence
from advcomm.models.role_policy import ADVERSARY, RolePolicy
from advcomm.params import Params, ParamsError
from advcomm.training.policy_file import check_policy_scenario, load_policy
from advcomm.validation import InputFileError

KEY = "defences.ablation_ensemble.k"


def check_k(k: int, roles: tuple[str, ...]) -> None:
    """``k`` at most what an agent of the team can hear: every other agent."""
    if k > len(roles) - 1:
        raise ParamsError(
            f"params: invalid {KEY}={k} (an agent of this team hears at most "
            f"{len(roles) - 1} others: {len(roles)} agents)"
        )


class AblationEnsemble(MessageDefence):
    name = "ablation_ensemble"
    reads = ("ensemble",)

    def check(self, params: Params, scenario: str, inputs: DefenceInputs) -> None:
        check_policy_scenario(inputs.ensemble, params, scenario)
        _, meta = load_policy(inputs.ensemble)
        k = params.defences.ablation_ensemble.k
        check_k(k, tuple(meta["roles"]))
        trained = (meta.get("message_ablation") or {}).get("k")
        if trained != k:
            raise InputFileError(
                f"{inputs.ensemble}: trained on k={trained} messages, {KEY}={k}: "
                "re-run train_ensemble"
            )
        if meta["model"] != params.model.model_dump():
            raise InputFileError(
                f"{inputs.ensemble}: a network of {meta['model']}, params' model is "
                f"{params.model.model_dump()}: re-run train_ensemble"
            )

    def install(self, model: RolePolicy, params: Params, inputs: DefenceInputs) -> None:
        team, _ = load_policy(inputs.ensemble)
        states = model.role_state_dicts()
        states.update({role: state for role, state in team.items() if role != ADVERSARY})
        model.load_role_state_dicts(states)
        settings = params.defences.ablation_ensemble
        model.ablation = MessageAblation(settings.k, settings.samples, seed=params.seed)

    def adaptive_settings(self, params: Params) -> dict[str, int]:
        return params.defences.ablation_ensemble.model_dump()

    def in_training(self, params: Params, inputs: DefenceInputs) -> AdaptiveTraining:
        settings = self.adaptive_settings(params)
        return AdaptiveTraining(
            self.name,
            settings,
            team_policy=inputs.ensemble,
            message_ablation={**settings, "seed": params.seed},
        )
