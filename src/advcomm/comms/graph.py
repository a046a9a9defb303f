"""The communication graph in plain torch (``radius_graph`` would need torch-cluster).

Convention: ``adj[..., i, j]`` is True iff receiver ``i`` hears sender ``j`` — row ``i``
lists what agent ``i`` aggregates, so the summed messages are ``adj.float() @ messages``.
"""

from __future__ import annotations

import torch
from torch import Tensor


def comms_adjacency(pos: Tensor, comms_range: float, sender_mask: Tensor | None = None) -> Tensor:
    """Who receives whose message, per environment (and per step, for any leading dims).

    Args:
        pos: agent positions, ``[..., n_agents, 2]``.
        comms_range: receiver ``i`` hears sender ``j`` iff ``||p_i - p_j|| < comms_range``.
        sender_mask: ``[..., n_agents]`` bool (broadcastable to ``pos.shape[:-1]``), True where
            the sender may transmit. A masked (suppressed) sender's outgoing edges are
            dropped, but it still receives. ``None`` lets everyone transmit.

    Returns:
        bool ``[..., n_agents (receiver i), n_agents (sender j)]``, never with self-loops.
    """
    if not comms_range > 0:
        raise ValueError(f"comms_range must be positive, got {comms_range!r}")
    if pos.ndim < 2 or pos.shape[-1] != 2:
        raise ValueError(f"pos must have shape [..., n_agents, 2], got {tuple(pos.shape)}")
    # Differences, not torch.cdist: cdist's matmul path is imprecise near the boundary.
    distance = torch.linalg.vector_norm(pos.unsqueeze(-2) - pos.unsqueeze(-3), dim=-1)
    n_agents = pos.shape[-2]
    adj = (distance < comms_range) & ~torch.eye(n_agents, dtype=torch.bool, device=pos.device)
    if sender_mask is not None:
        if sender_mask.dtype != torch.bool:
            raise ValueError(f"sender_mask must be a bool tensor, got dtype {sender_mask.dtype}")
        try:
            allowed = torch.broadcast_to(sender_mask, pos.shape[:-1])
        except RuntimeError:
            raise ValueError(
                f"sender_mask of shape {tuple(sender_mask.shape)} does not broadcast to "
                f"the agents' shape {tuple(pos.shape[:-1])}"
            ) from None
        adj = adj & allowed.unsqueeze(-2)  # column j = sender j, for every receiver
    return adj


def edge_index_from_adjacency(adj: Tensor) -> tuple[Tensor, Tensor]:
    """Flatten adjacency matrices into one torch_geometric graph of disjoint copies.

    Args:
        adj: bool ``[..., n, n]`` as returned by :func:`comms_adjacency` (receiver, sender).
            Leading dims are flattened row-major into ``B`` graphs; graph ``b`` owns nodes
            ``b * n ... b * n + n - 1``.

    Returns:
        ``edge_index`` ``[2, E]`` (long): row 0 the source (sender) node, row 1 the target
        (receiver) node — torch_geometric's default ``flow="source_to_target"``, so in a
        ``MessagePassing`` layer ``x_j`` is the sender's feature and messages aggregate at
        the receiver. ``batch`` ``[B * n]`` (long): the graph of each node.
    """
    if adj.ndim < 2 or adj.shape[-1] != adj.shape[-2]:
        raise ValueError(f"adj must have shape [..., n, n], got {tuple(adj.shape)}")
    if adj.dtype != torch.bool:
        raise ValueError(f"adj must be a bool tensor, got dtype {adj.dtype}")
    n = adj.shape[-1]
    flat = adj.reshape(-1, n, n)
    graph, receiver, sender = flat.nonzero(as_tuple=True)
    edge_index = torch.stack([graph * n + sender, graph * n + receiver])
    batch = torch.arange(flat.shape[0], device=adj.device).repeat_interleave(n)
    return edge_index, batch
