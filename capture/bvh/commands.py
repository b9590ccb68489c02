"""``gesturelab convert IN OUT``: BVH -> `.gst` and `.gst` -> BVH.

The direction follows the file extensions (``.bvh`` and ``.gst``, any case).
Exit codes: 0 written, 2 bad input or usage; errors are one line on stderr.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from gesturelab.model.exceptions import GestureLabError

EXIT_OK = 0
EXIT_BAD_INPUT = 2


def _parameter(text: str) -> tuple[str, float]:
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key or any(c.isspace() for c in key):
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, found {text!r}")
    try:
        v = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number after {key}=, found "
                                         f"{value!r}") from None
    if v != v or v in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number after {key}=, found "
                                         f"{value!r}")
    return key, v


def _non_negative_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a frame number, found {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected a frame number >= 0, found {text!r}")
    return v


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, found {text!r}") from None
    if not v > 0 or v == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a number > 0, found {text!r}")
    return v


def add_convert_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``convert`` on an existing parser."""
    p.add_argument("input", metavar="IN", help="a .bvh clip or a .gst take")
    p.add_argument("output", metavar="OUT", help="the .gst take or .bvh file to write")
    p.add_argument("--joints", choices=("arms", "upper", "all"), default="arms",
                   help="BVH -> gst: joints to keep: arms (clavicles to wrists, default), "
                   "upper (arms, spine, neck, head) or all (adds the root and the legs)")
    p.add_argument("--first-frame", type=_non_negative_int, default=None, metavar="N",
                   help="BVH -> gst: first real frame (0-based); default: detect an added "
                   "T-pose lead-in")
    p.add_argument("--name", default=None, help="BVH -> gst: the gesture's name "
                   "(default: the file name without extension)")
    p.add_argument("--set", dest="parameters", action="append", type=_parameter, default=[],
                   metavar="NAME=VALUE", help="BVH -> gst: a parameter of the take "
                   "(repeatable, e.g. --set speed=0 --set size=1)")
    p.add_argument("--framerate", type=_positive_float, default=50.0, metavar="HZ",
                   help="BVH -> gst: frame rate of the take (default 50)")
    p.add_argument("--stature", type=_positive_float, default=None, metavar="M",
                   help="gst -> BVH: the avatar's standing height [m] (default: the H-Anim "
                   "default body, 1.75 m)")
    p.add_argument("--xyzw", action="store_true",
                   help="gst -> BVH: the .gst stores quaternions as x, y, z, w")


def add_convert_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``convert`` to a ``gesturelab`` sub-parser set; returns its parser."""
    p = subparsers.add_parser("convert", help="convert BVH motion capture to a .gst take, "
                              "or a take to BVH (by the file extensions)",
                              description="Convert IN.bvh to OUT.gst (H-Anim joints, "
                              "50 Hz) or IN.gst to OUT.bvh (H-Anim skeleton, plain BVH).")
    add_convert_arguments(p)
    return p


def run_convert(args: argparse.Namespace) -> int:
    """Run ``convert``; 0 when written, 2 on bad input (one line on stderr)."""
    try:
        return _convert(args)
    except GestureLabError as e:
        print(f"gesturelab: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as e:
        print(f"gesturelab: {getattr(e, 'filename', None) or args.output}: "
              f"{e.strerror or e}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _convert(args: argparse.Namespace) -> int:
    src, dst = Path(args.input), Path(args.output)
    kinds = (src.suffix.lower(), dst.suffix.lower())
    if kinds == (".bvh", ".gst"):
        from gesturelab.model.gst import write_gst

        from .convert import convert_clip
        from .reader import read_bvh

        params = dict(args.parameters)
        if len(params) != len(args.parameters):
            dup = sorted({k for k, _ in args.parameters
                          if sum(1 for q, _ in args.parameters if q == k) > 1})
            print(f"gesturelab: --set: parameter {', '.join(dup)} given twice", file=sys.stderr)
            return EXIT_BAD_INPUT
        conv = convert_clip(read_bvh(src), joints=args.joints, first_frame=args.first_frame,
                            name=args.name, parameters=params, framerate=args.framerate)
        write_gst(conv.gesture, dst)
        g = conv.gesture
        how = "given" if args.first_frame is not None else (
            "after a T-pose lead-in" if conv.first_frame else "no lead-in")
        print(f"wrote {dst}: {g.n_frames} frames at {g.framerate:g} fps from frame "
              f"{conv.first_frame} ({how}), reference {conv.alignment.reference}, joints "
              f"{', '.join(g.joints)}")
        return EXIT_OK
    if kinds == (".gst", ".bvh"):
        from gesturelab.model.gst import read_gst
        from gesturelab.model.skeleton import default_skeleton

        from .writer import gesture_to_bvh

        from gesturelab.model.body import check_stature_and_mass

        check_stature_and_mass(args.stature, None, where="--")  # before reading anything
        gf = read_gst(src, order="xyzw" if args.xyzw else "wxyz")
        sk = default_skeleton(2)
        if args.stature is not None:
            sk = sk.scaled(args.stature)
        gesture_to_bvh(gf.gesture, dst, sk)
        g = gf.gesture
        print(f"wrote {dst}: {g.n_frames} frames at {g.framerate:g} fps, {len(g.joints)} "
              f"joints animated on the H-Anim skeleton (stature {sk.stature:.3f} m)")
        return EXIT_OK
    print(f"gesturelab: convert: expected IN.bvh OUT.gst or IN.gst OUT.bvh, found "
          f"{src.name} -> {dst.name}", file=sys.stderr)
    return EXIT_BAD_INPUT
