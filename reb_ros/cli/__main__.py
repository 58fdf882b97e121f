"""Run the ``reb`` command: ``python -m reb_ros.cli``."""

import sys

from reb_ros.cli import main

sys.exit(main())
