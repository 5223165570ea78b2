"""Run the app: ``python -m app [--robot R] [--scenario S] [--host H] [--port P]``."""

import sys

from app.server import main

if __name__ == "__main__":
    sys.exit(main())
