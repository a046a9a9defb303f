"""The estimator around every detector: fit on cooperative logs, score windows and logs, save.

A :class:`TemporalDetector` follows PyGOD's split between an ``nn.Module`` backbone and the
estimator that trains and applies it, with sklearn-style configuration: every constructor
argument is a config attribute of the same name (:meth:`get_params`), and what ``fit``
learns ends in ``_``. Subclasses implement four hooks: ``_fit``, ``_score``, and
``_fitted_state`` / ``_restore`` for :meth:`save` / :meth:`load`.
"""

from __future__ import annotations

import abc
import inspect
import math
import os
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import torch
from torch import Tensor

from advcomm.detection.graphs import _as_tensor, check_windows, sliding_windows
from advcomm.devices import on_cpu
from advcomm.messages.schema import MessageLog
from advcomm.registries import DETECTORS
from advcomm.validation import InputFileError

FILE_FORMAT = "advcomm-detector"
FILE_VERSION = 1
SCORE_CHUNK = 1024  # windows per forward pass in score_agents


class DetectorFileError(InputFileError):
    """A detector file that is missing, unreadable, or not what the caller expected."""


class NotFittedError(RuntimeError):
    """A detector used before ``fit`` (or ``load``)."""


def resolve_device(device: str | torch.device) -> torch.device:
    """``"auto"`` -> CUDA when available, else CPU; anything else as ``torch.device``."""
    if str(device) == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(device)


def check_int(name: str, value: Any, minimum: int) -> int:
    """``value`` if it is an int (not a bool) >= ``minimum``, else ValueError naming it."""
    if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
        raise ValueError(f"{name} must be an int >= {minimum}, got {value!r}")
    return value


def check_float(name: str, value: Any, minimum: float = 0.0, strict: bool = True) -> float:
    """``value`` as a float if it is a finite number > (or >= when not strict) ``minimum``."""
    number = isinstance(value, int | float) and not isinstance(value, bool)
    if not number or not math.isfinite(value) or value < minimum or (strict and value == minimum):
        bound = ">" if strict else ">="
        raise ValueError(f"{name} must be a finite number {bound} {minimum}, got {value!r}")
    return float(value)


