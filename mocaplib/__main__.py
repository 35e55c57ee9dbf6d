"""``python -m mocaplib ...``: the command line (see :mod:`mocaplib.cli`)."""

import sys

try:
    from .cli import main

    status = main()
except KeyboardInterrupt:  # Ctrl-C while the modules are still loading
    print("mocaplib: interrupted", file=sys.stderr)
    status = 130
sys.exit(status)
