"""The arguments of ``gesturelab capture session`` (the command runs in ``simulate.commands_session``)."""

from __future__ import annotations

import argparse

from .grid import parse_grid_flag, parse_point_flag


def _grid(text: str) -> tuple[str, tuple[float, ...]]:
    try:
        return parse_grid_flag(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def _point(text: str) -> dict[str, float]:
    try:
        return parse_point_flag(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def _seconds(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not 0 < v <= 600:
        raise argparse.ArgumentTypeError(f"must be > 0 and at most 600 s, got {text}")
    return v


def add_session_arguments(p: argparse.ArgumentParser) -> None:
    """The flags of ``capture session`` on ``p``."""
    p.add_argument("folder", metavar="LIBRARY/GESTURE",
                   help="the gesture's folder (created; its name is the gesture's name); "
                   "a folder with takes resumes where it stopped")
    p.add_argument("--port", required=True, help="serial port of the flock (or a pyserial URL)")
    p.add_argument("--sensors", required=True,
                   help="segments in bird order, e.g. torso,r_upperarm,r_forearm,r_hand")
    p.add_argument("--grid", action="append", type=_grid, required=True, metavar="NAME=V1,V2",
                   help="a parameter and its values (repeatable: every combination is a "
                   "variation to record)")
    p.add_argument("--point", action="append", type=_point, default=[],
                   metavar="NAME=V,NAME=V", help="an extra variation (repeatable)")
    p.add_argument("--performer", metavar="BODY",
                   help="the performer's body profile (default: the settings' [avatar])")
    p.add_argument("--avatar", metavar="BODY",
                   help="the avatar's body profile: each take is also checked on it, with "
                   "limb_length")
    p.add_argument("--seconds", type=_seconds, default=6.0,
                   help="seconds recorded per take after the default pose (default 6)")
    p.add_argument("--calibrate-seconds", type=_seconds, default=1.0,
                   help="seconds in the default pose at the start of every recording (default 1)")
    p.add_argument("--baud", type=int, default=115200, help="baud rate (default 115200)")
    p.add_argument("--profile", metavar="FILE", help="settings file (thresholds)")
    p.add_argument("--blend-grid", type=int, default=None, metavar="N",
                   help="points per parameter of the final blend-space validation "
                   "(default: the settings' [blend] grid_points; 0 turns it off)")
    p.add_argument("--no-preview", action="store_true",
                   help="no side-by-side preview videos")
    p.add_argument("--yes", action="store_true",
                   help="scripted use: every question takes the session's advice")
