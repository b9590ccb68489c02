"""Playing a take on the humanoid: joint positions, smoothed velocities and
accelerations, inverse dynamics and contacts, frame by frame.

One pass over the frames does everything the kinematic and inverse-dynamics
checks need: per frame the kinematics, the inverse dynamics (recursive
Newton-Euler: the torques ``mj_inverse`` gives on the fixed-root humanoid with
no contacts, so that the floor and self-contact add no forces to them) and one
``mj_collision`` on the same data.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from gesturelab.model import quaternion as quat
from gesturelab.model.gesture import Gesture
from gesturelab.model.humanoid import Humanoid

from .smoothing import savgol

_CONTACT = int(mujoco.mjtDisableBit.mjDSBL_CONTACT)


@dataclass(frozen=True)
class Contact:
    """A penetration between two geoms at one frame.

    Attributes:
        frame: frame index.
        body1, body2: MuJoCo body ids (segments); the floor is body 0.
        depth: penetration depth [m], > 0.
    """

    frame: int
    body1: int
    body2: int
    depth: float


@dataclass(frozen=True)
class Playback:
    """What playing a take on a humanoid gives.

    Attributes:
        qpos: (frames, nq) joint positions (unit quaternions, w, x, y, z per joint).
        qvel: (frames, nv) smoothed body-frame angular velocities [rad/s].
        qacc: (frames, nv) smoothed angular accelerations [rad/s^2].
        torque: (frames, nv) joint torques from inverse dynamics [N m] (fixed root, gravity).
        contacts: penetrations deeper than the recording threshold, every frame.
    """

    qpos: np.ndarray
    qvel: np.ndarray
    qacc: np.ndarray
    torque: np.ndarray
    contacts: tuple[Contact, ...]


def joint_velocities(qpos: np.ndarray, n_joints: int, dt: float, window_s: float,
                     order: int) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed angular velocity and acceleration of ball joints.

    Velocities between consecutive frames (the rotation vector of
    conj(q[i]) * q[i+1] over dt, in the joint's moving frame, as MuJoCo's
    ``mj_differentiatePos``) are smoothed with a Savitzky-Golay filter and
    moved to the frame times; accelerations are the same filter's derivative.

    Args:
        qpos: (frames, 4 * n_joints) ball-joint quaternions.
        dt: frame interval [s].
        window_s: filter window [s]; shortened for short takes.
        order: filter polynomial order.

    Returns:
        (qvel, qacc), each (frames, 3 * n_joints).
    """
    f = qpos.shape[0]
    q = qpos.reshape(f, n_joints, 4)
    if f < 2:
        z = np.zeros((f, 3 * n_joints))
        return z, z.copy()
    mid = quat.angular_velocity(q, dt).reshape(f - 1, 3 * n_joints)
    win = int(round(window_s / dt)) | 1
    win = min(win, (f - 1) if (f - 1) % 2 else f - 2)
    if win > order + 1:
        mid = savgol(mid, win, order, axis=0)
    vel = np.empty((f, 3 * n_joints))
    vel[1:-1] = 0.5 * (mid[1:] + mid[:-1])
    vel[0], vel[-1] = mid[0], mid[-1]
    if win > order + 1 and f > win:
        acc = savgol(vel, win, order, deriv=1, delta=dt, axis=0)
    else:
        acc = np.gradient(vel, dt, axis=0)
    return vel, acc


def play(g: Gesture, humanoid: Humanoid, *, window_s: float = 0.18, order: int = 3,
         min_depth: float = 0.002, contacts: bool = True, dynamics: bool = True) -> Playback:
    """Play ``g`` on ``humanoid``.

    Args:
        window_s, order: Savitzky-Golay smoothing before differentiating [s], polynomial order.
        min_depth: penetrations shallower than this [m] are not recorded.
        contacts: run collision detection.
        dynamics: run inverse dynamics.
    """
    m = humanoid.model
    d = mujoco.MjData(m)
    qpos = humanoid.qpos(g.joints, g.rotations)
    nj = m.njnt
    qvel, qacc = joint_velocities(qpos, nj, g.dt, window_s, order)
    torque = np.zeros((g.n_frames, m.nv))
    found: list[Contact] = []
    body_of_geom = m.geom_bodyid
    flags = m.opt.disableflags
    rne = np.zeros(m.nv)
    armature, damping = m.dof_armature, m.dof_damping
    try:
        for i in range(g.n_frames):
            d.qpos[:] = qpos[i]
            mujoco.mj_kinematics(m, d)
            if dynamics:
                # What mj_inverse gives with no constraints (tests hold them equal),
                # without its mass matrix and factorisation: recursive Newton-Euler
                # for M qacc + bias, plus the armature's inertia and the joints' damping.
                d.qvel[:] = qvel[i]
                d.qacc[:] = qacc[i]
                mujoco.mj_comPos(m, d)
                mujoco.mj_comVel(m, d)
                mujoco.mj_rne(m, d, 1, rne)
                torque[i] = rne + armature * qacc[i] + damping * qvel[i]
            if contacts:
                m.opt.disableflags = flags & ~_CONTACT
                mujoco.mj_collision(m, d)
                if d.ncon:
                    dist = d.contact.dist
                    deep = np.flatnonzero(dist < -min_depth)
                    if deep.size:
                        geoms = d.contact.geom[deep]
                        for k, (g1, g2) in zip(deep, geoms, strict=True):
                            found.append(Contact(i, int(body_of_geom[g1]),
                                                 int(body_of_geom[g2]), float(-dist[k])))
    finally:
        m.opt.disableflags = flags
    return Playback(qpos, qvel, qacc, torque, tuple(found))
