"""Lint: docstrings follow pep257 as ament_pep257 checks them."""

from ament_pep257.main import main
import pytest

from helpers.paths import LINTED


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = main(argv=LINTED)
    assert rc == 0, 'Found code style errors / warnings'
