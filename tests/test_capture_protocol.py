"""Protocol bytes: the manual's test vector, the page's record vectors, framing, formats."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gesturelab import capture
from gesturelab.capture import DataFormat as F
from gesturelab.capture.framing import RecordPacketizer
from gesturelab.capture.records import decode_record, encode_record
from gesturelab.model import quaternion as quat


def test_every_public_name_resolves():
    for name in capture.__all__:
        assert getattr(capture, name) is not None, name


def test_manual_test_vector_encodes_and_decodes():
    assert capture.encode_words([0x1122, 0x3344, 0x5566]) == bytes.fromhex("C8085119592A")
    words = capture.decode_words(bytes.fromhex("C8085119592A")).astype(np.int64) & 0xFFFF
    assert words.tolist() == [0x1120, 0x3344, 0x5564]


def test_emulator_vectors_of_the_protocol_page():
    pos_quat = encode_record(F.POSITION_QUATERNION, [1, 0, 0, 0], [10, -5, 3], address=2)
    assert pos_quat == bytes.fromhex("E3110E772A057F3F00000000000002")
    # ANGLES (90, 0, -45) deg: the sensor orientation Rz(90) Ry(0) Rx(-45).
    s = capture.sensor_from_angles(np.radians([90.0, 0.0, -45.0]))
    assert encode_record(F.ANGLES, s) == bytes.fromhex("802000000070")


def test_record_sizes_match_the_page():
    sizes = {f: f.data_bytes for f in F}
    assert sizes == {F.POSITION: 6, F.ANGLES: 6, F.MATRIX: 18, F.POSITION_ANGLES: 12,
                     F.POSITION_MATRIX: 24, F.QUATERNION: 8, F.POSITION_QUATERNION: 14}
    assert capture.record_size(F.POSITION_QUATERNION, group=True) == 15


def test_matrix_is_the_manual_matrix():
    a, e, r = 0.3, -0.4, 1.1
    m = capture.matrix_from_angles(a, e, r)
    assert m[0].tolist() == pytest.approx([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a),
                                           -np.sin(e)])
    s = capture.sensor_from_angles([a, e, r])
    np.testing.assert_allclose(capture.sensor_from_matrix(m), s, atol=1e-12)
    np.testing.assert_allclose(capture.angles_from_matrix(m), [a, e, r], atol=1e-12)


ORIENTATION_FORMATS = [f for f in F if f.orientation]


@pytest.mark.parametrize("fmt", ORIENTATION_FORMATS, ids=lambda f: f.label)
def test_every_format_decodes_to_the_same_rotation(fmt):
    rng = np.random.default_rng(7)
    for q in quat.normalize(rng.normal(size=(200, 4))):
        rec = decode_record(fmt, encode_record(fmt, q, [5.0, -3.0, 2.0]))
        assert rec.plausible
        # 14-bit words: quaternion and matrix elements good to ~1e-4, angles to 0.02 deg;
        # near elevation +-90 deg angles lose roll/azimuth separation but not the rotation.
        assert np.degrees(quat.angle_between(rec.orientation, q)) < 0.1
        if fmt.has_position:
            assert rec.position == pytest.approx((5.0, -3.0, 2.0), abs=36 / 8192)


def test_corrupted_quaternion_record_is_implausible():
    rec = encode_record(F.QUATERNION, quat.normalize([1, 2, 3, 4]))
    shifted = rec[:3] + bytes([0x55]) + rec[3:7]  # a byte inserted mid-record
    assert not decode_record(F.QUATERNION, shifted).plausible


def _stream(n_cycles, formats, rng):
    out = []
    for _ in range(n_cycles):
        for a, f in enumerate(formats, 1):
            out.append(encode_record(f, quat.normalize(rng.normal(size=4)), [1, 2, 3],
                                     address=a))
    return out


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(1, 40), min_size=1, max_size=60), st.booleans())
def test_packetizer_is_independent_of_chunking(cuts, mixed):
    rng = np.random.default_rng(1)
    formats = [F.QUATERNION, F.POSITION_MATRIX, F.ANGLES] if mixed else [F.QUATERNION] * 3
    recs = _stream(10, formats, rng)
    data = b"".join(recs)
    sizes = {a: capture.record_size(f, group=True) for a, f in enumerate(formats, 1)}
    got = []
    p = RecordPacketizer(sizes, on_record=lambda b, a, t: got.append(b))
    i = 0
    for c in cuts * 50:
        if i >= len(data):
            break
        p.data_received(data[i:i + c])
        i += c
    p.data_received(data[i:])
    p.flush()
    assert got == recs
    assert p.phase_errors == 0 and p.discarded_bytes == 0


def test_packetizer_resyncs_after_garbage_and_drops():
    rng = np.random.default_rng(2)
    recs = _stream(6, [F.QUATERNION] * 2, rng)
    data = bytearray(b"".join(recs))
    del data[9 * 3 + 4]                     # record 3 loses a byte
    at = 9 * 6 - 1  # where record 6 starts once a byte is gone
    data[at:at] = b"\x01\x02\xfe\x03"  # garbage, one byte with the phasing bit
    got = []
    p = RecordPacketizer({1: 9, 2: 9}, on_record=lambda b, a, t: got.append(b))
    p.data_received(bytes(data))
    p.flush()
    assert got == recs[:3] + recs[4:]
    assert p.phase_errors == 3  # the short record, the garbage run, the fake record start
    assert p.discarded_bytes == 8 + 4


def test_misaddressed_record_is_rejected():
    rec = encode_record(F.QUATERNION, [1, 0, 0, 0], address=3)
    p = RecordPacketizer({1: 9, 2: 9})
    p.data_received(rec)
    p.flush()
    assert p.records == 0 and p.phase_errors == 1


def test_prefix_and_format_names():
    assert capture.fbb_prefix(1) == b"\xf1" and capture.fbb_prefix(14) == b"\xfe"
    with pytest.raises(ValueError, match="1-15"):
        capture.fbb_prefix(16)
    assert F.from_name("position/quaternion") is F.POSITION_QUATERNION
    with pytest.raises(ValueError, match="formats: POSITION, ANGLES"):
        F.from_name("euler")
