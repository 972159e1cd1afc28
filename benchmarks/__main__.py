"""``python -m benchmarks``: the same as the ``wind-grid-bench`` console script."""

import sys

from .cli import main

sys.exit(main())
