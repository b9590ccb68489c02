"""Synthetic takes built to trip (or not trip) one check at a time."""

from __future__ import annotations

import numpy as np

from gesturelab.model import quaternion as quat
from gesturelab.model.gesture import Gesture, make_gesture

FPS = 50.0


def rot(axis, deg) -> np.ndarray:
    """Quaternions (..., 4) of ``deg`` degrees (scalar or array) about ``axis``."""
    deg = np.asarray(deg, dtype=float)
    return quat.from_axis_angle(np.broadcast_to(np.asarray(axis, float), deg.shape + (3,)),
                                np.radians(deg))


def plateau(n: int, first: int, last: int, value: float, ramp: int = 10) -> np.ndarray:
    """0, a smooth ramp up to ``value`` held over frames first..last, and back down."""
    out = np.zeros(n)
    out[first:last + 1] = value
    up = 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, ramp + 2)[1:-1])
    out[first - ramp:first] = value * up
    out[last + 1:last + 1 + ramp] = value * up[::-1]
    return out


def take(joints: dict[str, np.ndarray], name: str = "test") -> Gesture:
    """A take from per-joint quaternion arrays (frames, 4) at 50 Hz."""
    names = list(joints)
    rot_ = np.stack([quat.normalize(joints[j]) for j in names], axis=1)
    return make_gesture(name, {}, FPS, names, rot_)


def min_jerk(n: int, start: int, frames: int, value: float) -> np.ndarray:
    """0 until ``start``, then a minimum-jerk move to ``value`` over ``frames``, then held."""
    u = np.clip((np.arange(n) - start) / frames, 0.0, 1.0)
    return value * (10 * u**3 - 15 * u**4 + 6 * u**5)
