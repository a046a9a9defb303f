"""CoLA: the ``negative - positive`` discriminator probability of a node against its
neighbourhood; training negatives drawn per batch, scoring negatives a fixed reference set
of training nodes."""

from __future__ import annotations

from typing import Any

import torch
from pygod.nn import CoLABase
from torch import Tensor, nn
from torch_geometric.data import Batch

from advcomm.detection.base import check_int
from advcomm.detection.gnn import GraphDetector, window_ids
from advcomm.detection.graphs import gather_windows


class CoLADetector(GraphDetector):
    """CoLA (``pygod.nn.CoLABase``): contrastive node-vs-neighbourhood discrimination.

    Training (PyGOD's loss): a bilinear discriminator tells each node's (features, GCN
    embedding) pair from a negative pair (the features of a random node of the same
    training batch, the node's embedding); BCE on the logits.

    Score: CoLA's ``negative - positive`` discriminator probability. The negatives are a
    fixed reference set, ``negatives_``: the standardised features of ``score_negatives``
    random training nodes, drawn once at the end of ``fit``; a node's negative term is the
    mean over all of them. Scoring is therefore deterministic, and a window's score does
    not depend on the other windows in the batch (PyGOD's ``randperm`` over the batch
    would make it depend on both).

    ``self_loops`` (default False): whether the encoder's GCN adds self loops. CoLA
    compares a node with its *neighbourhood* (the original paper anonymises the target
    node); with no self loops and one layer (``num_layers`` default 1 here, 4 in PyGOD)
    the embedding sees the neighbours only, never the node itself.
    """

    name = "cola"
    default_num_layers = 1

    def __init__(
        self, *, self_loops: bool = False, score_negatives: int = 64, **params: Any
    ) -> None:
        super().__init__(**params)
        self.score_negatives = check_int("score_negatives", score_negatives, 1)
        if not isinstance(self_loops, bool):
            raise ValueError(f"self_loops must be a bool, got {self_loops!r}")
        self.self_loops = self_loops
        self.gcn_self_loops = self_loops

    def _build_model(self) -> nn.Module:
        return CoLABase(
            in_dim=self.in_dim,
            hid_dim=self.hid_dim,
            num_layers=self.num_layers,
            dropout=self.dropout,
            normalize=False,  # the GCN gets the normalised adj_t (gcn_adjacency)
        )

    def _loss(self, graphs: Batch, n_graphs: int, epoch: int, generator: torch.Generator) -> Tensor:
        model: CoLABase = self.model_
        x = graphs.x
        emb = model.encoder(x, graphs.adj_t)
        perm = torch.randperm(x.shape[0], generator=generator, device=x.device)
        pos = model.discriminator(x, emb).squeeze(-1)
        neg = model.discriminator(x[perm], emb).squeeze(-1)
        logits = torch.cat([pos, neg])
        labels = torch.cat([torch.ones_like(pos), torch.zeros_like(neg)])
        return model.loss_func(logits, labels)

    def _node_scores(self, graphs: Batch, n_graphs: int) -> Tensor:
        model: CoLABase = self.model_
        x = graphs.x
        emb = model.encoder(x, graphs.adj_t)
        disc = model.discriminator
        projected = emb @ disc.weight[0].T  # [n, F]: D(v, emb_i) = v . projected_i + b
        pos = (x * projected).sum(-1) + disc.bias
        neg = projected @ self.negatives_.T + disc.bias  # [n, K]
        return torch.sigmoid(neg).mean(-1) - torch.sigmoid(pos)

    def _fit(self, messages, adjacency, epochs, lr, batch_size, generator) -> None:
        super()._fit(messages, adjacency, epochs, lr, batch_size, generator)
        # Reference negatives for scoring: one random node of each of K random windows.
        device = self._device
        episodes, ends = window_ids(*messages.shape[:2], self.window, device)
        k = self.score_negatives
        pick = torch.randint(len(ends), (k,), generator=generator, device=device)
        msgs, adj = gather_windows(messages, adjacency, episodes[pick], ends[pick], self.window)
        nodes = self.window * messages.shape[2]
        node = torch.randint(nodes, (k,), generator=generator, device=device)
        self.negatives_ = self._graphs(msgs, adj).x[torch.arange(k, device=device) * nodes + node]

    def _extra_state(self) -> dict[str, Any]:
        return {"negatives_": self.negatives_.cpu()}

    def _restore_extra(self, state: dict[str, Any]) -> None:
        self.negatives_ = state["negatives_"].to(self._device)
