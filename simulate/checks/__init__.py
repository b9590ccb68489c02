"""The checks a take is held to, each registered in :mod:`.registry`.

Importing this package registers the built-in checks; a new check is one
module ending in ``register(Check(...))`` plus its name in ``BUILTIN``.
"""

from . import contacts, gesture, joint_limit, limb_length, motion, torque, tracking
from .registry import (
    Check,
    GestureContext,
    TakeContext,
    all_checks,
    check_names,
    gesture_checks,
    get_check,
    register,
    run_gesture_checks,
    run_take_checks,
    take_checks,
)

#: The modules of the built-in checks (importing them registered their checks).
BUILTIN = (joint_limit, motion, torque, contacts, tracking, limb_length, gesture)

__all__ = ["BUILTIN", "Check", "GestureContext", "TakeContext", "all_checks", "check_names",
           "gesture_checks", "get_check", "register", "run_gesture_checks", "run_take_checks",
           "take_checks"]
