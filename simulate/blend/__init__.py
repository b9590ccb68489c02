"""Blending a gesture's takes: consistency, time alignment, interpolation, blend-space checks.

The takes of one gesture (same ``name``) sit at points of its parameter
space. :func:`blend` makes a new take anywhere inside it (verbs and adverbs:
key times from corresponding events, time warps to a canonical timeline,
multilinear or RBF-plus-linear weights, rotations averaged as rotations);
:func:`check_consistency` says whether the takes are alike enough to blend;
:func:`validate_blend_space` checks blends sampled over the whole space; and
:func:`library_findings` does both for every gesture among many takes.
"""

from .align import Alignment as Alignment
from .align import align_takes as align_takes
from .blend import Blender as Blender
from .blend import blend as blend
from .blend import blender as blender
from .consistency import check_consistency as check_consistency
from .events import JointMotion as JointMotion
from .events import MotionSettings as MotionSettings
from .events import joint_motions as joint_motions
from .exceptions import BlendError as BlendError
from .exceptions import InconsistentTakesError as InconsistentTakesError
from .exceptions import ParameterError as ParameterError
from .gesture_findings import DEFAULT_BLEND_GRID as DEFAULT_BLEND_GRID
from .gesture_findings import library_findings as library_findings
from .grid import BlendSpaceReport as BlendSpaceReport
from .grid import validate_blend_space as validate_blend_space
from .interpolate import Weights as Weights
from .interpolate import weighted_rotation_mean as weighted_rotation_mean
from .interpolate import weights_for as weights_for
from .space import BlendSpace as BlendSpace
from .space import blend_space as blend_space

__all__ = [
    "DEFAULT_BLEND_GRID", "Alignment", "BlendError", "BlendSpace", "BlendSpaceReport", "Blender",
    "InconsistentTakesError", "JointMotion", "MotionSettings", "ParameterError", "Weights",
    "align_takes", "blend", "blend_space", "blender", "check_consistency", "joint_motions",
    "library_findings", "validate_blend_space", "weighted_rotation_mean", "weights_for",
]
