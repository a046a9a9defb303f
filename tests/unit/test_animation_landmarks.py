"""What an animation's landmarks come from: each scenario's landmarks grouped by kind,
copied from the simulator state, with no per-scenario code."""

from __future__ import annotations

import torch


def test_discovery_logs_its_targets(make_env):
    env = make_env("discovery", num_envs=3, n_targets=4)
    landmarks = env.scenario.landmark_positions()
    assert list(landmarks) == ["target"]
    expected = torch.stack([t.state.pos for t in env.world.landmarks], dim=1)
    assert landmarks["target"].shape == (3, 4, 2)
    torch.testing.assert_close(landmarks["target"], expected)
    landmarks["target"][:] = 9.0  # a copy: the world is untouched
    assert (env.world.landmarks[0].state.pos != 9.0).all()


def test_vip_logs_projectiles_and_vip_targets_and_skips_empty_kinds(make_env):
    env = make_env("vip", num_envs=2, n_projectiles=3, n_vip_targets=2)
    landmarks = env.scenario.landmark_positions()
    assert {kind: tuple(pos.shape) for kind, pos in landmarks.items()} == {
        "projectile": (2, 3, 2),
        "vip_target": (2, 2, 2),
    }
    by_name = {lm.name: lm.state.pos for lm in env.world.landmarks}
    torch.testing.assert_close(landmarks["vip_target"][:, 1], by_name["vip_target_1"])
    env = make_env("vip", n_projectiles=0)
    assert list(env.scenario.landmark_positions()) == ["vip_target"]
