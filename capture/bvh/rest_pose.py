"""From a BVH rest pose, whatever it is, to the H-Anim default pose.

For every mapped segment ``s`` the importer computes its orientation in
H-Anim axes as ``W_s(t) = A * G_s(t) * O_s``: ``G_s`` is the BVH joint's
world orientation (world-from-local), ``A`` turns the clip's world into
H-Anim axes (up to +Y, the performer's facing to +Z) and ``O_s`` is a
constant, found here, that relates the joint's local axes to the H-Anim
segment's. Each joint's take rotation is then ``conj(W_parent) * W_s``.

``O_s`` comes from a *reference pose* R, a pose taken to be the H-Anim
default pose except for how the limbs hang:

- the file's rest pose (every rotation zero) when it is an upright body: a
  T-pose, an A-pose or arms down (spine up, legs down, arms to the sides
  with straight elbows);
- otherwise (bones along local X as in Bandai Namco files, where the zero
  pose is not a body at all) the first real frame of the motion, which for
  real captures is a neutral standing pose.

In R, trunk segments (pelvis, spine, neck, head, clavicles) are at the
identity, ``W_s(R) = I``: what the rig's bones look like there is rig
geometry, not pose. Limb segments (upper arm, forearm, hand, thigh, shin,
foot, toes) are at the *smallest* rotation that takes their H-Anim default
bone to the reference bone direction: a T-pose arm is the default arm swung
90 degrees up about the forward axis (palms down in a T-pose become palms
facing the thighs). Bone directions therefore agree with the clip's in every
frame, and the twist about each bone is the reference pose's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from model import quaternion as quat

from .kinematics import global_pose
from .mapping import BodyMap
from .reader import BvhClip
from .topology import Tree, build_tree

#: A rest's facing within this angle [deg] of a world axis is snapped to it.
SNAP_FACING_DEG = 20.0


@dataclass(frozen=True, eq=False)
class RestAlignment:
    """The constants that turn a clip's joint orientations into H-Anim segment orientations.

    Attributes:
        reference: ``"zero pose"`` or ``"frame N"``: the pose taken as the default.
        hanim_from_world: quaternion (4,), the clip's world axes to H-Anim axes
            in the reference (up to +Y, facing to +Z, left to +X).
        offsets: shape (sources, 4), ``O_s`` per source of the body map
            (BVH joint's local frame from the H-Anim segment frame).
    """

    reference: str
    hanim_from_world: np.ndarray
    offsets: np.ndarray


def smallest_rotation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The quaternion (4,) of the smallest rotation taking unit vector a to unit vector b."""
    a = np.asarray(a, float) / np.linalg.norm(a)
    b = np.asarray(b, float) / np.linalg.norm(b)
    axis = np.cross(a, b)
    s = float(np.linalg.norm(axis))
    c = float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return quat.IDENTITY.copy()
        perp = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(perp) < 1e-6:
            perp = np.cross(a, [0.0, 1.0, 0.0])
        return quat.from_axis_angle(perp, np.pi)
    return quat.from_axis_angle(axis / s, np.arctan2(s, c))


def body_frame(up: np.ndarray, left: np.ndarray) -> np.ndarray:
    """Quaternion (4,) taking world ``up`` to +Y and the horizontal part of ``left`` to +X."""
    up = np.asarray(up, float) / np.linalg.norm(up)
    left = np.asarray(left, float)
    left = left - np.dot(left, up) * up
    left /= np.linalg.norm(left)
    fwd = np.cross(left, up)
    return quat.from_matrix(np.stack([left, up, fwd]))


def _left_vector(body: BodyMap, positions: np.ndarray) -> np.ndarray:
    v = np.zeros(3)
    for pair in (body.shoulders, body.hips):
        if "l" in pair and "r" in pair:
            d = positions[pair["l"]] - positions[pair["r"]]
            v += d / max(np.linalg.norm(d), 1e-12)
    return v


def _snap_horizontal(v: np.ndarray, up: np.ndarray) -> np.ndarray:
    axes = [a for a in np.eye(3) if abs(np.dot(a, up)) < 0.5]
    best = max((s * a for a in axes for s in (1.0, -1.0)), key=lambda a: np.dot(a, v))
    h = v - np.dot(v, up) * up
    cos = np.dot(best, h) / max(np.linalg.norm(h), 1e-12)
    return best if cos >= np.cos(np.radians(SNAP_FACING_DEG)) else v


def zero_pose_is_upright(tree: Tree, body: BodyMap) -> bool:
    """True when the skeleton with every rotation zero stands as a body.

    Spine up, legs down, upper arms not raised above the horizontal by more
    than 30 degrees and on their own side, elbows within 45 degrees of straight.
    """
    p = tree.positions
    low = body.pelvis if body.pelvis is not None else 0
    if low == body.chest:
        return True
    up = p[body.chest] - p[low]
    if np.linalg.norm(up) == 0:
        return False
    up = up / np.linalg.norm(up)
    left = _left_vector(body, p)
    left = left - np.dot(left, up) * up
    if np.linalg.norm(left) < 1e-9:
        return False
    left /= np.linalg.norm(left)
    for s in body.sources:
        if s.kind != "limb" or s.distal is None:
            continue
        d = s.distal.zero_position(tree) - p[s.joint]
        if np.linalg.norm(d) == 0:
            continue
        d = d / np.linalg.norm(d)
        base = s.hanim[2:] if s.hanim[:2] in ("l_", "r_") else s.hanim
        side = 1.0 if s.hanim.startswith("l_") else -1.0
        if base in ("hip", "knee") and np.dot(d, up) > -0.8:
            return False
        if base == "shoulder":
            if np.dot(d, up) > 0.5 or side * np.dot(d, left) < -0.3:
                return False
        if base == "elbow":
            ua = body.source(s.hanim.replace("elbow", "shoulder"))
            if ua is not None and ua.distal is not None:
                u = ua.distal.zero_position(tree) - p[ua.joint]
                if np.linalg.norm(u) > 0 and np.dot(u / np.linalg.norm(u), d) < np.cos(
                        np.radians(45)):
                    return False
    return True


def align_rest(clip: BvhClip, body: BodyMap, *, first_frame: int = 0,
               tree: Tree | None = None) -> RestAlignment:
    """Find the reference pose and the per-segment constants ``O_s``.

    Args:
        clip: the clip.
        body: its H-Anim mapping.
        first_frame: the first real frame (the reference when the rest pose
            is not an upright body).
        tree: the clip's tree, if already built.

    Returns:
        The alignment.
    """
    tree = tree or build_tree(clip)
    up = np.asarray(body.up, float)
    if zero_pose_is_upright(tree, body):
        reference = "zero pose"
        pos = tree.positions
        ori = np.zeros((tree.n, 4))
        ori[:, 0] = 1.0
        low = body.pelvis if body.pelvis is not None else 0
        if low != body.chest:
            up = pos[body.chest] - pos[low]
            up = np.eye(3)[int(np.argmax(np.abs(up)))] * np.sign(up[int(np.argmax(np.abs(up)))])
        left = _snap_horizontal(_left_vector(body, pos), up)
    else:
        reference = f"frame {first_frame}"
        pose = global_pose(clip, [first_frame])
        pos, ori = pose.positions[0], pose.orientations[0]
        left = _left_vector(body, pos)
    if np.linalg.norm(left - np.dot(left, up) * up) < 1e-9:
        left = np.cross(up, [0.0, 0.0, 1.0]) if abs(up[2]) < 0.9 else np.array([1.0, 0, 0])
    a_r = body_frame(up, left)
    offsets = np.zeros((len(body.sources), 4))
    for k, s in enumerate(body.sources):
        w_r = quat.IDENTITY
        bone = s.bone_local(tree) if s.kind == "limb" else None
        if bone is not None and s.hanim_bone is not None:
            d_world = quat.rotate(ori[s.joint], bone)
            d_hanim = quat.rotate(a_r, d_world)
            w_r = smallest_rotation(np.array(s.hanim_bone), d_hanim)
        offsets[k] = quat.multiply(quat.multiply(quat.conjugate(ori[s.joint]),
                                                 quat.conjugate(a_r)), w_r)
    return RestAlignment(reference, a_r, offsets)
