"""Rollout animations (thesis Appendix A) drawn from a message log, headless.

Cooperative agents are blue, the VIP gold, non-cooperative agents red; lines are the
communication edges that carried a message at that step; a silenced sender is circled
in black. Everything comes from the log, so no simulator or display is needed.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter

from advcomm.evaluation.roles import is_adversary
from advcomm.messages import MessageLog
from advcomm.scenarios.base import VIP

COLORS = {"team": "tab:blue", "vip": "gold", "adversary": "tab:red"}


def agent_colors(roles: tuple[str, ...]) -> list[str]:
    adversary = is_adversary(roles)
    return [
        COLORS["adversary"] if adv else COLORS["vip"] if role == VIP else COLORS["team"]
        for role, adv in zip(roles, adversary, strict=True)
    ]


def animate(log: MessageLog, out: Path, episode: int = 0, every: int = 1, fps: int = 10) -> None:
    """Write episode ``episode`` of ``log`` as a GIF (one frame per ``every`` steps)."""
    positions = log.positions[episode]  # [T, A, 2]
    colors = agent_colors(log.roles)
    lim = float(np.abs(positions).max()) + 0.1
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    steps = range(0, log.n_steps, every)

    def draw(step: int) -> None:
        ax.clear()
        ax.set(xlim=(-lim, lim), ylim=(-lim, lim), xticks=[], yticks=[], aspect="equal")
        ax.set_title(
            f"{log.metadata['scenario']} · {log.metadata['agent_type']} · step {step}", fontsize=9
        )
        pos = positions[step]
        receivers, senders = np.nonzero(log.adjacency[episode, step])
        for i, j in zip(receivers, senders, strict=True):
            ax.plot(*zip(pos[i], pos[j], strict=True), color="0.6", linewidth=0.6, zorder=1)
        ax.scatter(pos[:, 0], pos[:, 1], c=colors, s=60, zorder=2, edgecolors="none")
        silenced = log.filtered[episode, step]
        if silenced.any():
            ax.scatter(
                pos[silenced, 0],
                pos[silenced, 1],
                s=180,
                facecolors="none",
                edgecolors="black",
                linewidths=1.5,
                zorder=3,
            )

    animation = FuncAnimation(fig, draw, frames=steps)
    out.parent.mkdir(parents=True, exist_ok=True)
    animation.save(out, writer=PillowWriter(fps=fps))
    plt.close(fig)
