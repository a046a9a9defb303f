"""OCGNN: the squared distance of a node's embedding to the hypersphere centre minus the
squared radius."""

from __future__ import annotations

from typing import Any

import torch
from pygod.nn import OCGNNBase
from torch import Tensor, nn
from torch_geometric.data import Batch

from advcomm.detection.base import check_float, check_int
from advcomm.detection.gnn import GraphDetector


class OCGNNDetector(GraphDetector):
    """OCGNN (``pygod.nn.OCGNNBase``): GCN embeddings pulled into a hypersphere.

    PyGOD's loss (``OCGNNBase.loss_func``): during the first ``warmup`` epochs the centre
    is set to the batch's mean embedding and the radius to its ``1 - beta`` distance
    quantile; afterwards both stay fixed (``center_``, ``radius_``). Score: squared
    distance to the centre minus the squared radius. Args: ``beta``, ``warmup``
    (epochs here; PyGOD counts batches), ``eps``, ``bias``: whether the GCN layers have
    bias terms. Default False, unlike PyGOD: Deep SVDD's remedy for hypersphere collapse
    (with biases the network can map everything onto the centre).
    """

    name = "ocgnn"
    default_num_layers = 2

    def __init__(
        self,
        *,
        beta: float = 0.5,
        warmup: int = 2,
        eps: float = 0.001,
        bias: bool = False,
        **params: Any,
    ) -> None:
        super().__init__(**params)
        if not isinstance(bias, bool):
            raise ValueError(f"bias must be a bool, got {bias!r}")
        self.bias = bias
        self.beta = check_float("beta", beta)
        if self.beta > 1:
            raise ValueError(f"beta must be in (0, 1], got {beta!r}")
        self.warmup = check_int("warmup", warmup, 0)
        self.eps = check_float("eps", eps, 0.0, strict=False)

    def _build_model(self) -> nn.Module:
        return OCGNNBase(
            in_dim=self.in_dim,
            hid_dim=self.hid_dim,
            num_layers=self.num_layers,
            dropout=self.dropout,
            beta=self.beta,
            warmup=self.warmup,
            eps=self.eps,
            bias=self.bias,
            normalize=False,  # the GCN gets the normalised adj_t (gcn_adjacency)
        )

    def _prepare_model(self) -> None:
        model: OCGNNBase = self.model_
        model.c = torch.as_tensor(model.c, dtype=torch.float32).to(self._device)
        model.r = torch.as_tensor(model.r, dtype=torch.float32).to(self._device)

    def _loss(self, graphs: Batch, n_graphs: int, epoch: int, generator: torch.Generator) -> Tensor:
        model: OCGNNBase = self.model_
        # loss_func updates the centre while warmup > 0 and the radius while it is still
        # > 0 after its decrement: 2 = update both on this batch, 0 = keep them fixed.
        model.warmup = 2 if epoch < self.warmup else 0
        loss, _ = model.loss_func(model(graphs.x, graphs.adj_t))
        model.warmup = 0
        return loss

    def _node_scores(self, graphs: Batch, n_graphs: int) -> Tensor:
        model: OCGNNBase = self.model_
        model.warmup = 0
        _, score = model.loss_func(model(graphs.x, graphs.adj_t))
        return score

    def _after_training(self) -> None:
        model: OCGNNBase = self.model_
        self.center_ = model.c.detach().clone()
        self.radius_ = float(model.r)

    def _extra_state(self) -> dict[str, Any]:
        return {"center_": self.center_.cpu(), "radius_": self.radius_}

    def _restore_extra(self, state: dict[str, Any]) -> None:
        self.center_ = state["center_"].to(self._device)
        self.radius_ = float(state["radius_"])
        self.model_.c = self.center_.clone()
        self.model_.r = torch.tensor(self.radius_, device=self._device)
