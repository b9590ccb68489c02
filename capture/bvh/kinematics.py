"""Forward kinematics of a BVH clip: the channel conventions, in one place.

Conventions (those of every common BVH tool, ``shared/mocap/README.md``):

- Rotation channels are Euler angles in degrees, applied in the listed order
  as intrinsic rotations: ``Zrotation Xrotation Yrotation`` means
  ``R_local = Rz @ Rx @ Ry``. The order may differ from joint to joint.
- Position channels *replace* the matching component of the joint's OFFSET
  (a root's ``Xposition`` is its position in the world; Bandai Namco files
  give every joint position channels equal to its offset).
- ``p_child = p_parent + R_parent @ offset_child`` and
  ``R_child = R_parent @ R_local_child``: a joint's frame is its parent's
  frame moved to the joint and turned by its own rotation.

Orientations are quaternions (w, x, y, z), world-from-local; positions are in
the file's units and world axes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gesturelab.model import quaternion as quat

from .reader import BvhClip

_AXIS = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]),
         "Z": np.array([0.0, 0.0, 1.0])}


@dataclass(frozen=True, eq=False)
class Pose:
    """Global joint positions and orientations of some frames of a clip.

    Attributes:
        positions: shape (frames, joints, 3), joint positions (file units, world axes).
        orientations: shape (frames, joints, 4), world-from-local quaternions (w, x, y, z).
    """

    positions: np.ndarray
    orientations: np.ndarray


def _frames(clip: BvhClip, frames: Sequence[int] | np.ndarray | None) -> np.ndarray:
    if frames is None:
        return clip.motion
    return clip.motion[np.asarray(frames, dtype=int)]


def local_rotations(clip: BvhClip, frames: Sequence[int] | np.ndarray | None = None
                    ) -> np.ndarray:
    """Each joint's rotation relative to its parent's frame.

    Args:
        clip: the clip.
        frames: frame indices to evaluate (default: all).

    Returns:
        shape (frames, joints, 4), quaternions (w, x, y, z); the identity for
        joints without rotation channels.
    """
    data = _frames(clip, frames)
    out = np.zeros((data.shape[0], len(clip.joints), 4))
    out[..., 0] = 1.0
    for j, joint in enumerate(clip.joints):
        q = None
        for k, ch in enumerate(joint.channels):
            if not ch.endswith("rotation"):
                continue
            angle = np.radians(data[:, joint.first_channel + k])
            r = quat.from_axis_angle(_AXIS[ch[0]], angle)
            q = r if q is None else quat.multiply(q, r)
        if q is not None:
            out[:, j] = q
    return out


def local_offsets(clip: BvhClip, frames: Sequence[int] | np.ndarray | None = None
                  ) -> np.ndarray:
    """Each joint's translation from its parent, position channels replacing the OFFSET.

    Returns:
        shape (frames, joints, 3), file units, in the parent's frame.
    """
    data = _frames(clip, frames)
    out = np.empty((data.shape[0], len(clip.joints), 3))
    for j, joint in enumerate(clip.joints):
        out[:, j] = joint.offset
        for k, ch in enumerate(joint.channels):
            if ch.endswith("position"):
                out[:, j, "XYZ".index(ch[0])] = data[:, joint.first_channel + k]
    return out


def placement_joints(clip: BvhClip) -> frozenset[int]:
    """Joints whose translation from their parent places the body, not a bone.

    Where a performer stands is not part of the skeleton, so no length of the
    body may depend on it (issue #11: a ``Hips`` OFFSET of 4.5 m in Bandai
    Namco clips recorded away from the capture volume's origin). A joint's
    translation is placement when

    - it is the ROOT (its OFFSET is a position in the world);
    - its position channels vary over the clip (root motion: CMU ``hip``,
      Bandai ``Hips``);
    - it is the ROOT's only child and has position channels: a floor-level
      dummy root carrying the body at its child (Bandai ``joint_Root`` >
      ``Hips``), placement even in a clip that never moves.

    Every other joint's OFFSET (with constant position channels replacing it)
    is a bone of the skeleton.

    Returns:
        Indices of the placement joints.
    """
    out = {0}
    kids = [j for j, joint in enumerate(clip.joints) if joint.parent == 0]
    for j, joint in enumerate(clip.joints):
        cols = [joint.first_channel + k for k, ch in enumerate(joint.channels)
                if ch.endswith("position")]
        if not cols:
            continue
        if kids == [j]:
            out.add(j)
            continue
        block = clip.motion[:, cols]
        if np.any(np.ptp(block, axis=0) > 1e-9 * max(1.0, float(np.abs(block).max()))):
            out.add(j)
    return frozenset(out)


def zero_offsets(clip: BvhClip) -> np.ndarray:
    """The skeleton's offsets (joints, 3): the shape of the rest pose, bones only.

    A position channel that is constant over the clip replaces its OFFSET
    component (Bandai Namco files give every joint such channels). The
    translation of a placement joint (:func:`placement_joints`: the ROOT, root
    motion, a dummy root's child) is where the body stands, not a bone: it is
    zero here, so bone lengths, the tree's branches and everything measured
    from them never depend on where the performer stands.
    """
    out = np.array([j.offset for j in clip.joints], dtype=np.float64)
    for j, joint in enumerate(clip.joints):
        for k, ch in enumerate(joint.channels):
            if ch.endswith("position"):
                out[j, "XYZ".index(ch[0])] = clip.motion[0, joint.first_channel + k]
    out[list(placement_joints(clip))] = 0.0
    return out


def global_pose(clip: BvhClip, frames: Sequence[int] | np.ndarray | None = None,
                *, zero_rotations: bool = False) -> Pose:
    """Forward kinematics: world positions and orientations of every joint.

    Args:
        clip: the clip.
        frames: frame indices (default: all frames).
        zero_rotations: evaluate the skeleton with every rotation channel at
            zero (the file's rest pose) instead of the frames' rotations.

    Returns:
        The pose of the requested frames.
    """
    offsets = local_offsets(clip, frames)
    n = offsets.shape[0]
    if zero_rotations:
        local = np.zeros((n, len(clip.joints), 4))
        local[..., 0] = 1.0
    else:
        local = local_rotations(clip, frames)
    pos = np.empty_like(offsets)
    ori = np.empty_like(local)
    for j, joint in enumerate(clip.joints):
        if joint.parent is None:
            pos[:, j] = offsets[:, j]
            ori[:, j] = local[:, j]
        else:
            p = joint.parent
            pos[:, j] = pos[:, p] + quat.rotate(ori[:, p], offsets[:, j])
            ori[:, j] = quat.multiply(ori[:, p], local[:, j])
    return Pose(pos, ori)


def end_site_positions(clip: BvhClip, pose: Pose, joint: int) -> np.ndarray:
    """World positions of a joint's End Sites, shape (frames, sites, 3)."""
    sites = np.asarray(clip.joints[joint].end_sites, dtype=np.float64).reshape(-1, 3)
    ori = pose.orientations[:, joint][:, None, :]
    return pose.positions[:, joint][:, None, :] + quat.rotate(ori, sites[None, :, :])
