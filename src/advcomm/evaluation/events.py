"""What a return is made of: each episode's event counters (captures, hits, stops), per
role, in one long table that the stats and message_worth stages write and the report
reads (``events.csv`` beside each seed's other outputs).

A counter is the scenario's ``info`` entry summed over the episode's steps; a role's
value is its mean over the role's agents, so an event every agent shares (a VIP hit)
reads as the count itself and one an agent earns alone (a stop) reads per agent.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

FILE = "events.csv"
COLUMNS = ("condition", "seed", "episode", "role", "event", "per_agent")


def event_rows(
    condition: str, seed: int, roles: Sequence[str], events: Mapping[str, np.ndarray]
) -> pd.DataFrame:
    """One row per episode, role and counter of ``events`` ({counter: [episodes,
    agents]}): the counter's mean over the role's agents."""
    roles = np.asarray(roles)
    frames = []
    for event, counts in events.items():
        counts = np.asarray(counts, dtype=float)
        for role in dict.fromkeys(roles.tolist()):
            per_agent = counts[:, roles == role].mean(axis=1)
            frames.append(
                pd.DataFrame(
                    {
                        "condition": condition,
                        "seed": seed,
                        "episode": np.arange(len(per_agent)),
                        "role": role,
                        "event": event,
                        "per_agent": per_agent,
                    }
                )
            )
    if not frames:
        return pd.DataFrame(columns=list(COLUMNS))
    return pd.concat(frames, ignore_index=True)[list(COLUMNS)]
