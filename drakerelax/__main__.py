"""``python -m drakerelax`` is the ``drakerelax`` command."""

import sys

from drakerelax.cli import main

sys.exit(main())
