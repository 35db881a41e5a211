"""The environments' Gymnasium spaces (docs/rl.md) and the observation they hold."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from sedmag.env.episode import Episode, Field

__all__ = ["action_space", "observation", "observation_space"]


def action_space() -> spaces.Box:
    """``(x, y, r)`` in [-1, 1]^3: where to fly (a point of the region's bounding box, or
    a displacement, :class:`~sedmag.env.episode.EnvOptions`), then the beacon's range
    from the sensor range (-1) to the drone's maximum (+1)."""
    return spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)


def observation_space(field: Field, drones: int = 1) -> spaces.Dict:
    """The observation: the drone's own state and the sensors' slots (module
    :mod:`sedmag.env.view`); with several drones, ``drones`` (M, 2) too."""
    n = field.slots
    minx, miny, maxx, maxy = field.bounds
    lo = np.array([minx, miny], dtype=np.float32)
    hi = np.array([maxx, maxy], dtype=np.float32)
    lo0, hi0 = np.minimum(lo, 0), np.maximum(hi, 0)  # 0 is the slots' "not known"
    inf = float("inf")

    def box(low: np.ndarray | float, high: np.ndarray | float, shape: tuple[int, ...]
            ) -> spaces.Box:
        return spaces.Box(np.broadcast_to(low, shape).astype(np.float32),
                          np.broadcast_to(high, shape).astype(np.float32), dtype=np.float32)

    parts: dict[str, spaces.Space] = {
        "position": box(lo, hi, (2,)),
        "energy_j": box(0.0, inf, (1,)),
        "step": box(0.0, inf, (1,)),
        "present": spaces.MultiBinary(n),
        "degree": box(0.0, inf, (n,)),
        "heard": box(0.0, inf, (n,)),
        "heard_now": spaces.MultiBinary(n),
        "last_beacon": box(lo0, hi0, (n, 2)),
        "last_distance_m": box(0.0, inf, (n,)),
        "localized": spaces.MultiBinary(n),
        "estimate": box(lo0, hi0, (n, 2)),
    }
    if drones > 1:
        parts["drones"] = box(lo, hi, (drones, 2))
    return spaces.Dict(parts)


def observation(episode: Episode, i: int) -> dict[str, np.ndarray]:
    """Drone ``i``'s observation: its position, energy and step count, the team's
    sensor slots and (several drones) every drone's position."""
    lo = np.array(episode.field.bounds[:2], dtype=np.float32)
    hi = np.array(episode.field.bounds[2:], dtype=np.float32)

    def where(p: tuple[float, float]) -> np.ndarray:
        return np.clip(np.array(p, dtype=np.float32), lo, hi)

    out = {
        "position": where(episode.drones[i].position),
        "energy_j": np.array([episode.energy_j(i)], dtype=np.float32),
        "step": np.array([episode.steps], dtype=np.float32),
        **episode.view.slots_observation(episode.last_heard[i]),
    }
    if len(episode.drones) > 1:
        out["drones"] = np.stack([where(d.position) for d in episode.drones])
    return out
