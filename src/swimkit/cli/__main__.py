"""``python -m swimkit.cli``."""

import sys

from . import main

sys.exit(main())
