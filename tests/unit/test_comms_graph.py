"""The communication graph against a brute-force loop, masks, and the edge_index layout."""

from __future__ import annotations

import itertools
import math

import pytest
import torch
from torch_geometric.utils import to_dense_adj

from advcomm.comms import comms_adjacency, edge_index_from_adjacency

RANGE = 0.35


def brute_force(pos: torch.Tensor, comms_range: float, sender_mask=None) -> torch.Tensor:
    """adj[..., i, j] by looping over every batch index and agent pair."""
    n = pos.shape[-2]
    adj = torch.zeros(*pos.shape[:-1], n, dtype=torch.bool)
    for index in itertools.product(*(range(size) for size in pos.shape[:-2])):
        for i, j in itertools.product(range(n), range(n)):
            allowed = True if sender_mask is None else bool(sender_mask[index][j])
            near = math.dist(pos[index][i].tolist(), pos[index][j].tolist()) < comms_range
            adj[index][i, j] = i != j and near and allowed
    return adj


@pytest.mark.parametrize("batch_shape", [(), (3,), (4, 6), (2, 3, 2)])
def test_matches_brute_force(batch_shape):
    generator = torch.Generator().manual_seed(len(batch_shape))
    pos = torch.rand(*batch_shape, 6, 2, generator=generator) * 2 - 1
    adj = comms_adjacency(pos, RANGE)
    assert adj.dtype == torch.bool
    assert adj.shape == (*batch_shape, 6, 6)
    assert torch.equal(adj, brute_force(pos, RANGE))
    assert adj.any() and not adj.all()  # the draw really tests both outcomes


def test_symmetric_and_no_self_loops():
    pos = torch.rand(8, 5, 2, generator=torch.Generator().manual_seed(1))
    adj = comms_adjacency(pos, 10.0)  # everyone in range of everyone
    assert not adj.diagonal(dim1=-2, dim2=-1).any()
    assert torch.equal(adj, ~torch.eye(5, dtype=torch.bool).expand(8, 5, 5))
    assert torch.equal(comms_adjacency(pos, RANGE), comms_adjacency(pos, RANGE).mT)


def test_sender_mask_silences_outgoing_edges_only():
    pos = torch.zeros(2, 4, 2)  # all agents at one point: all pairs in range
    mask = torch.tensor([[True, True, False, True], [True, True, True, True]])
    adj = comms_adjacency(pos, RANGE, sender_mask=mask)
    assert not adj[0, :, 2].any()  # nobody hears agent 2 in env 0 ...
    assert adj[0, 2, [0, 1, 3]].all()  # ... but agent 2 still hears everyone
    assert torch.equal(adj[1], comms_adjacency(pos[1], RANGE))  # env 1 unmasked
    random_pos = torch.rand(3, 5, 6, 2, generator=torch.Generator().manual_seed(2))
    random_mask = torch.rand(3, 5, 6, generator=torch.Generator().manual_seed(3)) < 0.5
    assert torch.equal(
        comms_adjacency(random_pos, 0.6, random_mask), brute_force(random_pos, 0.6, random_mask)
    )


def test_sender_mask_broadcasts():
    pos = torch.zeros(3, 4, 2)
    mask = torch.tensor([True, False, True, True])  # same suppression in every env
    adj = comms_adjacency(pos, RANGE, sender_mask=mask)
    assert not adj[..., 1].any() and adj[:, 1, [0, 2, 3]].all()


@pytest.mark.parametrize("bad_range", [0.0, -1.0, float("nan")])
def test_rejects_non_positive_range(bad_range):
    with pytest.raises(ValueError, match=f"comms_range must be positive, got {bad_range}"):
        comms_adjacency(torch.zeros(2, 3, 2), bad_range)


def test_rejects_bad_shapes_and_masks():
    with pytest.raises(ValueError, match=r"\[\.\.\., n_agents, 2\], got \(2, 3, 3\)"):
        comms_adjacency(torch.zeros(2, 3, 3), RANGE)
    with pytest.raises(ValueError, match="does not broadcast"):
        comms_adjacency(torch.zeros(2, 3, 2), RANGE, sender_mask=torch.ones(2, 4, dtype=bool))
    with pytest.raises(ValueError, match="bool tensor"):
        comms_adjacency(torch.zeros(2, 3, 2), RANGE, sender_mask=torch.ones(2, 3))


def test_edge_index_layout_and_round_trip():
    pos = torch.rand(4, 3, 5, 2, generator=torch.Generator().manual_seed(4))
    adj = comms_adjacency(pos, 0.5)
    edge_index, batch = edge_index_from_adjacency(adj)
    flat = adj.reshape(-1, 5, 5)
    assert edge_index.shape == (2, int(adj.sum()))
    assert torch.equal(batch, torch.arange(12).repeat_interleave(5))
    # torch_geometric's dense adjacency is [graph, source, target]: ours transposed.
    assert torch.equal(to_dense_adj(edge_index, batch, max_num_nodes=5).bool().mT, flat)
    # every edge stays inside its graph and goes from sender (row 0) to receiver (row 1)
    source, target = edge_index
    assert torch.equal(batch[source], batch[target])
    assert flat[batch[source], target % 5, source % 5].all()


def test_edge_index_sum_aggregation_matches_dense():
    adj = comms_adjacency(torch.rand(6, 5, 2, generator=torch.Generator().manual_seed(5)), 0.6)
    messages = torch.randn(6, 5, 3, generator=torch.Generator().manual_seed(6))
    edge_index, _ = edge_index_from_adjacency(adj)
    x = messages.reshape(-1, 3)
    received = torch.zeros_like(x).index_add_(0, edge_index[1], x[edge_index[0]])
    torch.testing.assert_close(received.reshape(6, 5, 3), adj.float() @ messages)


def test_edge_index_rejects_bad_input():
    with pytest.raises(ValueError, match=r"\[\.\.\., n, n\], got \(2, 3, 4\)"):
        edge_index_from_adjacency(torch.zeros(2, 3, 4, dtype=torch.bool))
    with pytest.raises(ValueError, match="bool tensor"):
        edge_index_from_adjacency(torch.zeros(2, 3, 3))
