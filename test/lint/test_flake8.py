"""Lint: the code follows the ROS 2 flake8 settings (99 columns, single quotes, google imports)."""

import os

from ament_flake8.main import main_with_errors
import pytest

from helpers.paths import LINTED, REPO


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    rc, errors = main_with_errors(argv=['--config', os.path.join(REPO, '.flake8'), *LINTED])
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
