"""Graph detectors: ``pygod.nn`` backbones under our own batched trainer.

PyGOD's ``Detector.fit`` samples subgraphs of one big graph with a ``NeighborLoader``,
which needs ``pyg-lib`` or ``torch-sparse`` (neither installs here). Our data is many small
graphs instead (one per causal window, :mod:`advcomm.detection.graphs`), so the trainer
below batches windows into a ``torch_geometric`` ``Batch`` of disjoint graphs and calls the
backbones' sub-modules directly. Every structure-reconstruction term is computed per
graph (``[B, n, n]`` blocks of the block-diagonal adjacency), never as one dense
``n_total x n_total`` matrix over the batch, so memory and time grow linearly in the batch.

Node features are standardised with the mean and std of the training windows' nodes
(``feature_mean_`` / ``feature_std_``). Node scores follow PyGOD's definitions:

- DOMINANT: ``weight * ||x - x'|| + (1 - weight) * ||s - s'||`` per node (row of its graph).
- AnomalyDAE: the same double reconstruction error with ``alpha``/``eta``/``theta``.
- CoLA: ``neg - pos`` discriminator probability; training negatives drawn per batch (each
  node paired with the features of a random node of the batch), scoring negatives a
  fixed reference set of training nodes.
- OCGNN: squared distance to the hypersphere centre minus the squared radius.

DOMINANT, the default detector, also scores without building graphs: the online filter
scores every environment's window at every step, and building a ``Batch`` and a sparse
``adj_t`` and multiplying by it cost more than the layers' own products. Its scoring
propagates through the window graphs' ``A x A`` blocks (:class:`BlockAdjacency`) and
walks the backbone's GCN layers itself (:func:`gcn_forward`). Training keeps the
``Batch`` path, so fitting is unchanged, and the scores equal that path's up to float
rounding (``tests/unit/test_detection_speed_equivalence.py``).
"""

from __future__ import annotations

import abc
import functools
import warnings
from typing import Any

import torch
import torch.nn.functional as F
from pygod.nn import AnomalyDAEBase, CoLABase, DOMINANTBase, OCGNNBase
from pygod.nn.functional import double_recon_loss
from torch import Tensor, nn
from torch_geometric.data import Batch
from torch_geometric.nn import GCN, GCNConv

from advcomm.detection.base import TemporalDetector, check_float, check_int
from advcomm.detection.graphs import gather_windows, node_features, window_graphs

STATS_CHUNK = 4096  # windows per pass when computing the feature statistics


def window_ids(n_episodes: int, n_steps: int, window: int, device: torch.device):
    """Episode and end step of every causal window: two long ``[E * (T - W + 1)]``."""
    count = n_steps - window + 1
    episodes = torch.arange(n_episodes, device=device).repeat_interleave(count)
    ends = torch.arange(window - 1, n_steps, device=device).repeat(n_episodes)
    return episodes, ends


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


__all__ = [
    "AnomalyDAEDetector",
    "CoLADetector",
    "DominantDetector",
    "GraphDetector",
    "OCGNNDetector",
    "dense_structure",
    "window_ids",
]
