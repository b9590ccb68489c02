"""From sensor orientations to segment orientations to joint rotations.

With ``h`` the heading frame (H-Anim world into transmitter axes) and ``m`` a
sensor's mounting (sensor frame in its segment's axes), a sensor reading ``s``
(sensor into transmitter) and its segment's orientation ``g`` (segment axes
into H-Anim world axes) are related by ``s = h * g * m``. A joint's rotation
is its segment relative to the nearest sensed ancestor: ``conj(g_parent) *
g_child``, in H-Anim axes with the identity at the default pose, exactly what
a `.gst` file holds.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from gesturelab.model import quaternion as quat

from .calibration import Calibration
from .sensors import SensorLayout


def segment_from_sensor(s: npt.ArrayLike, mounting: npt.ArrayLike,
                        heading: npt.ArrayLike) -> np.ndarray:
    """Segment orientations (..., 4) from sensor readings (..., 4): ``conj(h) * s * conj(m)``."""
    return quat.multiply(quat.conjugate(heading),
                         quat.multiply(s, quat.conjugate(mounting)))


def sensor_from_segment(g: npt.ArrayLike, mounting: npt.ArrayLike,
                        heading: npt.ArrayLike) -> np.ndarray:
    """What a sensor reads (..., 4) for segment orientations g (..., 4): ``h * g * m``."""
    return quat.multiply(heading, quat.multiply(g, mounting))


def joint_from_segments(parent: npt.ArrayLike, child: npt.ArrayLike) -> np.ndarray:
    """A joint's rotation (..., 4): the child segment in the parent segment's axes."""
    return quat.multiply(quat.conjugate(parent), child)


def joints_from_sensors(readings: npt.ArrayLike, layout: SensorLayout,
                        calibration: Calibration) -> np.ndarray:
    """Joint rotations of a take from its sensor readings.

    Args:
        readings: shape (T, N, 4): every sensor's orientation at T common times,
            sensors in layout order.
        layout: the sensor list (gives each joint's reference sensor).
        calibration: the mountings and heading.

    Returns:
        Shape (T, J, 4), joints in :attr:`SensorLayout.joints` order, w >= 0.
    """
    r = np.asarray(readings, dtype=np.float64)
    g = segment_from_sensor(r, calibration.mountings[None], calibration.heading)
    cols = [joint_from_segments(g[:, s.reference], g[:, s.address - 1])
            for s in layout.joint_sensors]
    out = np.stack(cols, axis=1)
    return np.where(out[..., :1] < 0.0, -out, out)
