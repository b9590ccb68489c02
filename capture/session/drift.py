"""Sensor slip, as session findings: moved during the take, or since the session's calibration.

Two ways a sensor shows it moved on its segment:

- during the take: the performer stands in the default pose again at the end,
  and a joint is off the calibration (:func:`capture.processing.slip_check`);
- between takes: every take starts with the default pose, which measures each
  sensor's mounting again; a mounting that turned since the session's
  calibration moved on the segment. Mountings are compared relative to the
  reference sensor of the sensor's chain (the torso's), so a performer who
  faces a little differently in another take changes nothing, and a slipped
  forearm sensor is not blamed on the hand's.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gesturelab.model import quaternion as quat

from ..calibration import Calibration
from ..pipeline import CaptureResult
from ..sensors import SensorLayout


def _finding(sensor: str, deg: float, limit: float, first: int, last: int,
             message: str) -> dict[str, Any]:
    return {"check": "slip", "severity": "error", "where": sensor, "first_frame": int(first),
            "last_frame": int(max(first, last)), "value": round(float(deg), 2),
            "limit": float(limit), "unit": "deg", "message": message, "body": "sensors"}


def mounting_drift_deg(reference: Calibration, now: Calibration,
                       layout: SensorLayout) -> dict[str, float]:
    """How far each sensor turned on its segment between two calibrations [deg].

    Args:
        reference: the session's calibration.
        now: the calibration at the start of a take (same layout).
        layout: the sensors.

    Returns:
        Sensor name -> angle [deg], for every sensor but the reference sensors
        (a reference sensor alone cannot be told from the performer turning).
    """
    out: dict[str, float] = {}
    for i, s in enumerate(layout.sensors):
        if s.reference is None:
            continue
        r: int = s.reference
        while (up := layout.sensors[r].reference) is not None:  # to the chain's reference
            r = up
        before = quat.multiply(quat.conjugate(reference.mountings[r]), reference.mountings[i])
        after = quat.multiply(quat.conjugate(now.mountings[r]), now.mountings[i])
        out[s.name] = float(np.degrees(quat.angle_between(before, after)))
    return out


def slip_findings(result: CaptureResult, layout: SensorLayout, reference: Calibration | None,
                  limit_deg: float) -> list[dict[str, Any]]:
    """Session findings (check ``slip``) for a processed take.

    Args:
        result: the processed take (its slip check and its own calibration).
        layout: the sensors.
        reference: the session's calibration (None: only the in-take check).
        limit_deg: the angle [deg] that counts as a moved sensor (the processing's
            ``slip_limit_deg``).

    Returns:
        One finding per moved sensor, worst first; frames are the take's last
        ones for a slip during the take, its first for a move before it.
    """
    n = result.gesture.n_frames
    out: list[dict[str, Any]] = []
    slip = result.slip
    if slip.slipped:
        joint_of = {s.segment: s.joint for s in layout.sensors}
        name_of = {s.segment: s.name for s in layout.sensors}
        for seg in slip.suspects:
            deg = slip.deviation_deg.get(joint_of.get(seg, ""), max(slip.deviation_deg.values()))
            out.append(_finding(name_of.get(seg, seg), deg, limit_deg, max(0, n - 15), n - 1,
                                f"{name_of.get(seg, seg)} sensor moved {deg:.0f} deg since "
                                f"calibration (the end pose is off the default pose)"))
    if reference is not None:
        seen = {f["where"] for f in out}
        for name, deg in mounting_drift_deg(reference, result.calibration, layout).items():
            if deg > limit_deg and name not in seen:
                out.append(_finding(name, deg, limit_deg, 0, 0,
                                    f"{name} sensor moved {deg:.0f} deg since calibration "
                                    f"(it sits differently on its segment than when the "
                                    f"session was calibrated)"))
    return sorted(out, key=lambda f: -f["value"])
