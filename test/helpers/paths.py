"""Where the checkout is, and its own Python sources for the lint tests (never .venv or build)."""

import os

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LINTED = [os.path.join(REPO, path)
          for path in ('masl_ros', 'test', 'tools', 'benchmarks', 'setup.py')
          if os.path.exists(os.path.join(REPO, path))]
