"""DOMINANT's fast scoring path gives the scores of the message-passing one it replaced.

``reference_dominant_scores`` is the scoring code from before the fast path: one ``Batch`` of
window graphs, a sparse CSR ``adj_t`` through the backbone's own ``GCNConv`` layers, the
structure rebuilt from ``edge_index``. It is frozen here, apart from the package's
scoring code (only ``window_graphs`` and ``gcn_adjacency``, which training still uses
unchanged, are shared; ``test_detection_graphs.py`` checks them), so the fast path stays
checked against the numbers the old one gave.
"""

from __future__ import annotations

import pytest
import torch
from pygod.nn.functional import double_recon_loss
from torch import Tensor
from torch_geometric.nn import GCN

from advcomm.comms import comms_adjacency
from advcomm.detection import make_detector, window_graphs
from advcomm.detection.base import TemporalDetector
from advcomm.detection.dominant import DominantDetector
from advcomm.detection.gcn_blocks import check_plain_gcn, gcn_adjacency

W, A, D = 10, 6, 32  # the default detector's window and the benchmark's team / message size
RTOL, ATOL = 1e-5, 1e-6


def reference_dense_structure(edge_index: Tensor, n_graphs: int, nodes: int) -> Tensor:
    s = torch.zeros(n_graphs, nodes, nodes, device=edge_index.device)
    graph = edge_index[0] // nodes
    s[graph, edge_index[0] % nodes, edge_index[1] % nodes] = 1.0
    return s


@torch.no_grad()
def reference_dominant_scores(
    detector: DominantDetector, messages: Tensor, adjacency: Tensor
) -> Tensor:
    """``[N, A]`` scores as ``DominantDetector.score_windows`` computed them before."""
    model = detector.model_.eval()
    n, w, a, _ = messages.shape
    graphs = window_graphs(messages, adjacency, use_delta=detector.use_delta)
    x = (graphs.x - detector.feature_mean_) / detector.feature_std_
    adj_t = gcn_adjacency(graphs.edge_index, graphs.num_nodes, True)
    nodes = x.shape[0] // n
    emb = model.shared_encoder(x, adj_t)
    x_ = model.attr_decoder(emb, adj_t)
    h = model.struct_decoder.nn(emb, adj_t).view(n, nodes, -1)
    s_ = h @ h.transpose(1, 2)
    if model.struct_decoder.sigmoid_s:
        s_ = torch.sigmoid(s_)
    s = reference_dense_structure(graphs.edge_index, n, nodes)
    scores = double_recon_loss(
        x, x_, s.view(-1, nodes), s_.reshape(-1, nodes), weight=detector.weight
    )
    return scores.view(n, w, a).mean(1)


def windows(n: int, window: int, n_agents: int, seed: int) -> tuple[Tensor, Tensor]:
    """Random messages; adjacency from random positions, plus one-way edges, self-hearing
    entries (ignored) and a deaf, mute agent, so every kind of structure is exercised."""
    generator = torch.Generator().manual_seed(seed)
    messages = torch.randn(n, window, n_agents, D, generator=generator) * 2 + 0.5
    pos = torch.rand(n, window, n_agents, 2, generator=generator) * 2 - 1
    adjacency = comms_adjacency(pos, 0.9)
    adjacency ^= torch.rand(adjacency.shape, generator=generator) < 0.1
    adjacency[:, :, -1, :] = False
    adjacency[:, :, :, -1] = False
    return messages, adjacency


def fitted_dominant(**params) -> DominantDetector:
    params = {"window": W, "use_delta": True, "epochs": 2, **params}
    train = windows(3, params["window"] + 12, A, seed=0)
    return make_detector("dominant", **params).fit(*train, seed=1)


CASES = {
    "default": {},
    "no_delta": {"use_delta": False},
    "sigmoid_s": {"sigmoid_s": True, "weight": 0.8},
    "two_layers": {"num_layers": 2, "hid_dim": 16},
    "odd_layers": {"num_layers": 5, "hid_dim": 16},
    "deep_decoders": {"num_layers": 6, "hid_dim": 16},
    "one_step": {"window": 1},
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_dominant_scores_match_the_reference(case):
    params = CASES[case]
    window = params.get("window", W)
    detector = fitted_dominant(**params)
    messages, adjacency = windows(60, window, A, seed=2)
    expected = reference_dominant_scores(detector, messages, adjacency)
    torch.testing.assert_close(
        detector.score_windows(messages, adjacency), expected, rtol=RTOL, atol=ATOL
    )


def test_dominant_scores_match_for_another_team_size():
    detector = fitted_dominant()
    messages, adjacency = windows(7, W, 4, seed=3)
    expected = reference_dominant_scores(detector, messages, adjacency)
    torch.testing.assert_close(
        detector.score_windows(messages, adjacency), expected, rtol=RTOL, atol=ATOL
    )


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_dominant_scores_match_on_cuda(tmp_path):
    detector = fitted_dominant()
    detector.save(tmp_path / "dominant.pt")
    on_cuda = TemporalDetector.load(tmp_path / "dominant.pt", device="cuda")
    messages, adjacency = windows(60, W, A, seed=2)
    expected = reference_dominant_scores(detector, messages, adjacency)
    torch.testing.assert_close(
        on_cuda.score_windows(messages, adjacency), expected, rtol=RTOL, atol=ATOL
    )


def test_a_gcn_the_fast_path_cannot_reproduce_is_refused():
    check_plain_gcn(GCN(4, 8, num_layers=2, normalize=False))
    for gcn in (
        GCN(4, 8, num_layers=2, normalize=False, norm="batch_norm"),
        GCN(4, 8, num_layers=2, normalize=False, jk="cat"),
        GCN(4, 8, num_layers=2, normalize=False, act="tanh"),
        GCN(4, 8, num_layers=2),  # GCNConv normalising by itself
    ):
        with pytest.raises(TypeError, match="plain ReLU GCN"):
            check_plain_gcn(gcn)
