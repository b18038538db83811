"""The core's shared argument checks: counts are integers >= a minimum, and say so."""

import numpy as np
import pytest

from masl_ros.checks import check_count, count_problem


@pytest.mark.parametrize('value', [3, np.int64(3), 7])
def test_an_integer_at_or_above_the_minimum_is_a_count(value):
    assert count_problem('n', value, 3) == ''
    check_count('n', value, 3)


@pytest.mark.parametrize('value', [2, 3.0, True, '3', None, np.float64(4.0)])
def test_anything_else_is_named_with_what_is_allowed(value):
    assert count_problem('n_children', value, 3) == \
        f'n_children must be an integer >= 3, got {value!r}'


def test_a_raised_count_error_carries_the_reason_for_the_minimum():
    with pytest.raises(ValueError, match=r'n_seeds must be an integer >= 2 \(a standard error '
                                         r'needs two\), got 1'):
        check_count('n_seeds', 1, 2, why='a standard error needs two')
