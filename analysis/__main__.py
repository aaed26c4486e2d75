"""``python -m analysis``: the ``zmpbench`` command (:func:`analysis.cli.main`)."""

import sys

from analysis.cli import main

if __name__ == "__main__":
    sys.exit(main())
