"""``python -m uavsearch.cli``."""

import sys

from . import main

sys.exit(main())
