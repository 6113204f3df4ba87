"""``python -m dualrotor_gym.cli``: the console script."""

import sys

from dualrotor_gym.cli import main

sys.exit(main())
