"""gesturelab: physics validation for avatar gesture libraries.

The packages: :mod:`gesturelab.model` (what things are: the take, ``.gst``,
the H-Anim skeleton, the MuJoCo humanoid, bodies), :mod:`gesturelab.capture`
(motion in: the Flock of Birds, BVH) and :mod:`gesturelab.simulate` (doing
things with takes: checks, blending, retargeting, rendering, the command line).
"""



def __getattr__(name: str) -> str:
    """``__version__``, read from the installed metadata when asked (never at import)."""
    if name != "__version__":
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("gesturelab")
    except PackageNotFoundError:  # pragma: no cover - running from an uninstalled tree
        return "0+unknown"


__all__ = ["__version__"]
