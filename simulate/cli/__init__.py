"""gesturelab's command line, in one place: ``validate`` and ``gesturelab SUBCOMMAND``.

One module per command (``validate.py`` holds ``validate`` and ``info``,
``render.py``, ``blend.py``, ``retarget.py``, ``convert.py``, ``capture.py``,
``model.py``, ``cache.py``), each with ``add_X_arguments(parser)`` and
``run_X(args) -> exit code``; the values flags take are parsed by
:mod:`.arguments`, outputs are checked against inputs by :mod:`.outputs`, and
:func:`~.errors.run_guarded` (:mod:`.errors`) is the one error wrapper. The libraries
below (``gesturelab.model``, ``gesturelab.capture``, the rest of
``gesturelab.simulate``) never import argparse.
"""

from .errors import guarded, run_guarded
from .main import get_argument_parser, main, validate_main

__all__ = ["get_argument_parser", "guarded", "main", "run_guarded", "validate_main"]
