"""``python -m graspopt.cli``: the ``graspopt`` command."""

import sys

from . import main

sys.exit(main())
