"""``python -m gesturelab.simulate.cli ...`` is ``gesturelab ...``."""

import sys

from .main import main

sys.exit(main())
