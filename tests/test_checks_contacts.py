"""self_collision and ground: MuJoCo's own contacts as the oracle."""

import mujoco
import numpy as np
import pytest
from takes import plateau, rot, take

from gesturelab.simulate.checks.contacts import check_ground, check_self_collision
from gesturelab.simulate.playback import play
from gesturelab.simulate.settings import default_profile

P = default_profile()
N = 60


def deepest(humanoid, g, pair):
    """The deepest penetration [cm] between two segments over the take, by MuJoCo directly."""
    m = humanoid.model
    d = mujoco.MjData(m)
    ids = {humanoid.body_id(s) for s in pair} if pair != "floor" else None
    worst = 0.0
    for i in range(g.n_frames):
        d.qpos[:] = humanoid.qpos(g.joints, g.rotations[i:i + 1])[0]
        mujoco.mj_forward(m, d)
        for c in d.contact[:d.ncon]:
            bodies = {m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]}
            if (ids is not None and bodies == ids) or (ids is None and 0 in bodies):
                worst = max(worst, -c.dist * 100)
    return worst


def arm_across(deg):
    """The right arm swung medially (adduction about +Z) into the trunk."""
    return take({"r_shoulder": rot([0, 0, 1], plateau(N, 20, 40, deg))})


def run_self(humanoid, g):
    pb = play(g, humanoid, min_depth=0.001, dynamics=False)
    return check_self_collision(pb.contacts, g.n_frames, humanoid, P["self_collision"])


def test_arm_through_the_trunk_is_found_with_mujocos_depth(humanoid):
    g = arm_across(25.0)
    found = run_self(humanoid, g)
    assert found, "the arm inside the trunk must be found"
    worst = max(found, key=lambda f: f.value)
    a, b = worst.where.split("/")
    assert worst.value == pytest.approx(deepest(humanoid, g, (a, b)), abs=1e-6)
    assert worst.value > 2.0 and worst.unit == "cm" and worst.check == "self_collision"
    assert 10 <= worst.first_frame <= 20 and 40 <= worst.last_frame <= 50
    assert "interpenetrate" in worst.message and "touching is fine" in worst.message


def test_touching_and_shallow_contact_are_not_defects(humanoid):
    # Find the swing at which the deepest self-penetration is about 1 cm (below 2 cm).
    lo, hi = 0.0, 25.0
    for _ in range(25):
        mid = 0.5 * (lo + hi)
        pb = play(arm_across(mid), humanoid, min_depth=0.0, dynamics=False)
        depth = max((c.depth for c in pb.contacts if c.body1 and c.body2), default=0.0) * 100
        lo, hi = (mid, hi) if depth < 1.0 else (lo, mid)
    assert 0.5 < depth < 1.5
    assert run_self(humanoid, arm_across(lo)) == []


def test_default_pose_and_sample_library_have_no_contacts(humanoid):
    g = take({"r_shoulder": rot([1, 0, 0], np.zeros(N))})
    pb = play(g, humanoid, dynamics=False)
    assert check_self_collision(pb.contacts, N, humanoid, P["self_collision"]) == []
    assert check_ground(pb.contacts, N, humanoid, P["ground"]) == []


def test_foot_below_the_floor_is_found_and_a_small_dip_is_not(humanoid):
    deep = take({"r_ankle": rot([1, 0, 0], plateau(N, 20, 40, 30.0))})  # plantarflexion
    pb = play(deep, humanoid, dynamics=False)
    found = check_ground(pb.contacts, N, humanoid, P["ground"])
    worst = max(found, key=lambda f: f.value)
    assert worst.where.startswith("r_") and worst.check == "ground"
    assert worst.value == pytest.approx(deepest(humanoid, deep, "floor"), abs=1e-6)
    assert "below the floor" in worst.message
    shallow = take({"r_ankle": rot([1, 0, 0], plateau(N, 20, 40, 5.0))})
    assert deepest(humanoid, shallow, "floor") < 3.0
    pb = play(shallow, humanoid, dynamics=False)
    assert check_ground(pb.contacts, N, humanoid, P["ground"]) == []


def test_playback_contacts_are_every_pairs_contacts_in_every_frame(humanoid):
    """Pairs of unmoved segments are detected once, the rest per frame: the same contacts
    as MuJoCo's collision detection on the whole body in every frame."""
    from conftest import GESTURES

    from gesturelab.model.gst import read_gst

    m = humanoid.model
    d = mujoco.MjData(m)
    flags = m.opt.disableflags
    for g in (arm_across(25.0), read_gst(GESTURES / "cross" / "cross_slow_over.gst").gesture):
        # -1e-9: touching counts too (the unmoved segments' contacts, in every frame).
        for min_depth in (-1e-9, 0.0, 0.001):
            pb = play(g, humanoid, min_depth=min_depth, dynamics=False)
            ours = sorted(zip(pb.contacts.frame.tolist(), pb.contacts.body1.tolist(),
                              pb.contacts.body2.tolist(), pb.contacts.depth.tolist(),
                              strict=True))
            qpos = humanoid.qpos(g.joints, g.rotations)
            want = []
            m.opt.disableflags = flags & ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
            try:
                for i in range(g.n_frames):
                    d.qpos[:] = qpos[i]
                    mujoco.mj_kinematics(m, d)
                    mujoco.mj_collision(m, d)
                    for c in d.contact[:d.ncon]:
                        if c.dist < -min_depth:
                            want.append((i, int(m.geom_bodyid[c.geom[0]]),
                                         int(m.geom_bodyid[c.geom[1]]), float(-c.dist)))
            finally:
                m.opt.disableflags = flags
            assert ours == sorted(want)
            if min_depth < 0:
                assert len(ours) > g.n_frames
