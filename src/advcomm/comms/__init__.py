"""Communication between agents: who hears whom (``graph``)."""

from advcomm.comms.graph import comms_adjacency, edge_index_from_adjacency

__all__ = ["comms_adjacency", "edge_index_from_adjacency"]
