"""Pydantic models of ``params.yaml``: one model per section, unknown keys are errors.

Stages validate the whole file before any compute, so a typo costs one line and exit
code 2, never an hour of training with a default silently used instead.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, NonNegativeInt, PositiveInt, ValidationError

from advcomm.scenarios import SCENARIOS
from advcomm.validation import first_error


class ParamsError(ValueError):
    """Invalid params: the message is one line naming the key and the value."""


class Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ScenarioParams(Section):
    """How to run one scenario: vectorisation, episode length and the scenario's kwargs."""

    num_envs: PositiveInt
    max_steps: PositiveInt
    task: dict[str, Any]


class CheckParams(Section):
    """Stage ``random_baseline``: episodes of uniformly random actions per scenario."""

    episodes: PositiveInt = 2


class Params(Section):
    seed: NonNegativeInt = 0
    device: Literal["auto", "cpu", "cuda"] = "auto"
    scenarios: dict[str, ScenarioParams]
    check: CheckParams = CheckParams()

    def scenario_config(self, name: str, **overrides: Any):
        """The validated scenario kwargs of ``name``, with stage-specific overrides."""
        return SCENARIOS[name].Config(**{**self.scenarios[name].task, **overrides})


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
        try:
            SCENARIOS[name].Config(**section.task)
        except ValidationError as err:
            raise ParamsError(first_error(err, "params", ("scenarios", name, "task"))) from None
    return params
