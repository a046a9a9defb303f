"""LIDAR readings of every agent of a group in one tensor computation.

VMAS's ``Lidar.measure`` casts one agent's rays per call, so a step with six agents
costs six passes through ``World.cast_rays`` with their Python loops over entities (about
a sixth of a training iteration; ``benchmarks/lidar_speed.py`` measures both). Our
scenarios' LIDARs only see spheres (targets, projectiles), and every agent of a group sees
the same ones, so the readings of all agents, rays and spheres are one broadcast
ray-sphere intersection.
The convention is VMAS's (rays evenly spaced over the full circle from the agent's
rotation, a sphere counts when the ray's line passes inside it and its centre lies ahead,
no hit reads ``max_range``), and a test checks the readings against ``Lidar.measure``.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor


def ray_angles(n_rays: int, rotation: Tensor) -> Tensor:
    """``[..., n_rays]`` world angles of rays spaced evenly round the circle from
    ``rotation [..., 1]`` (VMAS's ``Lidar`` spacing)."""
    offsets = torch.linspace(0.0, 2 * math.pi, n_rays + 1, device=rotation.device)[:n_rays]
    return offsets + rotation


def sphere_ray_distances(
    origins: Tensor, angles: Tensor, centres: Tensor, radii: Tensor, max_range: float
) -> Tensor:
    """Distance along each ray to the nearest sphere it hits, capped at ``max_range``.

    Args:
        origins: ``[B, A, 2]`` ray origins (agent positions).
        angles: ``[B, A, R]`` world angles of each agent's rays.
        centres: ``[B, S, 2]`` sphere centres; ``radii``: ``[S]``.
    Returns:
        ``[B, A, R]`` readings.
    """
    if centres.shape[-2] == 0:
        return torch.full(angles.shape, max_range, device=angles.device, dtype=angles.dtype)
    direction = torch.stack([angles.cos(), angles.sin()], dim=-1)  # [B, A, R, 2]
    offset = centres.unsqueeze(1) - origins.unsqueeze(2)  # [B, A, S, 2]
    along = torch.einsum("barx,basx->bars", direction, offset)  # [B, A, R, S]
    across_sq = offset.square().sum(-1).unsqueeze(2) - along.square()
    inside_sq = radii.square() - across_sq
    hit = (inside_sq > 0) & (along > 0)
    dist = along - inside_sq.clamp_min(1e-16).sqrt()  # used only where along > 0
    dist = torch.where(hit, dist, torch.full_like(dist, max_range))
    return dist.amin(-1).clamp_max(max_range)
