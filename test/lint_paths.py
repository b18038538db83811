"""The project's own Python sources, for the lint tests (never the venv or build trees)."""

import os

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LINTED = [os.path.join(REPO, path)
          for path in ('masl_ros', 'test', 'tools', 'benchmarks', 'setup.py')
          if os.path.exists(os.path.join(REPO, path))]