class TemporalDetector(abc.ABC):
    """Base class: an anomaly detector over causal windows of the communication graph.

    Args:
        window: ``W``, steps per window (>= 1; 1 is spatial only, no temporal edges).
        use_delta: node features are the message and its change since the previous step.
        epochs, lr, batch_size (windows per optimiser step), seed: training defaults,
            each overridable per :meth:`fit` call.
        device: ``"cpu"``, ``"cuda"``, ``"auto"``, ... where training and scoring run.

    Scores are per (window, agent), higher = more anomalous; an agent's score in a window
    is the mean of its ``W`` nodes' scores.
    """

    name: ClassVar[str] = ""

    def __init__(
        self,
        *,
        window: int = 10,
        use_delta: bool = False,
        epochs: int = 100,
        lr: float = 4e-3,
        batch_size: int = 64,
        seed: int = 0,
        device: str = "cpu",
    ) -> None:
        if not isinstance(use_delta, bool):
            raise ValueError(f"use_delta must be a bool, got {use_delta!r}")
        self.window = check_int("window", window, 1)
        self.use_delta = use_delta
        self.epochs = check_int("epochs", epochs, 0)
        self.lr = check_float("lr", lr)
        self.batch_size = check_int("batch_size", batch_size, 1)
        self.seed = check_int("seed", seed, 0)
        self.device = str(device)
        self._device = resolve_device(device)

    # ----------------------------------------------------------------- configuration
    @classmethod
    def param_names(cls) -> list[str]:
        """Constructor arguments (the config), in signature order, over the class hierarchy."""
        names: list[str] = []
        for klass in reversed(cls.__mro__):
            init = klass.__dict__.get("__init__")
            if init is None or klass is object:
                continue
            for p in inspect.signature(init).parameters.values():
                if p.kind is p.KEYWORD_ONLY and p.name not in names:
                    names.append(p.name)
        return names

    def get_params(self) -> dict[str, Any]:
        """The config: constructor argument -> value (JSON-able; ``cls(**params)`` rebuilds)."""
        return {name: getattr(self, name) for name in self.param_names()}

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({params})"

    @property
    def is_fitted(self) -> bool:
        return hasattr(self, "n_agents_")

    def _require_fitted(self) -> None:
        if not self.is_fitted:
            raise NotFittedError(f"{type(self).__name__} is not fitted: call fit() or load()")

    # ----------------------------------------------------------------- fit / score
    def fit(
        self,
        messages: Tensor | np.ndarray,
        adjacency: Tensor | np.ndarray,
        *,
        epochs: int | None = None,
        lr: float | None = None,
        batch_size: int | None = None,
        seed: int | None = None,
    ) -> TemporalDetector:
        """Train on cooperative logs: ``messages [E, T, A, D]``, ``adjacency [E, T, A, A]``.

        Every causal window of every episode is one training graph. ``None`` arguments
        take the config's value. Global RNG state is left as it was (the draws come from
        ``seed``). Fitted attributes: ``n_agents_``, ``message_dim_``, ``seed_`` plus each
        detector's own. Returns ``self``.
        """
        messages = _as_tensor(messages, "messages", torch.float32)
        adjacency = _as_tensor(adjacency, "adjacency", torch.bool)
        check_windows(messages, adjacency, what="episodes")
        if messages.shape[1] < self.window:
            raise ValueError(
                f"messages have {messages.shape[1]} steps, fewer than window ({self.window})"
            )
        if not torch.isfinite(messages).all():
            raise ValueError("messages: non-finite values in the training data")
        epochs = self.epochs if epochs is None else epochs
        lr = self.lr if lr is None else lr
        batch_size = self.batch_size if batch_size is None else batch_size
        seed = self.seed if seed is None else seed
        epochs = check_int("epochs", epochs, 0)
        lr = check_float("lr", lr)
        batch_size = check_int("batch_size", batch_size, 1)
        seed = check_int("seed", seed, 0)

        device = self._device
        messages, adjacency = messages.to(device), adjacency.to(device)
        fork = [device.index or 0] if device.type == "cuda" else []
        with torch.random.fork_rng(devices=fork):
            torch.manual_seed(seed)
            generator = torch.Generator(device=device).manual_seed(seed)
            self.n_agents_ = int(messages.shape[2])
            self.message_dim_ = int(messages.shape[3])
            self.seed_ = int(seed)
            try:
                self._fit(messages, adjacency, epochs, lr, batch_size, generator)
            except BaseException:
                del self.n_agents_  # a failed fit leaves the detector unfitted
                raise
        return self

    def score_windows(
        self, messages: Tensor | np.ndarray, adjacency: Tensor | np.ndarray
    ) -> Tensor:
        """Every agent's anomaly score in every window, ``[N, A]``.

        ``messages [N, W, A, D]`` and ``adjacency [N, W, A, A]`` as from
        :func:`~advcomm.detection.graphs.sliding_windows`. Runs in eval mode without
        gradients; the result is a float32 CPU tensor. A window's scores depend on that
        window only (not on the others in the call).
        """
        self._require_fitted()
        messages = _as_tensor(messages, "messages", torch.float32)
        adjacency = _as_tensor(adjacency, "adjacency", torch.bool)
        check_windows(messages, adjacency)
        if messages.shape[1] != self.window:
            raise ValueError(
                f"windows have {messages.shape[1]} steps, the detector's window is {self.window}"
            )
        if messages.shape[3] != self.message_dim_:
            raise ValueError(
                f"message_dim is {messages.shape[3]}, the detector was fitted on "
                f"{self.message_dim_}"
            )
        self._check_agents(messages.shape[2])
        with torch.no_grad():
            scores = self._score(messages.to(self._device), adjacency.to(self._device))
        return scores.float().cpu()

    def score_agents(self, log: MessageLog) -> np.ndarray:
        """Score of the window ending at each step: float32 ``[E, T, A]``, NaN for ``t < W - 1``."""
        self._require_fitted()
        if not isinstance(log, MessageLog):
            raise TypeError(f"score_agents expects a MessageLog, got {type(log).__name__}")
        n_episodes, n_steps, n_agents = log.n_episodes, log.n_steps, log.n_agents
        out = np.full((n_episodes, n_steps, n_agents), np.nan, dtype=np.float32)
        if n_steps < self.window:
            return out
        count = n_steps - self.window + 1
        per_chunk = max(1, SCORE_CHUNK // count)
        for start in range(0, n_episodes, per_chunk):
            stop = min(start + per_chunk, n_episodes)
            msgs, adj, _ = sliding_windows(
                log.messages[start:stop], log.adjacency[start:stop], self.window
            )
            scores = self.score_windows(msgs, adj).numpy()
            out[start:stop, self.window - 1 :] = scores.reshape(stop - start, count, n_agents)
        return out

    def _check_agents(self, n_agents: int) -> None:  # noqa: B027 (optional hook)
        """Subclasses tied to the fitted agent count override this to refuse others."""

    # ----------------------------------------------------------------- save / load
    def save(self, path: str | os.PathLike) -> None:
        """Write config + fitted state (tensors, numbers) to ``path`` (``torch.save``)."""
        self._require_fitted()
        payload = {
            "format": FILE_FORMAT,
            "version": FILE_VERSION,
            "detector": self.name,
            "params": self.get_params(),
            "fitted": {
                "n_agents_": self.n_agents_,
                "message_dim_": self.message_dim_,
                "seed_": self.seed_,
                **self._fitted_state(),
            },
        }
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        torch.save(on_cpu(payload), tmp)
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: str | os.PathLike, device: str | None = None) -> TemporalDetector:
        """Rebuild a saved detector. ``TemporalDetector.load`` picks the class from the file;
        a subclass's ``load`` also checks the file holds that kind. ``device`` overrides
        the saved one. Raises :class:`DetectorFileError` for a missing or corrupt file."""
        path = Path(path)
        if not path.is_file():
            raise DetectorFileError(f"{path}: no such detector file")
        try:
            payload = torch.load(path, map_location="cpu", weights_only=True)
        except Exception as err:  # arbitrary bytes make torch.load raise almost anything
            reason = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
            raise DetectorFileError(f"{path}: not a readable detector file ({reason})") from None
        if not isinstance(payload, dict) or payload.get("format") != FILE_FORMAT:
            raise DetectorFileError(f"{path}: not an advcomm detector file")
        if payload.get("version") != FILE_VERSION:
            raise DetectorFileError(
                f"{path}: detector file version {payload.get('version')!r}, "
                f"this code reads {FILE_VERSION}"
            )
        name = payload.get("detector")
        if name not in DETECTORS:
            raise DetectorFileError(
                f"{path}: unknown detector {name!r}; known: {sorted(DETECTORS)}"
            )
        klass = DETECTORS[name]
        if not issubclass(klass, cls):
            raise DetectorFileError(f"{path}: holds a {name!r} detector, not a {cls.__name__}")
        try:
            params = dict(payload["params"])
            if device is not None:
                params["device"] = device
            detector = klass(**params)
            fitted = dict(payload["fitted"])
            detector.n_agents_ = int(fitted.pop("n_agents_"))
            detector.message_dim_ = int(fitted.pop("message_dim_"))
            detector.seed_ = int(fitted.pop("seed_"))
            detector._restore(fitted)
        except (KeyError, TypeError, ValueError, RuntimeError) as err:
            reason = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
            raise DetectorFileError(f"{path}: inconsistent detector file ({reason})") from None
        return detector

    # ----------------------------------------------------------------- subclass hooks
    @abc.abstractmethod
    def _fit(
        self,
        messages: Tensor,
        adjacency: Tensor,
        epochs: int,
        lr: float,
        batch_size: int,
        generator: torch.Generator,
    ) -> None:
        """Learn from ``[E, T, A, D]`` / ``[E, T, A, A]`` on ``_device``; set fitted attrs."""

    @abc.abstractmethod
    def _score(self, messages: Tensor, adjacency: Tensor) -> Tensor:
        """``[N, W, A, D]``, ``[N, W, A, A]`` on ``_device`` -> ``[N, A]`` (no grad)."""

    def _fitted_state(self) -> dict[str, Any]:
        """Fitted attributes to save: tensors, numbers, lists, dicts of them."""
        return {}

    def _restore(self, state: dict[str, Any]) -> None:  # noqa: B027 (optional hook)
        """Inverse of :meth:`_fitted_state` (``n_agents_``/``message_dim_``/``seed_`` are set)."""


__all__ = [
    "DetectorFileError",
    "NotFittedError",
    "TemporalDetector",
    "check_float",
    "check_int",
    "resolve_device",
]
