"""Entry point for ``python -m priorlib``."""

import sys

from priorlib.cli import main

sys.exit(main())
