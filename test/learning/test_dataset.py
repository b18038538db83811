"""Logged attempts become one training sample per distinct gene sequence."""

import numpy as np
import pytest

from masl_ros.learning.dataset import group_repeats

GENES = np.array([[1.0, 2.0], [3.0, 4.0], [1.0, 2.0], [5.0, 6.0], [3.0, 4.0], [1.0, 2.0]])
PERFORMANCE = np.array([1.0, 2.0, 3.0, 4.0, 6.0, 5.0])


def test_repeats_of_one_sequence_become_one_row_in_first_logged_order():
    samples = group_repeats(GENES, PERFORMANCE)
    np.testing.assert_array_equal(samples.genes, [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    np.testing.assert_array_equal(samples.count, [3, 2, 1])
    assert samples.n_sequences == 3
    assert samples.n_attempts == 6


def test_mean_and_sample_standard_deviation_per_sequence():
    samples = group_repeats(GENES, PERFORMANCE)
    np.testing.assert_allclose(samples.mean, [3.0, 4.0, 4.0])
    # (1, 3, 5): deviations -2, 0, 2 -> variance 8 / (3 - 1) = 4; (2, 6): 8 / (2 - 1) = 8.
    np.testing.assert_allclose(samples.std[:2], [2.0, np.sqrt(8.0)])


def test_a_sequence_tried_once_has_no_standard_deviation_by_default():
    samples = group_repeats(GENES, PERFORMANCE)
    assert samples.ddof == 1
    assert np.isnan(samples.std[2])


def test_population_deviation_with_ddof_zero():
    samples = group_repeats(GENES, PERFORMANCE, ddof=0)
    np.testing.assert_allclose(samples.std, [np.sqrt(8.0 / 3.0), 2.0, 0.0])


def test_sequences_differing_in_one_element_stay_apart():
    genes = np.array([[1.0, 2.0], [1.0, 2.0 + 1e-12]])
    samples = group_repeats(genes, [0.5, 0.7])
    assert samples.n_sequences == 2


@pytest.mark.parametrize('genes, performance, message', [
    (np.ones(3), np.ones(3), '2-D'),
    (np.ones((3, 2)), np.ones(2), 'one value per attempt'),
    (np.array([[np.nan, 1.0]]), np.ones(1), 'genes must be finite'),
    (np.ones((1, 2)), np.array([np.inf]), 'performance must be finite'),
])
def test_bad_input_is_named(genes, performance, message):
    with pytest.raises(ValueError, match=message):
        group_repeats(genes, performance)


def test_ddof_other_than_zero_or_one_is_refused():
    with pytest.raises(ValueError, match='ddof'):
        group_repeats(GENES, PERFORMANCE, ddof=2)
