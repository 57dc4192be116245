"""``python -m mpao``: the ``mpao`` command line."""

import sys

from .cli import main

sys.exit(main())
