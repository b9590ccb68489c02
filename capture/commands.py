"""The ``capture`` command line: ``record``, ``process``, ``emulate`` and ``session``.

:func:`add_capture_parser` adds the ``capture`` sub-command to an argparse
sub-parser set; :func:`run_capture` runs it and returns the exit code:
0 ok (warnings such as a slipped sensor are printed, not failed), 1 the take
is implausible (written anyway, for inspection), 2 bad input, usage, or a
device failure. Errors are one line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

from gesturelab.model.exceptions import GestureLabError
from gesturelab.model.gst import read_gst, write_gst

from .driver import DriverTiming, Flock, FlockSetup, formats_for
from .pipeline import CaptureResult, ProcessSettings, process_raw
from .rawlog import read_raw_log
from .recorder import record_raw, stderr_progress
from .sensors import layout_for_take, parse_sensor_list
from .session.arguments import add_session_arguments

_PROG = "gesturelab capture"


def _parameter(text: str) -> tuple[str, float]:
    key, sep, value = text.partition("=")
    if not sep or not key.strip() or any(c.isspace() for c in key.strip()):
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        return key.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"value of {key!r} must be a number, "
                                         f"got {value!r}") from None


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return v


def _birds(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 1 <= v <= 14:
        raise argparse.ArgumentTypeError(f"must be 1-14, got {v}")
    return v


def _processing_flags(p: argparse.ArgumentParser, *, defaults_from_log: bool) -> None:
    p.add_argument("--name", help="gesture name (default: the output file's stem)")
    p.add_argument("--set", dest="parameters", action="append", type=_parameter, default=[],
                   metavar="NAME=VALUE", help="a parameter value of the take (repeatable)")
    p.add_argument("--calibrate-seconds", type=_positive,
                   default=None if defaults_from_log else 1.0,
                   help="seconds in the default pose at the start" +
                   (" (default: as recorded)" if defaults_from_log else " (default 1)"))
    p.add_argument("--framerate", type=_positive, default=50.0,
                   help="frames per second of the take (default 50)")
    p.add_argument("--no-smooth", action="store_true", help="no smoothing")
    p.add_argument("--no-trim", action="store_true", help="keep the still lead-in and lead-out")


def add_capture_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``capture record|process|emulate`` to ``subparsers``; returns the capture parser."""
    cap = subparsers.add_parser("capture", help="record takes from a Flock of Birds",
                                description="Record, process and emulate Flock of Birds takes.")
    sub = cap.add_subparsers(dest="capture_command", metavar="record|process|emulate|session")
    sub.required = True
    rec = sub.add_parser("record", help="calibrate, record a take, write it")
    rec.add_argument("--port", required=True, help="serial port or pyserial URL")
    rec.add_argument("--sensors", required=True,
                     help="segments in bird order, e.g. torso,r_upperarm,r_forearm,r_hand")
    rec.add_argument("--seconds", type=_positive, required=True,
                     help="take length after calibration [s]")
    rec.add_argument("--out", required=True, help="the .gst file to write")
    rec.add_argument("--baud", type=int, default=115200, help="baud rate (default 115200)")
    rec.add_argument("--raw", help="raw log (default: the output path with .raw)")
    _processing_flags(rec, defaults_from_log=False)
    pro = sub.add_parser("process", help="process a raw log into a take")
    pro.add_argument("raw", metavar="RAW", help="a raw log written by record")
    pro.add_argument("--sensors", help="segments in bird order (default: as recorded)")
    pro.add_argument("--out", required=True, help="the .gst file to write")
    _processing_flags(pro, defaults_from_log=True)
    emu = sub.add_parser("emulate", help="a Flock of Birds emulator on a pseudo-terminal")
    emu.add_argument("--take", required=True, help="the .gst take to perform")
    emu.add_argument("--birds", type=_birds, help="birds in the flock (default: one per "
                     "segment the take needs, plus the torso)")
    add_session_arguments(sub.add_parser(
        "session", help="record a gesture's variations, each take judged before the next"))
    return cap


def _err(msg: str) -> None:
    print(f"{_PROG}: error: {msg}", file=sys.stderr)


def _settings(args: argparse.Namespace, out: Path, calibrate: float) -> ProcessSettings:
    return ProcessSettings(name=args.name or out.stem, parameters=dict(args.parameters),
                           framerate=args.framerate, calibrate_seconds=calibrate,
                           seconds=getattr(args, "seconds", None), smooth=not args.no_smooth,
                           trim=not args.no_trim)


