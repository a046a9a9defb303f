"""Rollout animations (thesis Appendix A) drawn from a message log, headless.

Cooperative agents are blue, the VIP gold, non-cooperative agents red; lines are the
communication edges that carried a message at that step; a silenced sender is circled
in black. The task is drawn too, so a reader sees what the team does: Discovery targets
are green dots in a faint circle of their capture radius, VIP targets green stars and
projectiles small red dots. Everything comes from the log, so no simulator or display
is needed.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.axes import Axes
from matplotlib.patches import Circle

from advcomm.evaluation.roles import is_adversary
from advcomm.messages import MessageLog
from advcomm.roles import VIP

COLORS = {"team": "tab:blue", "vip": "gold", "adversary": "tab:red"}


class LandmarkStyle(NamedTuple):
    """How one landmark kind is drawn; ``reach`` names the ``scenario_config`` entry of
    the log's metadata whose radius is shaded around each landmark (its capture range)."""

    color: str
    marker: str
    size: float
    reach: str | None = None


LANDMARK_STYLES = {
    "target": LandmarkStyle("tab:green", "o", 40, reach="covering_range"),
    "vip_target": LandmarkStyle("tab:green", "*", 120),
    "projectile": LandmarkStyle("red", "o", 14),
}
# A kind without a style (a new scenario's landmarks) is still drawn, in grey.
DEFAULT_STYLE = LandmarkStyle("0.45", "s", 25)


def agent_colors(roles: tuple[str, ...]) -> list[str]:
    adversary = is_adversary(roles)
    return [
        COLORS["adversary"] if adv else COLORS["vip"] if role == VIP else COLORS["team"]
        for role, adv in zip(roles, adversary, strict=True)
    ]


def extent(log: MessageLog, episode: int) -> float:
    """Half-width of a view that holds every agent and landmark of the episode."""
    furthest = [np.abs(log.positions[episode]).max()]
    furthest += [np.abs(pos[episode]).max(initial=0.0) for pos in log.landmarks.values()]
    return float(max(furthest)) + 0.1


def draw_frame(ax: Axes, log: MessageLog, episode: int, step: int, lim: float) -> None:
    """Draw one step of one episode on ``ax`` (cleared first): landmarks, edges, agents."""
    ax.clear()
    ax.set(xlim=(-lim, lim), ylim=(-lim, lim), xticks=[], yticks=[], aspect="equal")
    ax.set_title(
        f"{log.metadata['scenario']} · {log.metadata['agent_type']} · step {step}", fontsize=9
    )
    scenario_config = log.metadata.get("scenario_config", {})
    for kind, positions in log.landmarks.items():
        style = LANDMARK_STYLES.get(kind, DEFAULT_STYLE)
        pos = positions[episode, step]
        radius = scenario_config.get(style.reach) if style.reach else None
        if radius is not None:
            for centre in pos:
                ax.add_patch(Circle(centre, radius, color=style.color, alpha=0.12, lw=0))
        ax.scatter(
            pos[:, 0],
            pos[:, 1],
            c=style.color,
            marker=style.marker,
            s=style.size,
            zorder=1.5,
            edgecolors="none",
            label=kind,
        )
    pos = log.positions[episode, step]
    receivers, senders = np.nonzero(log.adjacency[episode, step])
    for i, j in zip(receivers, senders, strict=True):
        ax.plot(*zip(pos[i], pos[j], strict=True), color="0.6", linewidth=0.6, zorder=1)
    ax.scatter(pos[:, 0], pos[:, 1], c=agent_colors(log.roles), s=60, zorder=2, edgecolors="none")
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
    if log.landmarks:
        ax.legend(loc="upper right", fontsize=6, framealpha=0.6, handletextpad=0.2)


def animate(log: MessageLog, out: Path, episode: int = 0, every: int = 1, fps: int = 10) -> None:
    """Write episode ``episode`` of ``log`` as a GIF (one frame per ``every`` steps)."""
    lim = extent(log, episode)
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    animation = FuncAnimation(
        fig,
        lambda step: draw_frame(ax, log, episode, step, lim),
        frames=range(0, log.n_steps, every),
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    animation.save(out, writer=PillowWriter(fps=fps))
    plt.close(fig)
