"""``python -m orthoglide.cli``: the same as the ``orthoglide`` command."""

import sys

from .app import main

sys.exit(main())
