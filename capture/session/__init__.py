"""The recording session: the variations to record, each take judged before the next one.

See :func:`run_session`; ``gesturelab capture session`` wires it to a Flock of
Birds (:class:`.studio.FlockStudio`, which imports the driver and pyserial) and
to gesturelab's checks (:mod:`gesturelab.simulate.cli.session`).
"""

from .drift import mounting_drift_deg, slip_findings
from .folder import SessionFolder, SessionState, scan_folder
from .grid import Variation, parse_grid_flag, parse_point_flag, plan_variations
from .log import LOG_NAME, LogRead, SessionLog, read_session_log
from .prompts import Prompter
from .runner import (
    GestureCheck,
    Judge,
    PreviewJob,
    PreviewMaker,
    SessionPlan,
    SessionSummary,
    capture_findings,
    run_session,
)
from .studio import Studio
from .verdict import Advice, Verdict

__all__ = [
    "LOG_NAME",
    "Advice",
    "GestureCheck",
    "Judge",
    "LogRead",
    "PreviewJob",
    "PreviewMaker",
    "Prompter",
    "SessionFolder",
    "SessionLog",
    "SessionPlan",
    "SessionState",
    "SessionSummary",
    "Studio",
    "Variation",
    "Verdict",
    "capture_findings",
    "mounting_drift_deg",
    "parse_grid_flag",
    "parse_point_flag",
    "plan_variations",
    "read_session_log",
    "run_session",
    "scan_folder",
    "slip_findings",
]
