"""GCN propagation on the window graphs without ``torch_geometric``'s scatter.

A window graph (:mod:`advcomm.detection.graphs`) joins agents within a step and one agent
to itself one step apart, so its adjacency is ``W`` blocks of ``A x A`` plus temporal
off-diagonals. The GNN detectors train through ``torch_geometric`` layers given the
normalised adjacency as one sparse ``adj_t`` (:func:`gcn_adjacency`), and DOMINANT's
online scoring propagates through the blocks themselves (:class:`BlockAdjacency`,
:func:`gcn_forward`): the filter scores every environment's window at every step, and
building a ``Batch`` and a sparse matrix per step cost more than the layers' products.
Structure-reconstruction targets are per-graph dense ``[B, n, n]`` blocks, never one
matrix over the whole batch, so memory and time grow linearly in the batch.
"""

from __future__ import annotations

import functools
import warnings

import torch
import torch.nn.functional as F
from torch import Tensor, nn
from torch_geometric.nn import GCN, GCNConv


def dense_structure(edge_index: Tensor, n_graphs: int, nodes: int) -> Tensor:
    """Per-graph dense adjacency ``[B, n, n]`` of equal-size disjoint graphs.

    ``s[b, u, v] = 1`` iff the batch has an edge ``u -> v`` inside graph ``b`` (row = source,
    as ``to_dense_adj``), built directly from ``edge_index`` without the global matrix.
    """
    s = torch.zeros(n_graphs, nodes, nodes, device=edge_index.device)
    graph = edge_index[0] // nodes
    s[graph, edge_index[0] % nodes, edge_index[1] % nodes] = 1.0
    return s


def subtract_structure(s_: Tensor, edges: Tensor) -> Tensor:
    """``s_ - dense_structure(...)`` in place, for ``s_ [N, W*A, W*A]`` of the windows whose
    edges (no self loops) are ``edges [N, W, receiver, sender]``."""
    n, window, n_agents, _ = edges.shape
    blocks = s_.view(n, window, n_agents, window, n_agents)  # [source step, agent, target ...]
    blocks.diagonal(0, 1, 3).sub_(edges.permute(0, 3, 2, 1))  # [N, sender, receiver, step]
    if window > 1:
        blocks[:, :-1, :, 1:].diagonal(0, 1, 3).diagonal(0, 1, 2).sub_(1.0)  # (i, t) -> (i, t+1)
        blocks[:, 1:, :, :-1].diagonal(0, 1, 3).diagonal(0, 1, 2).sub_(1.0)
    return s_


def gcn_adjacency(edge_index: Tensor, num_nodes: int, self_loops: bool = True) -> Tensor:
    """GCN's normalised adjacency ``D^-1/2 (A + I) D^-1/2`` as a sparse CSR ``adj_t``.

    The same weights as ``torch_geometric``'s ``gcn_norm`` (degree = in-degree, self loops
    optional), laid out as ``adj_t[target, source]``: a ``GCNConv(normalize=False)`` given
    it as ``edge_index`` aggregates with one sparse matrix product per layer instead of
    renormalising and scattering edge by edge. Assumes no duplicate edges and no self
    loops in ``edge_index`` (true of :func:`window_graphs`).
    """
    source, target = edge_index[0], edge_index[1]
    if self_loops:
        loop = torch.arange(num_nodes, device=edge_index.device)
        source, target = torch.cat([source, loop]), torch.cat([target, loop])
    degree = torch.bincount(target, minlength=num_nodes).float()
    inv_sqrt = degree.pow(-0.5).masked_fill(degree == 0, 0.0)
    weight = inv_sqrt[source] * inv_sqrt[target]
    order = torch.argsort(target * num_nodes + source)
    crow = torch.zeros(num_nodes + 1, dtype=torch.long, device=edge_index.device)
    crow[1:] = torch.cumsum(torch.bincount(target, minlength=num_nodes), 0)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Sparse CSR tensor support is in beta")
        return torch.sparse_csr_tensor(
            crow,
            source[order],
            weight[order],
            size=(num_nodes, num_nodes),
            check_invariants=False,  # valid by construction; opting out silences a warning
        )


