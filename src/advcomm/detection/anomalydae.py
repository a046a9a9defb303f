"""AnomalyDAE: the double reconstruction error of attributes and structure, weighted by
``alpha``/``eta``/``theta`` as PyGOD weights it."""

from __future__ import annotations

from typing import Any

import torch
import torch.nn.functional as F
from pygod.nn import AnomalyDAEBase
from pygod.nn.functional import double_recon_loss
from torch import Tensor, nn
from torch_geometric.data import Batch

from advcomm.detection.base import check_float, check_int
from advcomm.detection.gcn_blocks import dense_structure
from advcomm.detection.gnn import GraphDetector


class AnomalyDAEDetector(GraphDetector):
    """AnomalyDAE (``pygod.nn.AnomalyDAEBase``): dual structure / attribute autoencoder.

    The attribute autoencoder maps each feature's column over a graph's nodes
    (``num_nodes = A * W`` inputs), so a fitted AnomalyDAE scores windows of the same
    window and agent count only. Args: ``emb_dim``, ``alpha`` (weight of the structure
    error, PyGOD's convention), ``eta`` / ``theta`` (positive-entry weights of the
    attribute / structure error).
    """

    name = "anomalydae"
    gcn_self_loops = None  # GAT layers take the plain edge_index

    def __init__(
        self,
        *,
        emb_dim: int = 64,
        alpha: float = 0.5,
        eta: float = 1.0,
        theta: float = 1.0,
        **params: Any,
    ) -> None:
        super().__init__(**params)
        self.emb_dim = check_int("emb_dim", emb_dim, 1)
        self.alpha = check_float("alpha", alpha, 0.0, strict=False)
        if self.alpha > 1:
            raise ValueError(f"alpha must be between 0 and 1, got {alpha!r}")
        self.eta = check_float("eta", eta, 0.0, strict=False)
        self.theta = check_float("theta", theta, 0.0, strict=False)

    def _check_agents(self, n_agents: int) -> None:
        if n_agents != self.n_agents_:
            raise ValueError(
                f"AnomalyDAE was fitted on {self.n_agents_} agents (num_nodes = agents x "
                f"window); it cannot score windows of {n_agents} agents"
            )

    def _build_model(self) -> nn.Module:
        return AnomalyDAEBase(
            in_dim=self.in_dim,
            num_nodes=self.n_agents_ * self.window,
            emb_dim=self.emb_dim,
            hid_dim=self.hid_dim,
            dropout=self.dropout,
        )

    def _node_scores(self, graphs: Batch, n_graphs: int) -> Tensor:
        model: AnomalyDAEBase = self.model_
        x, edge_index = graphs.x, graphs.edge_index
        nodes = model.num_nodes
        training = model.training
        # AnomalyDAEBase.forward (with its default act, relu), batched over graphs: the
        # original handles one graph of num_nodes and applies dropout even in eval mode.
        h = F.relu(model.dense_stru(x))
        h = F.dropout(h, model.dropout, training=training)
        emb = model.gat_layer(h, edge_index).view(n_graphs, nodes, -1)
        s_ = torch.sigmoid(emb @ emb.transpose(1, 2))
        columns = x.view(n_graphs, nodes, -1).transpose(1, 2)  # [B, F, n]
        z = F.relu(model.dense_attr_1(columns))
        z = F.dropout(z, model.dropout, training=training)
        z = F.dropout(model.dense_attr_2(z), model.dropout, training=training)  # [B, F, hid]
        x_ = (emb @ z.transpose(1, 2)).reshape(-1, x.shape[1])
        s = dense_structure(edge_index, n_graphs, nodes)
        return double_recon_loss(
            x,
            x_,
            s.view(-1, nodes),
            s_.reshape(-1, nodes),
            weight=1 - self.alpha,
            pos_weight_a=self.eta / (1 + self.eta),
            pos_weight_s=self.theta / (1 + self.theta),
        )