def _report(result: CaptureResult, out: Path) -> int:
    g = result.gesture
    print(f"wrote {out}: {len(g.joints)} joints ({', '.join(g.joints)}), {g.n_frames} frames "
          f"at {g.framerate:g} fps ({g.duration_ms / 1000:.2f} s); {result.stats.summary()}")
    print(result.slip.message())
    for w in result.warnings:
        print(f"{_PROG}: warning: {w}", file=sys.stderr)
    for p in result.problems:
        print(f"{_PROG}: implausible: {p}", file=sys.stderr)
    return 0 if result.plausible else 1


def _record(args: argparse.Namespace) -> int:
    out = Path(args.out)
    raw = Path(args.raw) if args.raw else out.with_suffix(".raw")
    layout = parse_sensor_list(args.sensors)
    settings = _settings(args, out, args.calibrate_seconds)
    setup = FlockSetup(formats_for(len(layout)))
    notes = lambda m: print(f"{_PROG}: {m}", file=sys.stderr)  # noqa: E731
    with Flock(args.port, baudrate=args.baud, timing=DriverTiming(), notify=notes) as flock:
        outcome = record_raw(flock, layout, raw, setup=setup, seconds=args.seconds,
                             calibrate_seconds=args.calibrate_seconds,
                             header={"name": settings.name,
                                     "parameters": dict(settings.parameters)},
                             progress=stderr_progress(), notify=notes)
        try:
            flock.sleep()
        except GestureLabError:
            pass
    if outcome.complete:
        result = process_raw(raw, layout, settings)
        write_gst(result.gesture, out)
        return _report(result, out)
    partial = out.with_name(out.stem + ".partial" + out.suffix)
    msg = f"{outcome.error} after {outcome.seconds:.1f} s; raw log kept in {raw}"
    try:
        result = process_raw(raw, layout, dataclasses.replace(settings, seconds=None))
        write_gst(result.gesture, partial)
        msg += f", partial take in {partial}"
    except GestureLabError as e:
        msg += f"; no partial take ({e})"
    _err(msg)
    return 2


def _process(args: argparse.Namespace) -> int:
    out = Path(args.out)
    log = read_raw_log(args.raw)
    calibrate = args.calibrate_seconds or float(log.header.get("calibrate_seconds", 1.0))
    settings = _settings(args, out, calibrate)
    if args.name is None and log.header.get("name"):
        settings = dataclasses.replace(settings, name=str(log.header["name"]))
    if not args.parameters and log.header.get("parameters"):
        settings = dataclasses.replace(settings, parameters=dict(log.header["parameters"]))
    result = process_raw(log, args.sensors, settings)
    write_gst(result.gesture, out)
    return _report(result, out)


def _emulate(args: argparse.Namespace) -> int:
    from .emulator import FlockEmulator
    from .performance import Performance
    from .ptyserver import EmulatorServer

    take = read_gst(args.take).gesture
    layout = layout_for_take(take.joints, birds=args.birds)
    server = EmulatorServer(FlockEmulator(Performance(take, layout)))
    port = server.start()
    try:
        print(f"Flock of Birds emulator on {port} performing {args.take}", flush=True)
        print(f"  --port {port} --sensors {','.join(layout.names)}", flush=True)
        print("  (1 s default pose to calibrate, then the take; Ctrl-C to stop)", flush=True)
        while server.error is None and not server.disconnected.is_set():
            time.sleep(0.2)
        if server.error is not None:
            _err(f"emulator failed: {server.error}")
            return 2
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
    return 0


def run_capture(args: argparse.Namespace) -> int:
    """Run a parsed ``capture`` command; returns 0, 1 or 2 (see the module docstring)."""
    if getattr(args, "capture_command", None) == "session":
        # It judges takes with gesturelab.simulate, which capture does not import.
        _err("capture session runs from gesturelab: gesturelab capture session ...")
        return 2
    command = {"record": _record, "process": _process, "emulate": _emulate}.get(
        getattr(args, "capture_command", None))
    if command is None:
        _err("expected a command: record, process, emulate or session")
        return 2
    try:
        return command(args)
    except KeyboardInterrupt:
        _err("interrupted")
        return 2
    except (GestureLabError, OSError, ValueError) as e:
        _err(str(e) or type(e).__name__)
        return 2
    except Exception as e:  # noqa: BLE001 - a one-line message, never a traceback
        _err(f"internal error: {type(e).__name__}: {e}")
        return 2


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry point (``python -m gesturelab.capture.commands``)."""
    parser = argparse.ArgumentParser(prog="gesturelab")
    add_capture_parser(parser.add_subparsers(dest="command"))
    return run_capture(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
