"""The MuJoCo humanoid: compiled from the skeleton, checked against MuJoCo itself."""

import mujoco
import numpy as np
import pytest
from conftest import assert_quaternions_close

from gesturelab.model import quaternion as quat
from gesturelab.model.humanoid import WORLD_FROM_HANIM, build_humanoid
from gesturelab.model.skeleton import default_skeleton


def world(p):
    """H-Anim coordinates [m] -> MuJoCo world coordinates."""
    return quat.rotate(WORLD_FROM_HANIM, np.asarray(p, dtype=float))


def posed(h, joints=(), rotations=None):
    d = mujoco.MjData(h.model)
    if joints:
        d.qpos[:] = h.qpos(joints, np.asarray(rotations)[None])[0]
    mujoco.mj_kinematics(h.model, d)
    return d


def test_a_body_per_segment_and_a_ball_joint_per_joint(humanoid):
    m = humanoid.model
    sk = humanoid.skeleton
    assert m.njnt == len(sk) and m.nbody == len(sk) + 1
    for j in sk:
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j.name)
        assert m.jnt_type[jid] == mujoco.mjtJoint.mjJNT_BALL
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.jnt_bodyid[jid]) == j.segment


@pytest.mark.parametrize("fixture", ["humanoid", "humanoid_loa1"])
def test_compiled_joint_positions_match_the_skeleton_table(fixture, request):
    h = request.getfixturevalue(fixture)
    d = posed(h)
    for j in h.skeleton:
        jid = mujoco.mj_name2id(h.model, mujoco.mjtObj.mjOBJ_JOINT, j.name)
        np.testing.assert_allclose(d.xanchor[jid], world(j.center), atol=1e-9)


def test_identity_is_the_default_pose_arms_hanging_palms_to_thighs(humanoid):
    d = posed(humanoid)
    sk = humanoid.skeleton
    for s in ("l", "r"):
        hand = humanoid.body_id(f"{s}_hand")
        wrist, shoulder = d.xpos[hand], world(sk.joint(f"{s}_shoulder").center)
        assert wrist[2] < shoulder[2] - 0.5  # hanging: wrist 0.57 m below the shoulder
        assert abs(wrist[0] - shoulder[0]) < 0.01 and abs(wrist[1] - shoulder[1]) < 0.03
        # The palm (the hand box's thin axis) faces the thigh: the body's mid-line in x.
        gid = mujoco.mj_name2id(humanoid.model, mujoco.mjtObj.mjOBJ_GEOM, f"{s}_hand")
        thin = int(np.argmin(humanoid.model.geom_size[gid]))
        normal = d.geom_xmat[gid].reshape(3, 3)[:, thin]
        assert abs(normal[0]) > 0.99
    # The humanoid faces world -Y (H-Anim +Z), its left is world +X.
    toe = d.xpos[humanoid.body_id("l_tarsal_distal_phalanx")]
    assert toe[1] < d.xpos[humanoid.body_id("l_talus")][1]
    assert d.xpos[humanoid.body_id("l_upperarm")][0] > 0


def test_default_pose_has_no_self_contact(humanoid):
    d = mujoco.MjData(humanoid.model)
    mujoco.mj_forward(humanoid.model, d)
    floor = mujoco.mj_name2id(humanoid.model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    self_contacts = [c for c in d.contact[:d.ncon] if floor not in (c.geom1, c.geom2)]
    assert not self_contacts
    assert min(c.dist for c in d.contact[:d.ncon]) > -1e-9  # feet on, not in, the floor


def test_elbow_flexion_moves_the_hand_as_hand_computed(humanoid):
    sk = humanoid.skeleton
    q = quat.from_axis_angle([-1, 0, 0], np.radians(90))  # flexion: forearm forward
    d = posed(humanoid, ["r_elbow"], [q])
    elbow = np.array(sk.joint("r_elbow").center)
    wrist = np.array(sk.joint("r_wrist").center)
    expect = elbow + quat.rotate(q, wrist - elbow)
    np.testing.assert_allclose(d.xpos[humanoid.body_id("r_hand")], world(expect), atol=1e-9)
    assert expect[2] > wrist[2] + 0.25  # in front of the body (H-Anim +Z)


def test_gst_quaternion_goes_into_qpos_unchanged(humanoid, rng):
    q = quat.normalize(rng.normal(size=(3, 4)))
    d = posed(humanoid, ["r_shoulder", "r_elbow", "r_wrist"], q)
    for (parent, child), qj in zip([("r_scapula", "r_upperarm"), ("r_upperarm", "r_forearm"),
                                    ("r_forearm", "r_hand")], q, strict=True):
        rel = quat.multiply(quat.conjugate(d.xquat[humanoid.body_id(parent)]),
                            d.xquat[humanoid.body_id(child)])
        assert_quaternions_close(rel, qj, atol=1e-9)


@pytest.mark.parametrize("mass, sex", [(75.0, "male"), (58.0, "female"), (120.0, "male")])
def test_total_mass_is_the_requested_mass(mass, sex):
    h = build_humanoid(mass=mass, sex=sex)
    assert h.model.body_mass.sum() == pytest.approx(mass, rel=1e-9)


def test_de_leva_segment_masses(humanoid):
    m = humanoid.model
    # de Leva (male): upper arm 2.71 %, forearm 1.62 %, thigh 14.16 % of body mass.
    for seg, frac in (("r_upperarm", 0.0271), ("l_forearm", 0.0162), ("r_thigh", 0.1416)):
        assert m.body_mass[humanoid.body_id(seg)] == pytest.approx(75.0 * frac)


def test_scaled_skeleton_scales_the_model():
    short = build_humanoid(default_skeleton(2).scaled(1.5))
    d = mujoco.MjData(short.model)
    mujoco.mj_kinematics(short.model, d)
    top = d.xpos[short.body_id("skull")][2]
    assert top == pytest.approx(1.6209 * 1.5 / 1.7504, rel=1e-9)


def test_mjcf_export_reloads_to_the_same_model(humanoid):
    xml = humanoid.to_xml()
    m1 = mujoco.MjModel.from_xml_string(xml)
    m2 = mujoco.MjModel.from_xml_string(mujoco.MjSpec.from_string(xml).to_xml())
    assert (m1.nq, m1.nbody, m1.ngeom, m1.nexclude) == (humanoid.model.nq, humanoid.model.nbody,
                                                         humanoid.model.ngeom,
                                                         humanoid.model.nexclude)
    np.testing.assert_allclose(m1.body_pos, humanoid.model.body_pos, atol=1e-9)
    np.testing.assert_allclose(m1.body_mass, humanoid.model.body_mass, rtol=1e-5)
    np.testing.assert_allclose(m1.geom_size, humanoid.model.geom_size, rtol=1e-5)
    for a, b in ((m1, m2),):
        np.testing.assert_array_equal(a.body_mass, b.body_mass)
        np.testing.assert_array_equal(a.geom_size, b.geom_size)


def test_unmodelled_joints_are_named(humanoid_loa1):
    assert humanoid_loa1.unmodelled(["r_elbow", "vt1", "vt12"]) == ("vt1", "vt12")
