"""Temporal window graphs: nodes, temporal and communication edges, features, causality."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch_geometric.data import Batch, Data

from advcomm.detection import log_window_graphs, log_windows, sliding_windows, window_graphs
from advcomm.messages.schema import MessageLog


def edge_set(edge_index: torch.Tensor) -> set[tuple[int, int]]:
    return {(int(s), int(t)) for s, t in edge_index.T.tolist()}


def random_windows(n=4, w=5, a=3, d=2, seed=0):
    generator = torch.Generator().manual_seed(seed)
    messages = torch.randn(n, w, a, d, generator=generator)
    adjacency = torch.rand(n, w, a, a, generator=generator) > 0.5
    adjacency &= ~torch.eye(a, dtype=torch.bool)
    return messages, adjacency


def expected_edges(adjacency: torch.Tensor) -> set[tuple[int, int]]:
    """One window's edges by brute force: node = step * A + agent."""
    w, a = adjacency.shape[0], adjacency.shape[1]
    edges = set()
    for t in range(w):
        for i in range(a):  # receiver
            for j in range(a):  # sender
                if i != j and adjacency[t, i, j]:
                    edges.add((t * a + j, t * a + i))
    for t in range(w - 1):
        for i in range(a):
            edges.add((t * a + i, (t + 1) * a + i))
            edges.add(((t + 1) * a + i, t * a + i))
    return edges


def test_node_count_and_features():
    messages, adjacency = random_windows(n=4, w=5, a=3, d=2)
    batch = window_graphs(messages, adjacency)
    assert isinstance(batch, Batch)
    assert batch.num_graphs == 4
    assert batch.num_nodes == 4 * 5 * 3
    assert batch.x.shape == (60, 2)
    # node b * W * A + step * A + agent carries messages[b, step, agent]
    assert torch.equal(batch.x.view(4, 5, 3, 2), messages)
    assert torch.equal(batch.agent.view(4, 5, 3), torch.arange(3).expand(4, 5, 3))
    assert torch.equal(batch.step.view(4, 5, 3), torch.arange(5).view(5, 1).expand(4, 5, 3))
    assert torch.equal(batch.batch, torch.arange(4).repeat_interleave(15))
    assert batch.ptr.tolist() == [0, 15, 30, 45, 60]


def test_delta_features():
    messages, adjacency = random_windows(n=2, w=4, a=3, d=2)
    x = window_graphs(messages, adjacency, use_delta=True).x.view(2, 4, 3, 4)
    assert torch.equal(x[..., :2], messages)
    assert torch.equal(x[:, 0, :, 2:], torch.zeros(2, 3, 2))  # no change at the first step
    assert torch.allclose(x[:, 1:, :, 2:], messages[:, 1:] - messages[:, :-1])


def test_temporal_edges_only_without_communication():
    messages = torch.zeros(1, 4, 2, 3)
    adjacency = torch.zeros(1, 4, 2, 2, dtype=torch.bool)
    batch = window_graphs(messages, adjacency)
    assert batch.edge_index.shape[1] == 2 * 3 * 2
    assert edge_set(batch.edge_index) == {
        (0, 2), (2, 0), (1, 3), (3, 1), (2, 4), (4, 2), (3, 5), (5, 3), (4, 6), (6, 4),
        (5, 7), (7, 5),
    }  # fmt: skip


def test_hand_made_communication_edges():
    # W = 3, A = 3. Step 0: agent 1 hears 0 (one direction only). Step 1: nobody.
    # Step 2: 0 and 2 hear each other. Node = step * 3 + agent.
    adjacency = torch.zeros(1, 3, 3, 3, dtype=torch.bool)
    adjacency[0, 0, 1, 0] = True
    adjacency[0, 2, 0, 2] = adjacency[0, 2, 2, 0] = True
    batch = window_graphs(torch.zeros(1, 3, 3, 1), adjacency)
    temporal = {(t * 3 + i, (t + 1) * 3 + i) for t in range(2) for i in range(3)}
    temporal |= {(b, a) for a, b in temporal}
    comm = {(0, 1), (8, 6), (6, 8)}  # sender -> receiver
    assert edge_set(batch.edge_index) == temporal | comm
    assert batch.edge_index.shape[1] == len(temporal | comm)  # no duplicates


