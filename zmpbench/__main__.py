"""``python -m zmpbench``: the ``zmpbench`` command (:func:`zmpbench.cli.main`)."""

import sys

from zmpbench.cli import main

if __name__ == "__main__":
    sys.exit(main())
