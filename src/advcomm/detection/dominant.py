"""DOMINANT: ``weight * ||x - x'|| + (1 - weight) * ||s - s'||`` per node (row of its graph),
the default detector. It also scores without building graphs (:meth:`_score`, through
:mod:`advcomm.detection.gcn_blocks`), equal to the ``Batch`` path up to float rounding
(``tests/unit/test_detection_speed_equivalence.py``); training keeps the ``Batch`` path."""

from __future__ import annotations

from typing import Any

import torch
from pygod.nn import DOMINANTBase
from pygod.nn.functional import double_recon_loss
from torch import Tensor, nn
from torch_geometric.data import Batch

from advcomm.detection.base import check_float
from advcomm.detection.gcn_blocks import (
    BlockAdjacency,
    check_plain_gcn,
    dense_structure,
    gcn_forward,
    subtract_structure,
)
from advcomm.detection.gnn import GraphDetector
from advcomm.detection.graphs import node_features


class DominantDetector(GraphDetector):
    """DOMINANT (``pygod.nn.DOMINANTBase``): GCN autoencoder of attributes and structure.

    Args (besides :class:`GraphDetector`'s): ``weight`` between attribute (``weight``) and
    structure (``1 - weight``) reconstruction error; ``sigmoid_s`` squashes the
    reconstructed structure. ``num_layers`` (default 4, >= 2) splits into encoder/decoders.
    """

    name = "dominant"

    def __init__(self, *, weight: float = 0.5, sigmoid_s: bool = False, **params: Any) -> None:
        super().__init__(**params)
        if self.num_layers < 2:
            raise ValueError(f"num_layers must be >= 2 for DOMINANT, got {self.num_layers}")
        self.weight = check_float("weight", weight, 0.0, strict=False)
        if self.weight > 1:
            raise ValueError(f"weight must be between 0 and 1, got {weight!r}")
        if not isinstance(sigmoid_s, bool):
            raise ValueError(f"sigmoid_s must be a bool, got {sigmoid_s!r}")
        self.sigmoid_s = sigmoid_s

    def _build_model(self) -> nn.Module:
        return DOMINANTBase(
            in_dim=self.in_dim,
            hid_dim=self.hid_dim,
            num_layers=self.num_layers,
            dropout=self.dropout,
            sigmoid_s=self.sigmoid_s,
            normalize=False,  # GCN layers get the normalised adj_t (gcn_adjacency)
        )

    def _prepare_model(self) -> None:
        model: DOMINANTBase = self.model_
        for gcn in (model.shared_encoder, model.attr_decoder, model.struct_decoder.nn):
            check_plain_gcn(gcn)

    def _score(self, messages: Tensor, adjacency: Tensor) -> Tensor:
        """:meth:`_node_scores` without building graphs: node features ``[N * W * A, F]``
        through :class:`BlockAdjacency`, the structure error against the windows' edges."""
        model: DOMINANTBase = self.model_
        n, w, a, _ = messages.shape
        x = node_features(messages, self.use_delta).view(n * w * a, -1) - self.feature_mean_
        x.div_(self.feature_std_)
        blocks = BlockAdjacency(adjacency)
        emb = gcn_forward(model.shared_encoder, blocks.propagate(x), blocks)
        shared = blocks.propagate(emb)  # both decoders start by propagating emb
        x_ = gcn_forward(model.attr_decoder, shared, blocks)
        h = gcn_forward(model.struct_decoder.nn, shared, blocks).view(n, w * a, -1)
        s_ = torch.bmm(h, h.transpose(1, 2))
        if model.struct_decoder.sigmoid_s:
            s_.sigmoid_()
        attr = torch.linalg.vector_norm(x_.sub_(x), dim=-1)
        stru = torch.linalg.vector_norm(subtract_structure(s_, blocks.edges), dim=-1).view(-1)
        return (self.weight * attr + (1 - self.weight) * stru).view(n, w, a).mean(1)

    def _node_scores(self, graphs: Batch, n_graphs: int) -> Tensor:
        model: DOMINANTBase = self.model_
        x, edge_index, adj_t = graphs.x, graphs.edge_index, graphs.adj_t
        nodes = x.shape[0] // n_graphs
        # DOMINANTBase.forward would decode h @ h.T over the whole batch; decode per graph.
        emb = model.shared_encoder(x, adj_t)
        x_ = model.attr_decoder(emb, adj_t)
        h = model.struct_decoder.nn(emb, adj_t).view(n_graphs, nodes, -1)
        s_ = h @ h.transpose(1, 2)
        if model.struct_decoder.sigmoid_s:
            s_ = torch.sigmoid(s_)
        s = dense_structure(edge_index, n_graphs, nodes)
        return double_recon_loss(
            x, x_, s.view(-1, nodes), s_.reshape(-1, nodes), weight=self.weight
        )
