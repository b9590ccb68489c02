"""gesturelab: physics validation for avatar gesture libraries.

The packages: :mod:`gesturelab.model` (what things are: the take, ``.gst``,
the H-Anim skeleton, the MuJoCo humanoid, bodies), :mod:`gesturelab.capture`
(motion in: the Flock of Birds, BVH) and :mod:`gesturelab.simulate` (doing
things with takes: checks, blending, retargeting, rendering, the command line).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("gesturelab")
except PackageNotFoundError:  # pragma: no cover - running from an uninstalled tree
    __version__ = "0+unknown"

__all__ = ["__version__"]
