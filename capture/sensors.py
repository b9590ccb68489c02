"""Sensor lists: which H-Anim segment each bird is on, and which joint it gives.

A sensor list names segments in bird order (address 1 first), e.g.
``torso,r_upperarm,r_forearm,r_hand``. ``torso`` is an alias for the segment
the shoulders hang from (``l5`` at level of articulation 1, ``t1`` at 2). Each
sensed segment's joint is the H-Anim joint above it (the joint that moves the
segment), taken relative to the nearest sensed ancestor segment; a sensor
with no sensed ancestor is the reference and gives no joint.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from gesturelab.model.skeleton import Skeleton, default_skeleton

from .exceptions import SensorListError, UnknownSegmentError
from .protocol import MAX_NORMAL_ADDRESS

TORSO = "torso"


def torso_segment(skeleton: Skeleton) -> str:
    """The segment the shoulders hang from: up from ``r_shoulder`` to the first axial joint."""
    j = skeleton.parent("r_shoulder")
    while j is not None and j.name[:2] in ("l_", "r_"):
        j = skeleton.parent(j.name)
    if j is None:
        raise SensorListError("the skeleton has no axial joint above the shoulders")
    return j.segment


@dataclass(frozen=True)
class Sensor:
    """One bird on one segment.

    Attributes:
        address: FBB address (1-based, the position in the list).
        name: the name as given (``torso`` or a segment).
        segment: the H-Anim segment.
        joint: the joint that moves ``segment`` (primary name).
        reference: index (0-based, in the list) of the nearest sensed ancestor
            segment, or None for a reference sensor.
    """

    address: int
    name: str
    segment: str
    joint: str
    reference: int | None


@dataclass(frozen=True)
class SensorLayout:
    """The birds of a take, in address order.

    Attributes:
        sensors: one per bird, address 1 first.
        loa: the level of articulation the segments were resolved at.
    """

    sensors: tuple[Sensor, ...]
    loa: int

    def __len__(self) -> int:
        return len(self.sensors)

    @property
    def names(self) -> tuple[str, ...]:
        """The names as given (what ``--sensors`` takes)."""
        return tuple(s.name for s in self.sensors)

    @property
    def segments(self) -> tuple[str, ...]:
        """The resolved segment of each bird."""
        return tuple(s.segment for s in self.sensors)

    @property
    def joint_sensors(self) -> tuple[Sensor, ...]:
        """The sensors that give a joint (those with a reference)."""
        return tuple(s for s in self.sensors if s.reference is not None)

    @property
    def joints(self) -> tuple[str, ...]:
        """The joints of the take, in sensor order."""
        return tuple(s.joint for s in self.joint_sensors)

    @property
    def skeleton(self) -> Skeleton:
        """The skeleton the layout was resolved on."""
        return default_skeleton(self.loa)


def parse_sensor_list(names: str | Sequence[str], *, loa: int | None = None) -> SensorLayout:
    """Resolve a sensor list (comma-separated text or names) to a layout.

    Args:
        names: segment names in bird order; ``torso`` is an alias.
        loa: level of articulation (1 or 2); None picks 1 unless a segment
            exists only at level 2.

    Raises:
        UnknownSegmentError: a name is not a segment (with the closest names).
        SensorListError: empty, a segment named twice, or more birds than
            normal addressing allows.
    """
    items = [n.strip() for n in (names.split(",") if isinstance(names, str) else names)]
    items = [n for n in items if n]
    if not items:
        raise SensorListError("the sensor list is empty; give segments such as "
                              "torso,r_upperarm,r_forearm,r_hand")
    if len(items) > MAX_NORMAL_ADDRESS:
        raise SensorListError(f"{len(items)} sensors, but one serial line addresses at most "
                              f"{MAX_NORMAL_ADDRESS} birds")
    full = default_skeleton(2)
    for n in items:
        if n != TORSO and n not in full.segments:
            raise UnknownSegmentError(n, full.segments)
    if loa is None:
        loa1 = set(default_skeleton(1).segments)
        loa = 1 if all(n == TORSO or n in loa1 for n in items) else 2
    sk = default_skeleton(loa)
    for n in items:
        if n != TORSO and n not in sk.segments:
            raise UnknownSegmentError(n, sk.segments)
    segments = [torso_segment(sk) if n == TORSO else n for n in items]
    dup = sorted({s for s in segments if segments.count(s) > 1})
    if dup:
        raise SensorListError(f"segment(s) with two sensors: {', '.join(dup)}")
    index = {s: i for i, s in enumerate(segments)}
    sensors = []
    for i, (name, seg) in enumerate(zip(items, segments, strict=True)):
        joint = sk.joint_of_segment(seg)
        ref = None
        a = sk.parent(joint.name)
        while a is not None:
            if a.segment in index:
                ref = index[a.segment]
                break
            a = sk.parent(a.name)
        sensors.append(Sensor(i + 1, name, seg, joint.name, ref))
    return SensorLayout(tuple(sensors), loa)


def layout_for_take(joints: Sequence[str], *, birds: int | None = None) -> SensorLayout:
    """A sensor list that records ``joints``: torso, then each joint's segment.

    Args:
        joints: H-Anim joint names of a take.
        birds: the flock's size; fewer birds drop the last segments, more put
            the extra birds on other segments (left arm, head, pelvis).
    """
    sk = default_skeleton(2)
    names = [TORSO] + [sk.joint(j).segment for j in sorted(joints, key=sk.names.index)]
    extras = [s for s in ("l_upperarm", "l_forearm", "l_hand", "r_upperarm", "r_forearm",
                          "r_hand", "skull", "pelvis", "l_thigh", "r_thigh", "l_calf",
                          "r_calf", "l_clavicle", "r_clavicle") if s not in names]
    n = len(names) if birds is None else birds
    if not 1 <= n <= MAX_NORMAL_ADDRESS:
        raise SensorListError(f"a flock on one line has 1-{MAX_NORMAL_ADDRESS} birds, got {n}")
    names = (names + extras)[:n]
    return parse_sensor_list(names)
