"""Rollout animations show the task: each landmark kind drawn where the log puts it (red
projectiles, green targets with their capture circle), a GIF per log, and a stage that
refuses an old log with exit code 2."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

from advcomm.messages import MessageLog, write_log
from advcomm.report.animation import DEFAULT_STYLE, LANDMARK_STYLES, animate, draw_frame, extent

ROOT = Path(__file__).resolve().parents[2]
STEPS = 3
ROLES = ("vip", "regular", "regular", "malicious")
# Agents on the left half; landmarks on the right, where nothing else is drawn.
AGENTS = np.array([[-0.6, 0.0], [-0.6, 0.4], [-0.6, -0.4], [-0.2, 0.0]], np.float32)
PROJECTILE = (0.5, 0.5)
VIP_TARGET = (0.5, -0.5)
TARGETS = ((0.4, 0.0), (0.8, 0.0))


def constant(points, steps=STEPS) -> np.ndarray:
    """One episode of ``steps`` steps with ``points`` [n, 2] standing still."""
    return np.broadcast_to(np.asarray(points, np.float32), (1, steps, len(points), 2)).copy()


def make_log(landmarks, scenario_config=None, filtered=False) -> MessageLog:
    n = len(ROLES)
    shape = (1, STEPS, n)
    silenced = np.zeros(shape, bool)
    silenced[..., 3] = filtered
    adjacency = np.broadcast_to(~np.eye(n, dtype=bool), (*shape, n)) & ~silenced[..., None, :]
    metadata = {
        "scenario": "vip",
        "policy": "synthetic",
        "seed": 0,
        "params_hash": "synthetic",
        "agent_type": "malicious",
    }
    if scenario_config is not None:
        metadata["scenario_config"] = scenario_config
    return MessageLog(
        messages=np.zeros((*shape, 2), np.float32),
        positions=constant(AGENTS),
        adjacency=adjacency,
        roles=ROLES,
        task_rewards=np.zeros(shape, np.float32),
        train_rewards=np.zeros(shape, np.float32),
        metadata=metadata,
        filtered=silenced,
        landmarks=landmarks,
    )


@pytest.fixture
def ax():
    fig, ax = plt.subplots(figsize=(4, 4), dpi=100)
    yield ax
    plt.close(fig)


def rendered(ax) -> np.ndarray:
    ax.figure.canvas.draw()
    return np.asarray(ax.figure.canvas.buffer_rgba())[..., :3].astype(int)


def pixel(ax, image: np.ndarray, point) -> np.ndarray:
    """The colour drawn at data point ``point`` (image rows run top-down)."""
    x, y = ax.transData.transform(point)
    return image[image.shape[0] - 1 - round(y), round(x)]


def test_frame_draws_projectiles_red_and_vip_targets_green_where_they_are(ax):
    log = make_log({"projectile": constant([PROJECTILE]), "vip_target": constant([VIP_TARGET])})
    draw_frame(ax, log, 0, 1, extent(log, 0))
    image = rendered(ax)
    r, g, b = pixel(ax, image, PROJECTILE)
    assert r > 200 and g < 60 and b < 60, (r, g, b)
    r, g, b = pixel(ax, image, VIP_TARGET)
    assert g > 120 and r < 100 and b < 100, (r, g, b)
    assert (pixel(ax, image, (0.5, 0.0)) == 255).all()  # nothing drawn between them
    # one scatter per landmark kind, then the agents; no capture circles for VIP
    assert len(ax.collections) == 3
    assert [c.get_label() for c in ax.collections[:2]] == ["projectile", "vip_target"]
    assert not ax.patches
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["projectile", "vip_target"]


def test_discovery_targets_get_a_faint_capture_circle_when_the_radius_is_logged(ax):
    landmarks = {"target": constant(TARGETS)}
    draw_frame(ax, make_log(landmarks), 0, 0, 1.0)
    assert not ax.patches  # no scenario_config: the radius is unknown, only dots
    draw_frame(ax, make_log(landmarks, {"covering_range": 0.15}), 0, 0, 1.0)
    assert [p.get_radius() for p in ax.patches] == [0.15, 0.15]
    assert [tuple(p.center) for p in ax.patches] == [pytest.approx(t) for t in TARGETS]
    image = rendered(ax)
    r, g, b = pixel(ax, image, (0.4, 0.1))  # inside the circle, off the dot: faint green
    assert 200 < r < 250 and g > r and b < g, (r, g, b)
    r, g, b = pixel(ax, image, TARGETS[1])
    assert g > 120 and r < 100, (r, g, b)


def test_agents_keep_their_colours_edges_and_silenced_circles(ax):
    draw_frame(ax, make_log({}, filtered=True), 0, 0, 1.0)
    agents, silenced = ax.collections
    colours = [tuple(np.round(c[:3], 2)) for c in agents.get_facecolors()]
    assert colours[0] == (1.0, 0.84, 0.0)  # the VIP, gold
    assert colours[1] == colours[2] != colours[3]  # team blue, the adversary red
    assert len(silenced.get_offsets()) == 1
    # one line per delivered (receiver, sender) pair: 4 x 3, less the silenced sender's 3
    assert len(ax.lines) == 9
    assert ax.get_legend() is None  # nothing to name without landmarks


def test_a_kind_without_a_style_is_still_drawn(ax):
    assert "wall" not in LANDMARK_STYLES
    draw_frame(ax, make_log({"wall": constant([(0.5, 0.5)])}), 0, 0, 1.0)
    wall = ax.collections[0]
    assert wall.get_label() == "wall"
    np.testing.assert_allclose(wall.get_offsets(), [[0.5, 0.5]])
    assert wall.get_sizes()[0] == DEFAULT_STYLE.size


def test_view_holds_landmarks_outside_the_agents_range():
    log = make_log({"projectile": constant([(1.4, -0.2)])})
    assert extent(log, 0) == pytest.approx(1.5)


def test_animate_writes_one_frame_per_step(tmp_path):
    out = tmp_path / "gifs" / "malicious_filtered.gif"
    animate(make_log({"projectile": constant([PROJECTILE])}), out)
    with Image.open(out) as gif:
        assert gif.n_frames == STEPS


def test_stage_refuses_an_old_log_in_one_line_with_exit_2(tmp_path):
    path = tmp_path / "malicious" / "seed_0_filtered.npz"  # params.yaml's first seed
    path.parent.mkdir()
    write_log(path, make_log({}))
    with np.load(path, allow_pickle=False) as archive:
        entries = {name: archive[name] for name in archive.files}
    np.savez_compressed(path, **{**entries, "format": np.array("advcomm-message-log/1")})
    env = {k: v for k, v in os.environ.items() if k != "DVC_STAGE"}
    stage = [sys.executable, str(ROOT / "stages" / "animations.py")]
    result = subprocess.run(
        [
            *stage,
            "--params",
            str(ROOT / "params.yaml"),
            "--rollouts",
            str(tmp_path),
            "--out",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1
    assert str(path) in result.stderr
    assert "'advcomm-message-log/1' is not supported" in result.stderr
    assert "reads 'advcomm-message-log/3'" in result.stderr
    assert not (tmp_path / "out").exists()
