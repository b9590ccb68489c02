"""The errors of rendering: what the command line turns into one line and exit code 2."""

from __future__ import annotations

from gesturelab.model.exceptions import GestureLabError


class RenderError(GestureLabError):
    """A take could not be rendered or its video could not be written."""


class GLUnavailableError(RenderError):
    """No offscreen OpenGL backend works on this machine.

    The message names each backend tried, why it failed, and what to install.
    """

    def __init__(self, failures: dict[str, str]) -> None:
        self.failures = dict(failures)
        tried = "; ".join(f"{name}: {why}" for name, why in self.failures.items())
        super().__init__(
            f"no offscreen OpenGL backend works ({tried}). Install Mesa's EGL "
            f"(Debian: apt-get install libegl1 libgl1-mesa-dri) or OSMesa (Debian: apt-get "
            f"install libosmesa6), or set MUJOCO_GL to a backend that works here")
