"""Body profiles: parsing, checking, and the skeletons and humanoids they make."""

import pytest

from gesturelab.model.body import (
    BodyProfile,
    bundled_bodies,
    parse_body_profile,
    read_body_profile,
    shoulder_breadth,
)
from gesturelab.model.exceptions import ProfileError
from gesturelab.model.humanoid import build_humanoid
from gesturelab.simulate.cli import main


def test_the_issues_example_file(tmp_path):
    p = tmp_path / "performer.toml"
    p.write_text('stature = 1.62        # m\nmass = 58.0           # kg\nsex = "female"\n'
                 "[segments]\nr_upperarm = 0.29\nr_forearm = 0.24\n")
    body = read_body_profile(p)
    assert (body.stature, body.mass, body.sex) == (1.62, 58.0, "female")
    sk = body.skeleton()
    assert sk.stature == pytest.approx(1.62)
    assert sk.segment_length("r_upperarm") == pytest.approx(0.29)
    assert sk.segment_length("r_forearm") == pytest.approx(0.24)
    # The unmeasured left arm has the default proportions at 1.62 m.
    assert sk.segment_length("l_upperarm") == pytest.approx(0.303 * 1.62 / 1.7504, abs=0.002)


def test_sideless_limbs_and_shoulder_breadth():
    body = parse_body_profile({"stature": 1.8, "mass": 70.0,
                               "segments": {"forearm": 0.3, "shoulder_breadth": 0.36}})
    sk = body.skeleton()
    assert sk.segment_length("l_forearm") == pytest.approx(0.3)
    assert sk.segment_length("r_forearm") == pytest.approx(0.3)
    assert shoulder_breadth(sk) == pytest.approx(0.36, abs=1e-3)


def test_default_body_is_the_hanim_default():
    assert BodyProfile().skeleton().centers() == pytest.approx(
        read_body_profile("hanim_default").skeleton().centers())
    assert set(bundled_bodies()) >= {"hanim_default", "long_limbs", "performer_female"}


def test_long_limbed_avatar_has_long_arms():
    sk = read_body_profile("long_limbs").skeleton()
    # 25 % longer than a 1.80 m person's upper arm (0.312 m).
    assert sk.segment_length("r_upperarm") / (0.3034 * 1.8 / 1.7504) > 1.2


@pytest.mark.parametrize("data, match", [
    ({"mass": 70}, "stature: missing"),
    ({"stature": 175, "mass": 70}, r"expected 1.0-2.4 m, found 175 \(metres, not cm\?\)"),
    ({"stature": 1.7, "mass": 7}, "mass: expected 25-250 kg"),
    ({"stature": 1.7, "mass": 70, "sex": "m"}, "sex: expected 'male' or 'female'"),
    ({"stature": 1.7, "mass": 70, "height": 2}, "unknown key"),
    ({"stature": 1.7, "mass": 70, "segments": {"r_upperam": 0.3}},
     "not an H-Anim segment; did you mean 'r_upperarm'"),
    ({"stature": 1.7, "mass": 70, "segments": {"r_upperarm": -0.3}}, "expected a length > 0"),
    ({"stature": 1.7, "mass": 70, "segments": {"r_upperarm": 29}}, r"times the .* \(metres\?\)"),
    ({"stature": 1.7, "mass": "heavy"}, "mass: expected a number"),
])
def test_implausible_profiles_are_clear_errors(data, match):
    with pytest.raises(ProfileError, match=match):
        parse_body_profile(data, "body.toml")


def test_unreadable_files(tmp_path):
    with pytest.raises(ProfileError, match="no such body profile"):
        read_body_profile(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("stature = \n")
    with pytest.raises(ProfileError, match="not valid TOML"):
        read_body_profile(bad)


def test_humanoid_from_a_profile_has_its_mass_and_lengths(tmp_path):
    body = read_body_profile("performer_female")
    h = build_humanoid(body.skeleton(), mass=body.mass, sex=body.sex)
    assert h.model.body_mass.sum() == pytest.approx(58.0)
    out = tmp_path / "p.xml"
    assert main(["model", "--xml", str(out), "--profile", "long_limbs"]) == 0
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.body_mass.sum() == pytest.approx(70.0, rel=1e-4)
