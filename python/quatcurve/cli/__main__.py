"""``python -m quatcurve.cli``: the same as the ``quatcurve`` command."""

import sys

from . import main

if __name__ == "__main__":
    sys.exit(main())
