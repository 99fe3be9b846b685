"""The "write it yourself" baseline: the workload vectorised with NumPy (unicycle kinematics,
8 one-ray sensors cast against circles, boxes as their circumscribed circles, walls and the other
robots; a SciPy k-d tree finds the robots near each robot)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree
from workload import ARENA, PERIOD, RADIUS, RANGE, obstacles

ANGLES = np.arange(8) * (2 * np.pi / 8)


def setup(n: int, seed: int = 1):
    circles, boxes = obstacles()
    centres = np.array([(x, y) for x, y, _ in circles] + [(x, y) for x, y, _ in boxes])
    radii = np.array([0.3] * len(circles) + [0.6 * np.sqrt(2) / 2] * len(boxes))
    rng = np.random.default_rng(seed)
    pos = np.empty((0, 2))
    while len(pos) < n:
        p = rng.uniform(-ARENA + RADIUS, ARENA - RADIUS, (4 * n, 2))
        ok = np.all(np.hypot(*(p[:, None, :] - centres[None]).transpose(2, 0, 1)) > radii + RADIUS + 0.02, axis=1)
        for q in p[ok]:
            if len(pos) >= n:
                break
            if len(pos) == 0 or np.min(np.hypot(*(pos - q).T)) > 2 * RADIUS + 0.02:
                pos = np.vstack([pos, q])
    return pos, rng.uniform(-np.pi, np.pi, n), centres, radii


def ray_circles(ox, oy, dx, dy, cx, cy, r):
    """Distance along unit rays (o, d) to circles (c, r); inf when missed. Broadcasts."""
    fx, fy = ox - cx, oy - cy
    b = fx * dx + fy * dy
    c = fx * fx + fy * fy - r * r
    disc = b * b - c
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    return np.where((disc >= 0) & (t >= 0), t, np.inf)


def step(pos, yaw, centres, radii):
    ang = yaw[:, None] + ANGLES[None, :]
    dx, dy = np.cos(ang), np.sin(ang)
    ox, oy = pos[:, 0:1], pos[:, 1:2]
    # walls of the arena
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(dx > 0, (ARENA - ox) / dx, np.where(dx < 0, (-ARENA - ox) / dx, np.inf))
        ty = np.where(dy > 0, (ARENA - oy) / dy, np.where(dy < 0, (-ARENA - oy) / dy, np.inf))
    dist = np.minimum(tx, ty)
    # static obstacles
    d = ray_circles(ox[..., None], oy[..., None], dx[..., None], dy[..., None], centres[:, 0], centres[:, 1], radii)
    dist = np.minimum(dist, d.min(axis=2))
    # other robots within range, found with a k-d tree
    tree = cKDTree(pos)
    pairs = tree.query_pairs(RANGE + RADIUS, output_type="ndarray")
    if len(pairs):
        i, j = np.concatenate([pairs[:, 0], pairs[:, 1]]), np.concatenate([pairs[:, 1], pairs[:, 0]])
        hit = ray_circles(ox[i], oy[i], dx[i], dy[i], pos[j, 0:1], pos[j, 1:2], RADIUS)
        np.minimum.at(dist, i, hit)
    dist = np.minimum(dist, RANGE)
    front = dist[:, [0, 1, 7]].min(axis=1)
    u = 0.8 * np.clip(front / RANGE, 0, 1) * 1.3
    w = 0.6 * np.clip((dist[:, 2] - dist[:, 6]) / RANGE, -1, 1) * 8.0
    yaw = yaw + w * PERIOD
    new = pos + PERIOD * u[:, None] * np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
    new = np.clip(new, -ARENA + RADIUS, ARENA - RADIUS)
    return new, yaw


def run(n: int, steps: int) -> None:
    pos, yaw, centres, radii = setup(n)
    for _ in range(steps):
        pos, yaw = step(pos, yaw, centres, radii)
