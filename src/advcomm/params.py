"""Pydantic models of ``params.yaml``: one model per section, unknown keys are errors.

Stages validate the whole file before any compute, so a typo costs one line and exit
code 2, never an hour of training with a default silently used instead.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    NonNegativeInt,
    PositiveFloat,
    PositiveInt,
    ValidationError,
    ValidationInfo,
    create_model,
    field_validator,
)

from advcomm.registries import AGENT_TYPES, DEFENCES, DETECTORS, SCENARIOS, LazyRegistry
from advcomm.scenarios.registry import scenario_card
from advcomm.validation import first_error


def _registered(registry: LazyRegistry, name: str) -> str:
    """Checked against the registry when params are validated, not frozen at import, so
    an entry an extension adds is accepted."""
    if name not in registry:
        raise ValueError(f"unknown {registry.kind}; known: {', '.join(sorted(registry))}")
    return name


# The defence whose adaptive attacker is the thesis's omniscient agent (H5).
OMNISCIENT_TARGET = "filter"


class ParamsError(ValueError):
    """Invalid params: the message is one line naming the key and the value."""


class Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ScheduleParams(Section):
    """Training iterations per stage; one iteration = one full episode in every env."""

    cooperative_iterations: PositiveInt = 1000
    adversary_iterations: PositiveInt = 100
    omniscient_iterations: PositiveInt = 100
    # The ablation ensemble's team, fine-tuned from the cooperative one (not in the thesis)
    ensemble_iterations: PositiveInt = 100
    # Each adaptive attacker, from the malicious one, against its defence (not in the thesis)
    adaptive_iterations: PositiveInt = 100


class TrainingParams(Section):
    """IPPO (Table B values; BenchMARL's on-policy defaults for what the thesis omits).

    ``polyak_tau`` and the ``exploration_*`` entries belong to BenchMARL's off-policy
    algorithms; they are recorded with every run but IPPO does not use them.
    """

    gamma: float = Field(0.99, gt=0, le=1)
    lr: PositiveFloat = 3e-4
    adam_eps: PositiveFloat = 1e-6
    clip_grad_val: PositiveFloat = 5.0
    polyak_tau: PositiveFloat = 0.005
    exploration_eps_init: float = Field(0.8, ge=0, le=1)
    exploration_eps_end: float = Field(0.01, ge=0, le=1)
    exploration_anneal_frames: PositiveInt = 1_000_000
    n_minibatch_iters: PositiveInt = 45
    minibatch_size: PositiveInt = 400
    checkpoint_every: PositiveInt = 10
    # How an adversary's PPO is fitted, which the thesis leaves open (docs/decisions.md,
    # "Training"); cooperative training reads neither. "joint": the adversary's critic
    # reads every agent's observation; "standardised": its advantage is standardised
    # over each collected batch. "stochastic" (the default, the only lever under which a
    # disruptive curve rose): the adversary draws its message around its encoder's output
    # while training, and the message is fitted by its own likelihood.
    adversary_critic: Literal["own", "joint"] = "own"
    adversary_advantage: Literal["raw", "standardised"] = "raw"
    adversary_messages: Literal["deterministic", "stochastic"] = "stochastic"


def _checked_as(annotation: Any, constraints: list[Any]) -> Any:
    """``annotation`` carrying a field's constraints (``gt``, ``le``...), if it has any."""
    return Annotated[annotation, *constraints] if constraints else annotation


def overrides_of(section: type[Section], what: str) -> type[Section]:
    """A model of ``section``'s entries, each optional and checked as ``section`` checks
    it: what one scenario replaces of a shared section, so that a profile can give one
    scenario the budget it needs without changing the other's."""
    fields = {
        name: (_checked_as(field.annotation, field.metadata) | None, None)
        for name, field in section.model_fields.items()
    }
    return create_model(
        f"{section.__name__}Overrides",
        __base__=Section,
        __doc__=f"Entries of ``{what}`` that one scenario replaces.",
        **fields,
    )


ScheduleOverrides = overrides_of(ScheduleParams, "schedule")
TrainingOverrides = overrides_of(TrainingParams, "training")


class ScenarioParams(Section):
    """How to run one scenario: vectorisation, episode length, the scenario's kwargs (with
    a named ``reading`` of its card over them, if any), the numbers of malicious agents
    the ``multi_adversary`` stage adds to its team, and any ``schedule`` counts and
    ``training`` entries of its own (:meth:`Params.schedule_of`, :meth:`Params.training_of`)."""

    num_envs: PositiveInt
    # The width the cooperative team trains at (null: num_envs). A team of several learners
    # needs more frames per iteration than one adversary fine-tuned beside it, and the
    # adversary stages need not pay for them (docs/decisions.md, "The CPU profile gives
    # VIP's team Table B's frames and passes").
    cooperative_num_envs: PositiveInt | None = None
    max_steps: PositiveInt
    task: dict[str, Any]
    reading: str | None = None
    multi_adversaries: list[PositiveInt] = Field(min_length=1)
    schedule: ScheduleOverrides = ScheduleOverrides()
    training: TrainingOverrides = TrainingOverrides()

    @field_validator("multi_adversaries")
    @classmethod
    def _distinct_counts(cls, counts: list[int]) -> list[int]:
        if len(set(counts)) != len(counts):
            raise ValueError(f"counts repeat: {counts}")
        return counts


class CheckParams(Section):
    """Stage ``random_baseline``: episodes of uniformly random actions per scenario."""

    episodes: PositiveInt = 2


class ModelParams(Section):
    """The role-aware policy (Table B: num_cells [256, 256], Tanh)."""

    message_dim: PositiveInt = 32
    num_cells: list[PositiveInt] = [256, 256]
    activation: Literal["tanh", "relu", "elu"] = "tanh"


class FaultyParams(Section):
    """The faulty agent's rate of wrong readings; their range is its LIDAR's."""

    fault_prob: float = Field(0.5, ge=0, le=1)


class AgentsParams(Section):
    """Non-cooperative agent types trained by ``train_adversary`` and their settings."""

    types: list[str] = ["faulty", "self_interested", "disruptive", "malicious"]
    faulty: FaultyParams = FaultyParams()

    @field_validator("types")
    @classmethod
    def _known_types(cls, types: list[str]) -> list[str]:
        return [_registered(AGENT_TYPES, name) for name in types]

    def params_of(self, agent_type: str) -> dict[str, Any]:
        """Constructor params of an agent type's transform."""
        return self.faulty.model_dump() if agent_type == "faulty" else {}


class CollectParams(Section):
    """Stage ``collect_messages``: evaluation episodes recorded per policy (seeded)."""

    episodes: PositiveInt = 100


class StatsParams(Section):
    """Stage ``stats``: temporal coherence of messages (thesis H1, H2)."""

    lag: PositiveInt = 1
    entropy_m: int = Field(2, ge=2)
    decay_lags: PositiveInt = 10


class FilterParams(Section):
    """The online filter's rule (thesis: mean ± 1 std over all agents' scores)."""

    threshold_std: PositiveFloat = 1.0
    rule: Literal["mean_std", "median_mad"] = "mean_std"
    per_role: bool = False


class DetectionParams(Section):
    """Stages ``train_detector``, ``score``, ``filtered_rollouts`` (thesis H3, H4)."""

    detector: str = "dominant"
    window: PositiveInt = 10
    use_delta: bool = True
    epochs: PositiveInt = 50
    lr: PositiveFloat = 5e-3
    batch_size: PositiveInt = 64
    options: dict[str, Any] = {}  # the detector's own settings, e.g. hid_dim
    filter: FilterParams = FilterParams()

    @field_validator("detector")
    @classmethod
    def _known_detector(cls, name: str) -> str:
        return _registered(DETECTORS, name)

    def detector_params(self, **overrides: Any) -> dict[str, Any]:
        """Constructor params of the detector (``make_detector`` rejects unknown ones)."""
        return {
            "window": self.window,
            "use_delta": self.use_delta,
            "epochs": self.epochs,
            "lr": self.lr,
            "batch_size": self.batch_size,
            **self.options,
            **overrides,
        }


class AblationEnsembleParams(Section):
    """The ablation ensemble (Sun et al., ICLR 2023): each agent acts on ``k`` of the
    messages it hears, trained so; deployed, the coordinate-wise median of its actions
    over ``samples`` subsets. Its guarantee needs most subsets to hold no adversary's
    message (docs/decisions.md, "Defences")."""

    k: PositiveInt = 2
    samples: PositiveInt = 5


class DefencesParams(Section):
    """Stage ``defences``: which defences run against every attack, and their settings."""

    run: list[str] = [
        "none",
        "filter",
        "filter_robust",
        "oracle",
        "median_aggregation",
        "ablation_ensemble",
    ]
    # Defences of ``run`` an attacker is trained against (stage ``train_adaptive``, which
    # refuses one that cannot be: ``MessageDefence.trainable``); the filter's is the
    # omniscient agent (``train_omniscient``), so it is not listed here.
    adaptive: list[str] = ["filter_robust", "median_aggregation", "ablation_ensemble"]
    ablation_ensemble: AblationEnsembleParams = AblationEnsembleParams()

    @field_validator("run")
    @classmethod
    def _known_defences(cls, names: list[str]) -> list[str]:
        if "none" not in names:
            raise ValueError("must include none: every defence is compared with it")
        if len(set(names)) != len(names):
            raise ValueError(f"defences repeat: {names}")
        return [_registered(DEFENCES, name) for name in names]

    @field_validator("adaptive")
    @classmethod
    def _trainable_defences(cls, names: list[str], info: ValidationInfo) -> list[str]:
        if len(set(names)) != len(names):
            raise ValueError(f"defences repeat: {names}")
        for name in names:
            _registered(DEFENCES, name)
            if name not in info.data.get("run", [name]):  # run itself invalid: said there
                raise ValueError(f"{name} is not in defences.run")
            if name == OMNISCIENT_TARGET:
                raise ValueError(
                    f"{name}: its adaptive attacker is the omniscient agent (train_omniscient)"
                )
        return names


class ParallelParams(Section):
    """Where a stage's independent per-seed work runs: up to ``workers`` at a time, in
    forked processes of the stage, or on the Ray cluster at ``address``. It never changes
    a result, so no stage depends on it (docs/decisions.md, "Seeds")."""

    workers: NonNegativeInt = 0  # 0: one per CPU core of this machine
    # e.g. "127.0.0.2:6379" or "auto"; "local": a fresh Ray per stage; None: forked processes
    address: str | None = None


class Params(Section):
    seeds: list[NonNegativeInt] = Field([0], min_length=1)
    parallel: ParallelParams = ParallelParams()
    device: Literal["auto", "cpu", "cuda"] = "auto"
    scenarios: dict[str, ScenarioParams]
    check: CheckParams = CheckParams()
    model: ModelParams = ModelParams()
    training: TrainingParams = TrainingParams()
    schedule: ScheduleParams = ScheduleParams()
    agents: AgentsParams = AgentsParams()
    collect: CollectParams = CollectParams()
    stats: StatsParams = StatsParams()
    detection: DetectionParams = DetectionParams()
    defences: DefencesParams = DefencesParams()

    @field_validator("seeds")
    @classmethod
    def _distinct_seeds(cls, seeds: list[int]) -> list[int]:
        if len(set(seeds)) != len(seeds):
            raise ValueError(f"seeds repeat: {seeds}")
        return seeds

    @property
    def seed(self) -> int:
        """The seed of a per-seed job's params (:meth:`for_seed`)."""
        if len(self.seeds) != 1:
            raise ValueError(f"params hold seeds {self.seeds}; a job takes one (for_seed)")
        return self.seeds[0]

    def for_seed(self, seed: int) -> Params:
        """These params for the work of one of their seeds."""
        if seed not in self.seeds:
            raise ValueError(f"seed {seed} is not among seeds {self.seeds}")
        return self.model_copy(update={"seeds": [seed]})

    def sections(self, keys: Iterable[str]) -> dict[str, Any]:
        """Dotted key (such as ``scenarios.vip``) -> its validated value, as JSON types."""
        dumped = self.model_dump(mode="json")
        found = {}
        for key in keys:
            value: Any = dumped
            for part in key.split("."):
                value = value[part]
            found[key] = value
        return found

    def digest(self) -> str:
        """Short hash of every validated value: provenance for logs and reports."""
        text = json.dumps(self.model_dump(mode="json"), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    def schedule_of(self, scenario: str) -> ScheduleParams:
        """``schedule`` with the counts ``scenarios.<scenario>.schedule`` replaces."""
        own = self.scenarios[scenario].schedule.model_dump(exclude_none=True)
        return self.schedule.model_copy(update=own)

    def training_envs(self, scenario: str, mode: str) -> int:
        """How many environments a ``mode`` training stage of ``scenario`` steps at once."""
        section = self.scenarios[scenario]
        if mode == "cooperative" and section.cooperative_num_envs is not None:
            return section.cooperative_num_envs
        return section.num_envs

    def training_of(self, scenario: str) -> TrainingParams:
        """``training`` with the entries ``scenarios.<scenario>.training`` replaces."""
        own = self.scenarios[scenario].training.model_dump(exclude_none=True)
        return self.training.model_copy(update=own)

    def scenario_task(self, name: str) -> dict[str, Any]:
        """``scenarios.<name>.task`` with the values of its named ``reading`` put over it."""
        section = self.scenarios[name]
        if section.reading is None:
            return dict(section.task)
        return {**section.task, **scenario_card(name).readings[section.reading]}

    def scenario_config(self, name: str, **overrides: Any):
        """The validated scenario kwargs of ``name``, with stage-specific overrides."""
        return scenario_card(name).Config(**{**self.scenario_task(name), **overrides})


def parse_params(raw: Any) -> Params:
    """Validate a loaded params mapping; raise ``ParamsError`` with a one-line message."""
    if not isinstance(raw, dict):
        raise ParamsError(f"params: expected a mapping at the top level, got {type(raw).__name__}")
    try:
        params = Params.model_validate(raw)
    except ValidationError as err:
        raise ParamsError(first_error(err, "params")) from None
    for name, section in params.scenarios.items():
        if name not in SCENARIOS:
            raise ParamsError(
                f"params: unknown scenario scenarios.{name}; known: {', '.join(sorted(SCENARIOS))}"
            )
        card = scenario_card(name)
        if section.reading is not None and section.reading not in card.readings:
            known = ", ".join(sorted(card.readings)) or "none"
            raise ParamsError(
                f"params: invalid scenarios.{name}.reading={section.reading!r} "
                f"(unknown reading of {name}; known: {known})"
            )
        try:
            card.Config(**params.scenario_task(name))
        except ValidationError as err:
            raise ParamsError(first_error(err, "params", ("scenarios", name, "task"))) from None
    return params
