"""Calibration: the standing pose that fixes each sensor's mounting on its segment.

For the first seconds of a take the performer stands in the H-Anim default
pose (arms hanging, palms to the thighs), facing a known heading. In that
pose every segment's orientation is the identity in H-Anim axes, so each
sensor's reading then *is* its mounting, seen through the heading frame.

Frames: ``h`` (:func:`heading_frame`) takes H-Anim world axes (+Y up, +Z the
way the performer faces, +X their left) into transmitter axes (+X forward,
+Y right, +Z down). With heading 0 the performer faces the transmitter's +X:
H-Anim +Z = transmitter +X, +Y = -Z, +X = -Y.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from gesturelab.model import quaternion as quat

from .exceptions import CalibrationError

# Columns: H-Anim x, y, z axes in transmitter coordinates (heading 0).
_HANIM_IN_TRANSMITTER = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])

#: A calibration sensor whose samples spread more than this [deg] was moving.
STILLNESS_LIMIT_DEG = 5.0


def heading_frame(heading_deg: float = 0.0) -> np.ndarray:
    """The rotation (4,) from H-Anim world axes into transmitter axes.

    Args:
        heading_deg: the direction the performer faces [deg], from the
            transmitter's +X towards its +Y (a turn about the transmitter's +Z,
            which points down; the sense of the bird's azimuth).
    """
    turn = quat.from_axis_angle([0.0, 0.0, 1.0], np.radians(heading_deg))
    return quat.multiply(turn, quat.from_matrix(_HANIM_IN_TRANSMITTER))


def average_rotation(q: npt.ArrayLike) -> np.ndarray:
    """The mean rotation (4,), w >= 0, of quaternions (n, 4), q and -q alike (Markley's method)."""
    q = quat.normalize(np.atleast_2d(q))
    if len(q) == 0:
        raise ValueError("cannot average zero rotations")
    _, vecs = np.linalg.eigh(q.T @ q)
    mean = vecs[:, -1]
    return mean if mean[0] >= 0 else -mean


@dataclass(frozen=True, eq=False)
class Calibration:
    """Each sensor's mounting on its segment.

    Attributes:
        heading_deg: the performer's heading during calibration [deg].
        mountings: shape (N, 4): sensor frame in segment axes, (w, x, y, z).
        spread_deg: shape (N,): largest angle [deg] of a calibration sample
            from its sensor's mean (how still the performer stood).
        samples: records used per sensor.
    """

    heading_deg: float
    mountings: np.ndarray = field(repr=False)
    spread_deg: np.ndarray
    samples: tuple[int, ...]

    @property
    def heading(self) -> np.ndarray:
        """:func:`heading_frame` of :attr:`heading_deg`."""
        return heading_frame(self.heading_deg)

    def moving(self, limit_deg: float = STILLNESS_LIMIT_DEG) -> tuple[int, ...]:
        """Indices of sensors that moved during calibration."""
        return tuple(int(i) for i in np.flatnonzero(self.spread_deg > limit_deg))


def calibrate(samples: Sequence[npt.ArrayLike], heading_deg: float = 0.0) -> Calibration:
    """Mountings from sensor orientations read in the default pose.

    Args:
        samples: per sensor, its orientations (n_k, 4) (sensor into
            transmitter) during the calibration window.
        heading_deg: the performer's heading [deg] (see :func:`heading_frame`).

    Raises:
        CalibrationError: a sensor has no sample in the window.
    """
    h = heading_frame(heading_deg)
    mounts, spread, counts = [], [], []
    for i, s in enumerate(samples):
        s = np.asarray(s, dtype=np.float64).reshape(-1, 4)
        if len(s) == 0:
            raise CalibrationError(f"sensor {i + 1} sent no record during calibration")
        mean = average_rotation(s)
        spread.append(float(np.degrees(quat.angle_between(s, mean).max())))
        mounts.append(quat.multiply(quat.conjugate(h), mean))
        counts.append(len(s))
    m = np.array(mounts)
    m.setflags(write=False)
    return Calibration(float(heading_deg), m, np.array(spread), tuple(counts))
