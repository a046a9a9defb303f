"""What a defence is: a change to the loaded team policy (and the rollouts' options) made
before the seeded evaluation episodes, so that every defence meets the same attacks on
the same episodes; and, declared beside it, how it enters an adaptive attacker's training
rollouts (``in_training``), so that the attacker trains against the defence as it is
deployed."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

from advcomm.messages import MessageLog
from advcomm.models.role_policy import RolePolicy
from advcomm.params import Params, ParamsError
from advcomm.registries import DEFENCES
from advcomm.training.adaptive import AdaptiveTraining

if TYPE_CHECKING:
    from advcomm.defences.attacks import Attack


@dataclass(frozen=True)
class DefenceInputs:
    """The files of one seed that a defence may read (``MessageDefence.reads``)."""

    detector: Path | None = None  # the seed's detector.pt (the filters)
    ensemble: Path | None = None  # the seed's ablation-ensemble team policy.pt


@dataclass(frozen=True)
class RecordedLogs:
    """Where the DAG's own stages logged a scenario's seeded episodes already, with the
    same policies, detector and params: ``collect_messages`` (messages as sent; a folder per
    agent type), ``filtered_rollouts`` and ``filtered_omniscient`` (under the online
    filter; a folder per agent type) and ``multi_adversary`` (k malicious agents, as sent
    and filtered; a folder per seed)."""

    messages: Path
    rollouts: Path
    multi: Path


class MessageDefence:
    """The base defence changes nothing; a defence overrides what it needs."""

    name: ClassVar[str]
    # Which ``DefenceInputs`` fields the defence reads: the stage requires those files
    # and keys the defence's results on their bytes, and on nothing else.
    reads: ClassVar[tuple[str, ...]] = ()
    # Why no attacker can be trained against it; a defence that can overrides
    # ``in_training`` instead.
    untrainable: ClassVar[str] = "it does not declare how it enters training rollouts"

    def check(self, params: Params, scenario: str, inputs: DefenceInputs) -> None:
        """Refuse bad input (``InputError``/``InputFileError``) before any rollout."""

    def rollout_options(self, params: Params, inputs: DefenceInputs) -> dict[str, Any]:
        """Extra keyword arguments of :func:`advcomm.rollouts.record.message_log`."""
        return {}

    def install(self, model: RolePolicy, params: Params, inputs: DefenceInputs) -> None:
        """Change the loaded policy (its delivery, its weights) before the rollouts."""

    @classmethod
    def trainable(cls) -> bool:
        """Whether an attacker can be trained against this defence: it declares how."""
        return cls.in_training is not MessageDefence.in_training

    def adaptive_settings(self, params: Params) -> dict[str, Any]:
        """The params that shape this defence where an attacker meets it (``k`` of the
        ablation ensemble, the filter's rule): an attacker trained under other ones is not
        this defence's adaptive attacker."""
        return {}

    def in_training(self, params: Params, inputs: DefenceInputs) -> AdaptiveTraining:
        """How the defence enters an attacker's training rollouts; refused (one line,
        exit 2) for a defence that no attacker can be trained against."""
        raise ParamsError(f"defence {self.name!r} cannot be trained against: {self.untrainable}")

    def recorded(self, attack: Attack, logs: RecordedLogs, params: Params) -> Path | None:
        """The log of ``attack``'s episodes under this defence that another stage wrote
        (the same episodes, bit for bit), read instead of played again; None: play them."""
        return None


def defence(name: str) -> MessageDefence:
    """The registered defence ``name``, made."""
    return DEFENCES.require(name)()


def defended_log(
    defence: MessageDefence,
    params: Params,
    scenario: str,
    agent_type: str,
    policy: Path,
    inputs: DefenceInputs,
    n_adversaries: int | None = None,
) -> MessageLog:
    """The seeded evaluation episodes of ``policy`` (its team and attack) under ``defence``."""
    from advcomm.rollouts.record import message_log

    return message_log(
        params,
        scenario,
        agent_type,
        policy,
        n_adversaries=n_adversaries,
        adjust=lambda model: defence.install(model, params, inputs),
        **defence.rollout_options(params, inputs),
    )
