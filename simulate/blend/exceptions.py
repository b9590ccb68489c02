"""The errors of blending: takes that cannot be blended, and requests outside the space."""

from __future__ import annotations

from gesturelab.model.exceptions import GestureLabError


class BlendError(GestureLabError, ValueError):
    """Takes that cannot be blended, or a blend that cannot be made from them."""


class InconsistentTakesError(BlendError):
    """Takes of one gesture that disagree in structure or shape (see the ``consistency`` check)."""


class ParameterError(BlendError):
    """Blend parameters that do not match the gesture's parameter space.

    The message names the parameters the gesture has and the range each spans.
    """
