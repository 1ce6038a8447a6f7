"""``python -m swimkit``: the command-line tool (the same as the ``swimkit`` script)."""

import sys

from .cli import main

sys.exit(main())
