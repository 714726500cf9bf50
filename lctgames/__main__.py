"""``python -m lctgames``: the same as the ``lctgames`` console script."""

import sys

from lctgames.cli import main

sys.exit(main())
