"""The message log: what every agent transmitted, where it was and who heard it, per step.

One :class:`MessageLog` holds one rollout set (``episodes`` episodes of ``steps`` steps
of ``agents`` agents). Every array is checked when the log is built, so a log that
exists is a consistent table: later stages never re-check shapes. ``docs/message_log.md``
describes the fields; :mod:`advcomm.messages.log_file` stores them.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import Any

import numpy as np

from advcomm.validation import InputFileError

# Metadata every log carries (name -> accepted types); any other JSON-able key may follow.
REQUIRED_METADATA: dict[str, tuple[type, ...]] = {
    "scenario": (str,),
    "policy": (str,),
    "seed": (int,),
    "params_hash": (str,),
    "agent_type": (str,),
}

# (field, dtype, dims after [episodes, steps]); "agents" is the number of roles.
ARRAY_FIELDS: tuple[tuple[str, np.dtype, tuple[str, ...]], ...] = (
    ("messages", np.dtype(np.float32), ("agents", "message_dim")),
    ("positions", np.dtype(np.float32), ("agents", "2")),
    ("adjacency", np.dtype(np.bool_), ("agents", "agents")),
    ("task_rewards", np.dtype(np.float32), ("agents",)),
    ("train_rewards", np.dtype(np.float32), ("agents",)),
    ("filtered", np.dtype(np.bool_), ("agents",)),
)
_FINITE_FIELDS = ("messages", "positions", "task_rewards", "train_rewards")
# A landmark kind or event counter names a file entry ("landmarks/<kind>",
# "events/<name>"), so it stays one plain word.
_ENTRY_WORD = re.compile(r"[A-Za-z0-9_]+")


class MessageLogError(InputFileError):
    """A message log that is inconsistent, or a log file that is missing or unreadable."""


def _shape_text(dims: Sequence[str], sizes: dict[str, int]) -> str:
    names = ", ".join(dims)
    values = ", ".join(str(sizes.get(d, d)) for d in dims)
    return f"[{names}] = ({values})"


@dataclass(frozen=True, eq=False)
class MessageLog:
    """One rollout set's messages, positions, graph, roles, rewards and filter decisions.

    Shapes (``E`` episodes, ``S`` steps, ``A`` agents, ``D`` message_dim):

    - ``messages`` float32 ``[E, S, A, D]``: what agent ``a`` transmitted at step ``s``.
    - ``positions`` float32 ``[E, S, A, 2]``.
    - ``adjacency`` bool ``[E, S, A (receiver i), A (sender j)]``: True iff ``i`` received
      ``j``'s message at that step (after any filter); never True on the diagonal.
    - ``roles``: ``A`` role names (``"cooperative"``, ``"vip"``, ``"malicious"``, ...).
    - ``task_rewards`` / ``train_rewards`` float32 ``[E, S, A]``: the environment's reward
      and the reward the agent was trained on (after its type's rewrite).
    - ``filtered`` bool ``[E, S, A]``: True where the filter suppressed the sender;
      ``None`` means no filter ran (all False). A suppressed sender has no outgoing edge.
    - ``metadata``: JSON-serialisable dict with at least ``scenario``, ``policy``,
      ``seed``, ``params_hash`` and ``agent_type``.
    - ``landmarks``: kind (``"target"``, ``"projectile"``, ...) -> float32
      ``[E, S, n, 2]`` positions of that kind's landmarks, so the task can be drawn;
      ``None`` means none were recorded (empty). Kept read-only, sorted by kind.
    - ``events``: counter (the scenario's ``info`` entries: ``"vip_hits"``, ...) ->
      float32 ``[E, A]``, the counter summed over each episode's steps for each agent, so
      a reader can tell what a return is made of; ``None``: none recorded (empty).

    Arrays must already have the listed dtypes (nothing is cast silently), and the float
    arrays must be finite. The log keeps read-only views of them; ``metadata`` is stored
    as its JSON round trip, so what you read back from a file equals what you built.
    """

    messages: np.ndarray
    positions: np.ndarray
    adjacency: np.ndarray
    roles: tuple[str, ...]
    task_rewards: np.ndarray
    train_rewards: np.ndarray
    metadata: dict[str, Any]
    filtered: np.ndarray | None = field(default=None)
    landmarks: Mapping[str, np.ndarray] | None = field(default=None)
    events: Mapping[str, np.ndarray] | None = field(default=None)

    def __post_init__(self) -> None:
        roles = _check_roles(self.roles)
        object.__setattr__(self, "roles", roles)
        object.__setattr__(self, "metadata", _check_metadata(self.metadata))

        messages = self.messages
        if not isinstance(messages, np.ndarray) or messages.ndim != 4:
            got = _describe(messages)
            raise MessageLogError(
                f"messages: expected a 4-d array [episodes, steps, agents, message_dim], got {got}"
            )
        n_episodes, n_steps, _, message_dim = messages.shape
        sizes = {
            "episodes": n_episodes,
            "steps": n_steps,
            "agents": len(roles),
            "message_dim": message_dim,
            "2": 2,
        }
        for name in ("episodes", "steps", "message_dim"):
            if sizes[name] < 1:
                raise MessageLogError(
                    f"messages: {name} must be at least 1, got shape {messages.shape}"
                )
        if self.filtered is None:
            shape = (n_episodes, n_steps, len(roles))
            object.__setattr__(self, "filtered", np.zeros(shape, dtype=np.bool_))

        for name, dtype, tail in ARRAY_FIELDS:
            value = getattr(self, name)
            dims = ("episodes", "steps", *tail)
            expected = tuple(sizes[d] for d in dims)
            if not isinstance(value, np.ndarray):
                raise MessageLogError(
                    f"{name}: expected a numpy array {_shape_text(dims, sizes)} of {dtype}, "
                    f"got {type(value).__name__}"
                )
            if value.shape != expected:
                agents_differ = any(
                    d == "agents" and n != sizes["agents"]
                    for d, n in zip(dims, value.shape, strict=False)
                )
                hint = " (agents = len(roles))" if agents_differ else ""
                raise MessageLogError(
                    f"{name}: expected shape {_shape_text(dims, sizes)}, got {value.shape}{hint}"
                )
            if value.dtype != dtype:
                raise MessageLogError(f"{name}: expected dtype {dtype}, got {value.dtype}")
            view = value.view()
            view.flags.writeable = False
            object.__setattr__(self, name, view)

        for name in _FINITE_FIELDS:
            _check_finite(name, getattr(self, name))
        object.__setattr__(
            self,
            "landmarks",
            _check_named(
                "landmarks",
                self.landmarks,
                f"[episodes, steps, n, 2] = ({n_episodes}, {n_steps}, n, 2)",
                lambda shape: (
                    len(shape) == 4 and shape[:2] == (n_episodes, n_steps) and shape[3] == 2
                ),
            ),
        )
        object.__setattr__(
            self,
            "events",
            _check_named(
                "events",
                self.events,
                f"[episodes, agents] = ({n_episodes}, {len(roles)})",
                lambda shape: shape == (n_episodes, len(roles)),
            ),
        )
        diagonal = np.diagonal(self.adjacency, axis1=-2, axis2=-1)
        if diagonal.any():
            e, s, a = (int(i) for i in np.argwhere(diagonal)[0])
            raise MessageLogError(
                f"adjacency: agent {a} hears itself at episode {e}, step {s} "
                "(the diagonal must be False)"
            )
        leaked = self.filtered & self.adjacency.any(axis=-2)
        if leaked.any():
            e, s, a = (int(i) for i in np.argwhere(leaked)[0])
            raise MessageLogError(
                f"adjacency: agent {a} is filtered at episode {e}, step {s} but still has "
                "receivers (a suppressed sender's messages are not delivered)"
            )

    @property
    def n_episodes(self) -> int:
        return self.messages.shape[0]

    @property
    def n_steps(self) -> int:
        return self.messages.shape[1]

    @property
    def n_agents(self) -> int:
        return self.messages.shape[2]

    @property
    def message_dim(self) -> int:
        return self.messages.shape[3]

    def agents_with_role(self, role: str) -> list[int]:
        """Indices of the agents with this role, in agent order (empty if none has it)."""
        return [i for i, r in enumerate(self.roles) if r == role]

    def __eq__(self, other: object) -> bool:
        """Exact equality: same roles and metadata, arrays equal in shape, dtype and value."""
        if not isinstance(other, MessageLog):
            return NotImplemented
        for f in fields(self):
            mine, theirs = getattr(self, f.name), getattr(other, f.name)
            if isinstance(mine, np.ndarray):
                if not _same_array(mine, theirs):
                    return False
            elif f.name in ("landmarks", "events"):
                if mine.keys() != theirs.keys():
                    return False
                if not all(_same_array(mine[kind], theirs[kind]) for kind in mine):
                    return False
            elif mine != theirs:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]  # mutable-looking arrays: not hashable


def _same_array(mine: np.ndarray, theirs: np.ndarray) -> bool:
    return mine.dtype == theirs.dtype and np.array_equal(mine, theirs)


def _check_finite(name: str, value: np.ndarray) -> None:
    if not np.isfinite(value).all():
        bad = np.argwhere(~np.isfinite(value))[0]
        raise MessageLogError(
            f"{name}: {np.count_nonzero(~np.isfinite(value))} non-finite values "
            f"(first at index {tuple(int(i) for i in bad)})"
        )


def _check_named(
    what: str, arrays: object, expected: str, fits: Callable[[tuple[int, ...]], bool]
) -> Mapping[str, np.ndarray]:
    """Read-only {word: float32 view} whose shapes ``fits``, sorted by name (one order,
    one file); ``expected`` says the shape in an error."""
    if arrays is None:
        return MappingProxyType({})
    if not isinstance(arrays, Mapping):
        raise MessageLogError(
            f"{what}: expected a mapping name -> array {expected}, got {type(arrays).__name__}"
        )
    for name in arrays:
        if not isinstance(name, str) or not _ENTRY_WORD.fullmatch(name):
            raise MessageLogError(
                f"{what}: name {name!r} must be a non-empty word (letters, digits, _)"
            )
    checked = {}
    for key in sorted(arrays):
        value, name = arrays[key], f"{what}[{key!r}]"
        if not isinstance(value, np.ndarray):
            raise MessageLogError(
                f"{name}: expected a numpy array {expected} of float32, got {type(value).__name__}"
            )
        if not fits(value.shape):
            raise MessageLogError(f"{name}: expected shape {expected}, got {value.shape}")
        if value.dtype != np.float32:
            raise MessageLogError(f"{name}: expected dtype float32, got {value.dtype}")
        _check_finite(name, value)
        view = value.view()
        view.flags.writeable = False
        checked[key] = view
    return MappingProxyType(checked)


def _describe(value: object) -> str:
    if isinstance(value, np.ndarray):
        return f"shape {value.shape}"
    return type(value).__name__


def _check_roles(roles: object) -> tuple[str, ...]:
    if isinstance(roles, str) or not isinstance(roles, Sequence | np.ndarray):
        raise MessageLogError(
            f"roles: expected a sequence of role names, got {type(roles).__name__}"
        )
    out = tuple(roles.tolist() if isinstance(roles, np.ndarray) else roles)
    if not out:
        raise MessageLogError("roles: expected at least one agent, got an empty sequence")
    for i, role in enumerate(out):
        if not isinstance(role, str) or not role.strip():
            raise MessageLogError(f"roles: entry {i} must be a non-empty string, got {role!r}")
    return out


def _check_metadata(metadata: object) -> dict[str, Any]:
    if not isinstance(metadata, dict):
        raise MessageLogError(f"metadata: expected a dict, got {type(metadata).__name__}")
    missing = [key for key in REQUIRED_METADATA if key not in metadata]
    if missing:
        raise MessageLogError(
            f"metadata: missing required keys {missing} (need {list(REQUIRED_METADATA)})"
        )
    for key, types in REQUIRED_METADATA.items():
        value = metadata[key]
        if isinstance(value, bool) or not isinstance(value, types):
            expected = " or ".join(t.__name__ for t in types)
            raise MessageLogError(
                f"metadata: {key} must be {expected}, got {type(value).__name__} {value!r}"
            )
    try:
        text = metadata_json(metadata)
    except (TypeError, ValueError) as err:
        raise MessageLogError(f"metadata: not JSON-serialisable ({err})") from None
    return json.loads(text)


def metadata_json(metadata: dict[str, Any]) -> str:
    """Canonical JSON text of metadata (sorted keys, no NaN): equal dicts, equal bytes."""
    return json.dumps(metadata, sort_keys=True, allow_nan=False, separators=(",", ":"))


__all__ = [
    "ARRAY_FIELDS",
    "REQUIRED_METADATA",
    "MessageLog",
    "MessageLogError",
    "metadata_json",
]
