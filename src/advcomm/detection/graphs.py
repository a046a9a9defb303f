"""Temporal communication graphs: one small graph per causal window of message-log steps.

A window covers ``W`` consecutive steps of one episode. Its graph has one node per
(agent, step), ``A * W`` nodes, node ``step * A + agent`` (``step`` counted from the
window's first step), and two kinds of edges:

- communication edges: at each step, sender ``j`` -> receiver ``i`` wherever
  ``adjacency[..., step, i, j]`` is True (receiver x sender, as in
  :mod:`advcomm.comms.graph`); both directions appear only where the adjacency has both;
- temporal edges: ``(i, t) -> (i, t + 1)`` and ``(i, t + 1) -> (i, t)`` for every agent.

Node features are the message, optionally concatenated with its change since the
previous step (zero at the window's first step, so a window never looks outside itself).
Everything is vectorised over windows: a batch of thousands of windows is a handful of
tensor operations, not a Python loop.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import Tensor
from torch_geometric.data import Batch

from advcomm.messages.schema import MessageLog


def _as_tensor(value: Tensor | np.ndarray, name: str, dtype: torch.dtype) -> Tensor:
    if isinstance(value, np.ndarray):
        if not (value.flags.writeable and value.flags.c_contiguous):
            value = np.array(value)  # a MessageLog's arrays are read-only views
        value = torch.from_numpy(value)
    if not isinstance(value, Tensor):
        raise TypeError(f"{name}: expected a torch tensor or numpy array, got {type(value)}")
    if dtype == torch.bool:
        if value.dtype != torch.bool:
            raise ValueError(f"{name}: expected a bool tensor, got dtype {value.dtype}")
        return value
    if not value.is_floating_point():
        raise ValueError(f"{name}: expected a floating-point tensor, got dtype {value.dtype}")
    return value.to(dtype)


def check_windows(messages: Tensor, adjacency: Tensor, what: str = "windows") -> None:
    """Raise ValueError unless ``messages [N, W, A, D]`` and ``adjacency [N, W, A, A]`` agree."""
    if messages.ndim != 4:
        raise ValueError(
            f"messages: expected 4 dims [{what}, steps, agents, message_dim], "
            f"got shape {tuple(messages.shape)}"
        )
    n, w, a, _ = messages.shape
    if tuple(adjacency.shape) != (n, w, a, a):
        raise ValueError(
            f"adjacency: expected shape {(n, w, a, a)} [{what}, steps, receiver, sender] to "
            f"match messages {tuple(messages.shape)}, got {tuple(adjacency.shape)}"
        )


def node_features(messages: Tensor, use_delta: bool = False) -> Tensor:
    """``[N, W, A, D]`` messages -> ``[N, W, A, D or 2D]`` features (message, change)."""
    if not use_delta:
        return messages
    delta = torch.zeros_like(messages)
    delta[:, 1:] = messages[:, 1:] - messages[:, :-1]
    return torch.cat([messages, delta], dim=-1)


def temporal_edges(window: int, n_agents: int, device: torch.device | None = None) -> Tensor:
    """``[2, 2 * (W - 1) * A]`` edges ``(i, t) <-> (i, t + 1)`` of one window graph."""
    early = torch.arange((window - 1) * n_agents, device=device)  # node t * A + i, t < W - 1
    late = early + n_agents
    return torch.stack([torch.cat([early, late]), torch.cat([late, early])])


def window_graphs(messages: Tensor, adjacency: Tensor, use_delta: bool = False) -> Batch:
    """One temporal graph per window, batched as disjoint graphs.

    Args:
        messages: float ``[N, W, A, D]`` (torch or numpy).
        adjacency: bool ``[N, W, A (receiver), A (sender)]``; its diagonal is ignored.
        use_delta: append each message's change since the previous step (0 at step 0).

    Returns:
        A ``torch_geometric.data.Batch`` of ``N`` graphs with ``x [N * W * A, F]``,
        ``edge_index [2, E]`` (row 0 source, row 1 target; graph ``b`` owns nodes
        ``b * W * A ...``, node ``step * A + agent`` inside it; edges sorted by graph,
        communication edges before temporal ones), ``agent`` and ``step`` ``[N * W * A]``
        (long), and ``batch`` / ``ptr``. ``get_example`` / ``to_data_list`` work as for
        ``Batch.from_data_list``.
    """
    messages = _as_tensor(messages, "messages", torch.float32)
    adjacency = _as_tensor(adjacency, "adjacency", torch.bool).to(messages.device)
    check_windows(messages, adjacency)
    n, w, a, _ = messages.shape
    device = messages.device
    nodes = w * a

    x = node_features(messages, use_delta).reshape(n * nodes, -1)

    adjacency = adjacency & ~torch.eye(a, dtype=torch.bool, device=device)  # no self-hearing
    graph, step, receiver, sender = adjacency.nonzero(as_tuple=True)
    comm = torch.stack([step * a + sender, step * a + receiver]) + graph * nodes
    template = temporal_edges(w, a, device)
    offsets = torch.arange(n, device=device) * nodes
    temporal = (template.unsqueeze(1) + offsets.view(1, n, 1)).reshape(2, -1)
    per_graph = template.shape[1]
    edge_graph = torch.cat([graph, torch.arange(n, device=device).repeat_interleave(per_graph)])
    order = torch.argsort(edge_graph, stable=True)
    edge_index = torch.cat([comm, temporal], dim=1)[:, order]

    ptr = offsets.new_empty(n + 1)
    ptr[:-1] = offsets
    ptr[-1] = n * nodes
    edges_per_graph = adjacency.reshape(n, -1).sum(1) + per_graph
    edge_ptr = torch.zeros(n + 1, dtype=torch.long, device=device)
    edge_ptr[1:] = torch.cumsum(edges_per_graph, 0)

    local = torch.arange(nodes, device=device)
    batch = Batch(
        x=x,
        edge_index=edge_index,
        agent=(local % a).repeat(n),
        step=(local // a).repeat(n),
        batch=torch.arange(n, device=device).repeat_interleave(nodes),
        ptr=ptr,
    )
    zeros = torch.zeros(n, dtype=torch.long, device=device)
    batch._num_graphs = n
    batch._slice_dict = {"x": ptr, "edge_index": edge_ptr, "agent": ptr, "step": ptr}
    batch._inc_dict = {"x": zeros, "edge_index": offsets, "agent": zeros, "step": zeros}
    return batch


def sliding_windows(
    messages: Tensor | np.ndarray, adjacency: Tensor | np.ndarray, window: int
) -> tuple[Tensor, Tensor, Tensor]:
    """Every causal window of every episode.

    Args:
        messages: float ``[E, T, A, D]``; adjacency: bool ``[E, T, A, A]``.
        window: ``W``, 1 <= W <= T.

    Returns:
        ``msgs [E * (T - W + 1), W, A, D]`` (float32), ``adj [E * (T - W + 1), W, A, A]``,
        ``ends [E, T - W + 1]`` (long): the step each window ends at. Window
        ``e * (T - W + 1) + k`` covers steps ``k ... k + W - 1`` of episode ``e`` and ends at
        ``ends[e, k] = k + W - 1``: the window ending at ``t`` sees steps ``t - W + 1 ... t``.
    """
    messages = _as_tensor(messages, "messages", torch.float32)
    adjacency = _as_tensor(adjacency, "adjacency", torch.bool).to(messages.device)
    check_windows(messages, adjacency, what="episodes")
    n_episodes, n_steps = messages.shape[:2]
    if not 1 <= window <= n_steps:
        raise ValueError(f"window ({window}) must be between 1 and the number of steps ({n_steps})")
    count = n_steps - window + 1
    # unfold puts the window axis last: [E, count, A, D, W] -> [E, count, W, A, D].
    msgs = messages.unfold(1, window, 1).permute(0, 1, 4, 2, 3)
    adj = adjacency.unfold(1, window, 1).permute(0, 1, 4, 2, 3)
    msgs = msgs.reshape(n_episodes * count, window, *messages.shape[2:])
    adj = adj.reshape(n_episodes * count, window, *adjacency.shape[2:])
    ends = torch.arange(window - 1, n_steps, device=messages.device).expand(n_episodes, count)
    return msgs, adj, ends.clone()


def gather_windows(
    messages: Tensor, adjacency: Tensor, episodes: Tensor, ends: Tensor, window: int
) -> tuple[Tensor, Tensor]:
    """The windows ending at ``ends[k]`` of episode ``episodes[k]``.

    Returns ``[K, W, A, D]`` messages and ``[K, W, A, A]`` adjacency; copies only the
    requested windows (``sliding_windows`` materialises all of them).
    """
    steps = ends.view(-1, 1) - (window - 1) + torch.arange(window, device=ends.device)
    rows = episodes.view(-1, 1)
    return messages[rows, steps], adjacency[rows, steps]


def log_windows(log: MessageLog, window: int) -> tuple[Tensor, Tensor, Tensor]:
    """:func:`sliding_windows` of a :class:`MessageLog`'s messages and adjacency."""
    return sliding_windows(log.messages, log.adjacency, window)


def log_window_graphs(log: MessageLog, window: int, use_delta: bool = False) -> Batch:
    """Every causal window of a log as one batch (row-major over episodes, then end steps)."""
    msgs, adj, _ = log_windows(log, window)
    return window_graphs(msgs, adj, use_delta=use_delta)


__all__ = [
    "check_windows",
    "gather_windows",
    "log_window_graphs",
    "log_windows",
    "node_features",
    "sliding_windows",
    "temporal_edges",
    "window_graphs",
]
