"""Validation videos: takes rendered offscreen with MuJoCo, findings shown on them.

``render_frames`` yields a take's frames (the part of the body that moves,
from the front, the side or both in two panels, each from a fixed camera
fitted to the take; the segments of each finding in colour during its
frames, its joint ringed and shown in a close-up inset; a caption strip and a
timeline of the findings); ``write_mp4`` encodes them (H.264, yuv420p, on a
writer thread, atomically); ``render_take_video`` does both for one take (the
entry point for other tools), ``render_reports`` for every take of a
validation run, plus a contact sheet each.
"""

from .batch import DEFAULT_SIZE as DEFAULT_SIZE
from .batch import RenderedTake as RenderedTake
from .batch import render_reports as render_reports
from .batch import render_take as render_take
from .camera import CameraPose as CameraPose
from .camera import Extent as Extent
from .camera import ViewFit as ViewFit
from .camera import fit_camera as fit_camera
from .camera import take_extent as take_extent
from .exceptions import GLUnavailableError as GLUnavailableError
from .exceptions import RenderError as RenderError
from .frames import render_frames as render_frames
from .frames import take_camera as take_camera
from .frames import take_panels as take_panels
from .framing import Framing as Framing
from .framing import frame_take as frame_take
from .gl import OffscreenContext as OffscreenContext
from .gl import choose_backend as choose_backend
from .gl import prepare_backend as prepare_backend
from .highlight import finding_segments as finding_segments
from .layout import Layout as Layout
from .layout import layout_for as layout_for
from .layout import parse_size as parse_size
from .names import output_path as output_path
from .names import output_stems as output_stems
from .names import safe_stem as safe_stem
from .overlay import Caption as Caption
from .overlay import Overlay as Overlay
from .quality import QUALITIES as QUALITIES
from .quality import RenderQuality as RenderQuality
from .sheet import contact_sheet as contact_sheet
from .sheet import sheet_frames as sheet_frames
from .signals import Terminated as Terminated
from .take_video import render_take_video as render_take_video
from .video import write_mp4 as write_mp4
from .views import DEFAULT_VIEW as DEFAULT_VIEW
from .views import VIEWS as VIEWS

__all__ = [
    "DEFAULT_SIZE", "DEFAULT_VIEW", "QUALITIES", "VIEWS", "CameraPose", "Caption", "Extent",
    "Framing", "GLUnavailableError", "Layout", "OffscreenContext", "Overlay", "RenderError",
    "RenderQuality", "RenderedTake", "Terminated", "ViewFit", "choose_backend",
    "contact_sheet", "finding_segments", "fit_camera", "frame_take", "layout_for",
    "output_path", "output_stems", "parse_size", "prepare_backend", "render_frames",
    "render_reports", "render_take", "render_take_video", "safe_stem", "sheet_frames",
    "take_camera", "take_extent", "take_panels", "write_mp4",
]