def test_matches_brute_force_and_from_data_list():
    messages, adjacency = random_windows(n=5, w=4, a=4, d=3, seed=1)
    batch = window_graphs(messages, adjacency)
    nodes = 4 * 4
    reference = Batch.from_data_list(
        [
            Data(
                x=messages[b].reshape(nodes, -1),
                edge_index=torch.tensor(sorted(expected_edges(adjacency[b]))).T,
            )
            for b in range(5)
        ]
    )
    assert edge_set(batch.edge_index) == edge_set(reference.edge_index)
    assert torch.equal(batch.x, reference.x)
    for b in range(5):
        example = batch.get_example(b)
        assert example.num_nodes == nodes
        assert edge_set(example.edge_index) == expected_edges(adjacency[b])
        assert torch.equal(example.x, messages[b].reshape(nodes, -1))
    assert len(batch.to_data_list()) == 5


def test_diagonal_is_ignored():
    messages, adjacency = random_windows(n=2, w=3, a=3, d=1)
    with_loops = adjacency | torch.eye(3, dtype=torch.bool)
    assert torch.equal(
        window_graphs(messages, with_loops).edge_index,
        window_graphs(messages, adjacency).edge_index,
    )


def test_numpy_input_and_shape_errors():
    messages, adjacency = random_windows()
    from_numpy = window_graphs(messages.numpy(), adjacency.numpy())
    assert torch.equal(from_numpy.edge_index, window_graphs(messages, adjacency).edge_index)
    with pytest.raises(ValueError, match="adjacency: expected shape"):
        window_graphs(messages, adjacency[:, :, :2])
    with pytest.raises(ValueError, match="bool"):
        window_graphs(messages, adjacency.float())
    with pytest.raises(ValueError, match="4 dims"):
        window_graphs(messages[0], adjacency[0])


def test_sliding_windows_are_causal_slices():
    e, t, a, d, w = 2, 7, 3, 2, 3
    messages, adjacency = random_windows(n=e, w=t, a=a, d=d, seed=2)
    msgs, adj, ends = sliding_windows(messages, adjacency, w)
    assert msgs.shape == (e * (t - w + 1), w, a, d)
    assert adj.shape == (e * (t - w + 1), w, a, a)
    assert ends.tolist() == [list(range(w - 1, t))] * e
    for episode in range(e):
        for k, end in enumerate(ends[episode].tolist()):
            row = episode * (t - w + 1) + k
            assert torch.equal(msgs[row], messages[episode, end - w + 1 : end + 1])
            assert torch.equal(adj[row], adjacency[episode, end - w + 1 : end + 1])
    with pytest.raises(ValueError, match="window"):
        sliding_windows(messages, adjacency, t + 1)


def test_window_ending_at_t_ignores_later_messages():
    e, t, a, d, w = 2, 12, 3, 2, 4
    messages, adjacency = random_windows(n=e, w=t, a=a, d=d, seed=3)
    cut = 7
    changed = messages.clone()
    changed[:, cut + 1 :] = torch.randn_like(changed[:, cut + 1 :]) * 100
    changed_adj = adjacency.clone()
    changed_adj[:, cut + 1 :] = ~changed_adj[:, cut + 1 :]
    before = sliding_windows(messages, adjacency, w)
    after = sliding_windows(changed, changed_adj, w)
    keep = (before[2] <= cut).reshape(-1)
    assert torch.equal(before[0][keep], after[0][keep])
    assert not torch.equal(before[0][~keep], after[0][~keep])
    graphs_before = window_graphs(before[0][keep], before[1][keep], use_delta=True)
    graphs_after = window_graphs(after[0][keep], after[1][keep], use_delta=True)
    assert torch.equal(graphs_before.x, graphs_after.x)
    assert torch.equal(graphs_before.edge_index, graphs_after.edge_index)


def test_log_helpers():
    messages, adjacency = random_windows(n=2, w=6, a=3, d=2, seed=4)
    zeros = np.zeros((2, 6, 3), dtype=np.float32)
    log = MessageLog(
        messages=messages.numpy(),
        positions=np.zeros((2, 6, 3, 2), dtype=np.float32),
        adjacency=adjacency.numpy(),
        roles=("cooperative",) * 3,
        task_rewards=zeros,
        train_rewards=zeros,
        metadata={"scenario": "s", "policy": "p", "seed": 0, "params_hash": "h", "agent_type": "c"},
    )
    msgs, adj, ends = log_windows(log, 3)
    ref = sliding_windows(messages, adjacency, 3)
    assert torch.equal(msgs, ref[0]) and torch.equal(adj, ref[1]) and torch.equal(ends, ref[2])
    batch = log_window_graphs(log, 3, use_delta=True)
    assert batch.num_graphs == 2 * 4 and batch.x.shape == (8 * 9, 4)
