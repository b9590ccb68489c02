"""gesturelab's capture layer: recording gesture takes from an Ascension Flock of Birds.

The driver speaks the protocol of ``shared/flock-of-birds.md`` over pyserial,
records raw first (every record with its arrival time, flushed to a raw
log), and processing turns a raw log into a `.gst` take: sensor
orientations to H-Anim joint rotations through a calibration pose, slerp
resampling, manifold smoothing, trimming and a slip check. A byte-accurate
emulator on a pseudo-terminal performs a take for tests and demos.
"""

from .calibration import Calibration, average_rotation, calibrate, heading_frame
from .commands import add_capture_parser, run_capture
from .driver import (
    FAST_TIMING,
    DriverTiming,
    Flock,
    FlockConfig,
    FlockSetup,
    formats_for,
    line_capacity,
    open_serial,
)
from .emulator import EmulatorStats, FlockEmulator
from .exceptions import (
    CalibrationError,
    CaptureError,
    DeviceDisconnectedError,
    DeviceTimeoutError,
    FlockStateError,
    InvalidSettingError,
    PortOpenError,
    RawLogError,
    SensorListError,
    StreamStalledError,
    TakeTooShortError,
    UnknownSegmentError,
)
from .framing import FramingCounters, RecordPacketizer
from .joints import joint_from_segments, joints_from_sensors, segment_from_sensor, sensor_from_segment
from .orientation import (
    angles_from_matrix,
    matrix_from_angles,
    orientation_values,
    sensor_from_angles,
    sensor_from_matrix,
    sensor_from_words,
)
from .performance import Performance, Slip
from .pipeline import CaptureResult, CaptureStats, ProcessSettings, process_raw
from .processing import SlipReport, angular_speed, motion_bounds, resample, slip_check, smooth
from .protocol import DataFormat, Param, decode_words, encode_words, fbb_prefix, record_size
from .ptyserver import EmulatorServer, Fault
from .rawlog import RawEvent, RawLog, RawLogWriter, read_raw_log
from .recorder import Progress, RecordOutcome, record_raw
from .records import Record, decode_record, decode_records, encode_record
from .sensors import Sensor, SensorLayout, layout_for_take, parse_sensor_list, torso_segment
from .timing import CycleTimes, group_cycles, reconstruct_times

__all__ = [
    "FAST_TIMING",
    "Calibration",
    "CalibrationError",
    "CaptureError",
    "CaptureResult",
    "CaptureStats",
    "CycleTimes",
    "DataFormat",
    "DeviceDisconnectedError",
    "DeviceTimeoutError",
    "DriverTiming",
    "EmulatorServer",
    "EmulatorStats",
    "Fault",
    "Flock",
    "FlockConfig",
    "FlockEmulator",
    "FlockSetup",
    "FlockStateError",
    "FramingCounters",
    "InvalidSettingError",
    "Param",
    "Performance",
    "PortOpenError",
    "ProcessSettings",
    "Progress",
    "RawEvent",
    "RawLog",
    "RawLogError",
    "RawLogWriter",
    "Record",
    "RecordOutcome",
    "RecordPacketizer",
    "Sensor",
    "SensorLayout",
    "SensorListError",
    "Slip",
    "SlipReport",
    "StreamStalledError",
    "TakeTooShortError",
    "UnknownSegmentError",
    "add_capture_parser",
    "angles_from_matrix",
    "angular_speed",
    "average_rotation",
    "calibrate",
    "decode_record",
    "decode_records",
    "decode_words",
    "encode_record",
    "encode_words",
    "fbb_prefix",
    "formats_for",
    "group_cycles",
    "heading_frame",
    "joint_from_segments",
    "joints_from_sensors",
    "layout_for_take",
    "line_capacity",
    "matrix_from_angles",
    "motion_bounds",
    "open_serial",
    "orientation_values",
    "parse_sensor_list",
    "process_raw",
    "read_raw_log",
    "reconstruct_times",
    "record_raw",
    "record_size",
    "resample",
    "run_capture",
    "segment_from_sensor",
    "sensor_from_angles",
    "sensor_from_matrix",
    "sensor_from_segment",
    "sensor_from_words",
    "slip_check",
    "smooth",
    "torso_segment",
]