class BlockAdjacency:
    """:func:`gcn_adjacency`'s weights (with self loops) for windows ``[N, W, A, A]``, in blocks.

    A window graph's edges join agents within a step or one agent to itself one step
    apart, so its ``A * W``-node adjacency is ``W`` blocks of ``A x A`` (communication and
    self loops, ``within``) plus the temporal off-diagonals (``across``). Propagating
    through the blocks is a batched ``A x A`` product and two shifted multiply-adds,
    cheaper than a sparse product over the batch or a dense ``[N, A*W, A*W]`` one.
    """

    def __init__(self, adjacency: Tensor) -> None:
        window, n_agents = adjacency.shape[1], adjacency.shape[-1]
        edges = adjacency.float()  # [N, W, receiver, sender]
        edges.diagonal(0, -2, -1).zero_()  # no self-hearing
        degree = edges.sum(-1) + temporal_degree(window, adjacency.device)  # >= 1
        inv_sqrt = degree.pow_(-0.5)
        self.edges = edges
        eye = torch.eye(n_agents, device=adjacency.device)
        self.within = (inv_sqrt.unsqueeze(-1) * inv_sqrt.unsqueeze(-2)) * (edges + eye)
        self.across = (inv_sqrt[:, 1:] * inv_sqrt[:, :-1]).unsqueeze(-1)  # [N, W-1, A, 1]

    def propagate(self, h: Tensor) -> Tensor:
        """``adj_t @ h`` for node features ``h [N * W * A, F]`` (node order as in a batch)."""
        n, window, n_agents, _ = self.within.shape
        blocks = h.view(n, window, n_agents, -1)
        out = torch.bmm(self.within.view(n * window, n_agents, n_agents), blocks.flatten(0, 1))
        out = out.view_as(blocks)
        if window > 1:
            out[:, 1:].addcmul_(self.across, blocks[:, :-1])
            out[:, :-1].addcmul_(self.across, blocks[:, 1:])
        return out.view_as(h)


@functools.cache
def temporal_degree(window: int, device: torch.device) -> Tensor:
    """``[W, 1]``: a node's self loop plus its temporal edges (1 at the ends, 2 between)."""
    degree = torch.full((window, 1), 3.0, device=device)
    degree[0] -= 1.0
    degree[-1] -= 1.0
    return degree


def check_plain_gcn(gcn: nn.Module) -> None:
    """Raise TypeError unless ``gcn`` is a GCN that :func:`gcn_forward` reproduces."""
    plain = (
        isinstance(gcn, GCN)
        and gcn.jk_mode is None
        and not hasattr(gcn, "lin")
        and (gcn.act is F.relu or isinstance(gcn.act, nn.ReLU))
        and all(isinstance(norm, nn.Identity) for norm in gcn.norms)
        and all(isinstance(conv, GCNConv) and not conv.normalize for conv in gcn.convs)
    )
    if not plain:
        raise TypeError(f"not a plain ReLU GCN of GCNConv(normalize=False) layers: {gcn}")


def gcn_forward(gcn: GCN, propagated: Tensor, blocks: BlockAdjacency) -> Tensor:
    """``gcn(x, adj_t)`` in eval mode, given ``propagated = blocks.propagate(x)``.

    Each layer is ``(adj_t @ x) W + b``, equal to PyG's ``adj_t @ (x W) + b`` up to
    rounding, so GCNs reading the same input share its propagation and the bias comes
    with the matrix product. ``BasicGNN.forward`` as PyGOD builds it (no norm layers, no
    jumping knowledge, ReLU between layers, dropout off in eval); no grad (ReLU in place).
    """
    x = propagated
    for i, conv in enumerate(gcn.convs):
        if i:
            x = blocks.propagate(x)
        x = F.linear(x, conv.lin.weight, conv.bias)
        if i < gcn.num_layers - 1:
            x.relu_()
    return x
