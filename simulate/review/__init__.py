"""The review site: a validation run's verdicts, videos and plots as static pages.

:func:`build_review` writes the site (``validate PATH... --report DIR`` and
``gesturelab report PATH... --out DIR`` call it); :func:`take_series` gives
the per-frame series the checks measured (what the plots show).
"""

from .gesture_view import BlendMap as BlendMap
from .gesture_view import GestureView as GestureView
from .gesture_view import gesture_view as gesture_view
from .keys import Manifest as Manifest
from .series import Series as Series
from .series import TakeSeries as TakeSeries
from .series import take_series as take_series
from .site import ReviewSite as ReviewSite
from .site import build_review as build_review

__all__ = ["BlendMap", "GestureView", "Manifest", "ReviewSite", "Series", "TakeSeries",
           "build_review", "gesture_view", "take_series"]
