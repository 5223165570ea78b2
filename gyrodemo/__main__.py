"""``python -m gyrodemo``: the same as the ``gyrodemo`` command."""

import sys

from gyrodemo.cli import main

sys.exit(main())
