"""The GNN detectors' shared trainer: ``pygod.nn`` backbones under our own batched loop.

PyGOD's ``Detector.fit`` samples subgraphs of one big graph with a ``NeighborLoader``,
which needs ``pyg-lib`` or ``torch-sparse`` (neither installs here). Our data is many small
graphs instead (one per causal window, :mod:`advcomm.detection.graphs`), so the trainer
below batches windows into a ``torch_geometric`` ``Batch`` of disjoint graphs and calls the
backbones' sub-modules directly; :mod:`advcomm.detection.gcn_blocks` holds the
propagation. Node features are standardised with the mean and std of the training
windows' nodes (``feature_mean_`` / ``feature_std_``). Each backbone is a module of its
own, its score as PyGOD defines it: :mod:`~advcomm.detection.dominant`,
:mod:`~advcomm.detection.anomalydae`, :mod:`~advcomm.detection.cola`,
:mod:`~advcomm.detection.ocgnn`.
"""

from __future__ import annotations

import abc
from typing import Any

import torch
from torch import Tensor, nn
from torch_geometric.data import Batch

from advcomm.detection.base import TemporalDetector, check_float, check_int
from advcomm.detection.gcn_blocks import gcn_adjacency
from advcomm.detection.graphs import gather_windows, window_graphs

STATS_CHUNK = 4096  # windows per pass when computing the feature statistics


def window_ids(n_episodes: int, n_steps: int, window: int, device: torch.device):
    """Episode and end step of every causal window: two long ``[E * (T - W + 1)]``."""
    count = n_steps - window + 1
    episodes = torch.arange(n_episodes, device=device).repeat_interleave(count)
    ends = torch.arange(window - 1, n_steps, device=device).repeat(n_episodes)
    return episodes, ends


class GraphDetector(TemporalDetector):
    """Shared trainer of the GNN detectors (see the module docstring).

    Args (besides :class:`TemporalDetector`'s):
        hid_dim: hidden width of the backbone.
        num_layers: layers of the backbone (as PyGOD counts them).
        dropout: dropout rate inside the backbone (training only).
        weight_decay: Adam weight decay.
    """

    default_num_layers = 4

    def __init__(
        self,
        *,
        hid_dim: int = 64,
        num_layers: int | None = None,
        dropout: float = 0.0,
        weight_decay: float = 0.0,
        **base: Any,
    ) -> None:
        super().__init__(**base)
        self.hid_dim = check_int("hid_dim", hid_dim, 1)
        if num_layers is None:
            num_layers = self.default_num_layers
        self.num_layers = check_int("num_layers", num_layers, 1)
        self.dropout = check_float("dropout", dropout, 0.0, strict=False)
        if self.dropout >= 1:
            raise ValueError(f"dropout must be < 1, got {dropout!r}")
        self.weight_decay = check_float("weight_decay", weight_decay, 0.0, strict=False)

    # ------------------------------------------------------------- graph batches
    @property
    def in_dim(self) -> int:
        return self.message_dim_ * (2 if self.use_delta else 1)

    gcn_self_loops: bool | None = True  # None: the backbone needs no GCN adjacency

    def _graphs(self, messages: Tensor, adjacency: Tensor) -> Batch:
        """Window graphs with standardised node features (and ``adj_t`` for GCN layers)."""
        batch = window_graphs(messages, adjacency, use_delta=self.use_delta)
        batch.x = (batch.x - self.feature_mean_) / self.feature_std_
        if self.gcn_self_loops is not None:
            batch.adj_t = gcn_adjacency(batch.edge_index, batch.num_nodes, self.gcn_self_loops)
        return batch

    def _feature_stats(self, messages: Tensor, adjacency: Tensor) -> tuple[Tensor, Tensor]:
        """Mean and std (floored) of every node feature over all training windows."""
        episodes, ends = window_ids(*messages.shape[:2], self.window, messages.device)
        total = torch.zeros(self.in_dim, dtype=torch.float64, device=messages.device)
        square = torch.zeros_like(total)
        count = 0
        for idx in torch.arange(len(ends), device=messages.device).split(STATS_CHUNK):
            msgs, adj = gather_windows(messages, adjacency, episodes[idx], ends[idx], self.window)
            x = window_graphs(msgs, adj, use_delta=self.use_delta).x.double()
            total += x.sum(0)
            square += (x * x).sum(0)
            count += x.shape[0]
        mean = total / count
        std = (square / count - mean * mean).clamp_min(0).sqrt()
        std = torch.where(std > 1e-6, std, torch.ones_like(std))
        return mean.float(), std.float()

    # ------------------------------------------------------------- training
    def _fit(self, messages, adjacency, epochs, lr, batch_size, generator) -> None:
        device = self._device
        self.feature_mean_, self.feature_std_ = self._feature_stats(messages, adjacency)
        self.model_ = self._build_model().to(device)
        self._prepare_model()
        optimiser = torch.optim.Adam(
            self.model_.parameters(), lr=lr, weight_decay=self.weight_decay
        )
        episodes, ends = window_ids(*messages.shape[:2], self.window, device)
        history: list[float] = []
        self.model_.train()
        for epoch in range(epochs):
            order = torch.randperm(len(ends), generator=generator, device=device)
            total = 0.0
            for idx in order.split(batch_size):
                msgs, adj = gather_windows(
                    messages, adjacency, episodes[idx], ends[idx], self.window
                )
                graphs = self._graphs(msgs, adj)
                loss = self._loss(graphs, len(idx), epoch, generator)
                optimiser.zero_grad()
                loss.backward()
                optimiser.step()
                total += float(loss.detach()) * len(idx)
            history.append(total / len(ends))
        self.model_.eval()
        self._after_training()
        self.loss_history_ = history

    def _score(self, messages: Tensor, adjacency: Tensor) -> Tensor:
        n, w, a, _ = messages.shape
        node_scores = self._node_scores(self._graphs(messages, adjacency), n)
        return node_scores.view(n, w, a).mean(1)

    # ------------------------------------------------------------- save / load
    def _fitted_state(self) -> dict[str, Any]:
        return {
            "feature_mean_": self.feature_mean_.cpu(),
            "feature_std_": self.feature_std_.cpu(),
            "loss_history_": list(self.loss_history_),
            "model_": {k: v.cpu() for k, v in self.model_.state_dict().items()},
            **self._extra_state(),
        }

    def _restore(self, state: dict[str, Any]) -> None:
        device = self._device
        self.feature_mean_ = state["feature_mean_"].to(device)
        self.feature_std_ = state["feature_std_"].to(device)
        self.loss_history_ = list(state["loss_history_"])
        self.model_ = self._build_model().to(device)
        self.model_.load_state_dict(state["model_"])
        self._prepare_model()
        self._restore_extra(state)
        self.model_.eval()

    # ------------------------------------------------------------- per-backbone hooks
    @abc.abstractmethod
    def _build_model(self) -> nn.Module:
        """The backbone for this detector's config."""

    def _prepare_model(self) -> None:
        """After building (fit or load): move non-parameter state to the device."""

    def _loss(self, graphs: Batch, n_graphs: int, epoch: int, generator: torch.Generator) -> Tensor:
        return self._node_scores(graphs, n_graphs).mean()

    @abc.abstractmethod
    def _node_scores(self, graphs: Batch, n_graphs: int) -> Tensor:
        """Per-node anomaly score of a batch of window graphs (higher = odder)."""

    def _after_training(self) -> None:
        """After the last epoch: record fitted attributes that are not parameters."""

    def _extra_state(self) -> dict[str, Any]:
        return {}

    def _restore_extra(self, state: dict[str, Any]) -> None:
        pass
