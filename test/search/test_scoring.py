"""Eq. (3): the per-attempt score."""

import numpy as np
import pytest

from masl_ros.search.scoring import Scoring
from masl_ros.trial import AttemptResult, Outcome


def success(time_s, mean_force_n=0.0):
    return AttemptResult(Outcome.SUCCESS, time_s=time_s, mean_force_n=mean_force_n)


@pytest.mark.parametrize('beta, time_s, force_n, expected', [
    (1.0, 2.5, 40.0, 0.75),                    # 1 - 2.5 / 10; force ignored
    (0.0, 2.5, 20.0, 0.6),                     # 1 - 20 / 50; time ignored
    (0.5, 5.0, 10.0, 0.5 * 0.5 + 0.5 * 0.8),   # both terms weighted
    (0.7, 0.0, 0.0, 1.0),                      # instant and force-free
])
def test_score_of_known_time_force_and_beta(beta, time_s, force_n, expected):
    scoring = Scoring(beta=beta, t_max_s=10.0, f_max_n=50.0)
    assert scoring.score(success(time_s, force_n)) == pytest.approx(expected)


def test_score_is_clipped_to_unit_interval():
    scoring = Scoring(beta=0.5, t_max_s=10.0, f_max_n=50.0)
    assert scoring.score(success(30.0, 200.0)) == 0.0


@pytest.mark.parametrize('outcome', [o for o in Outcome if o is not Outcome.SUCCESS])
def test_failed_or_invalid_attempt_scores_zero(outcome):
    scoring = Scoring(beta=1.0, t_max_s=10.0, f_max_n=50.0)
    assert scoring.score(AttemptResult(outcome, time_s=0.1)) == 0.0


def test_vectorised_scores_match_single_scores():
    scoring = Scoring(beta=0.8, t_max_s=10.0, f_max_n=50.0)
    results = [success(1.0, 5.0), AttemptResult(Outcome.TIMEOUT, 10.0, 9.0), success(7.0, 30.0)]
    scores = scoring.scores([r.outcome for r in results], [r.time_s for r in results],
                            [r.mean_force_n for r in results])
    np.testing.assert_allclose(scores, [scoring.score(r) for r in results])


def test_successful_attempt_with_non_finite_time_is_refused():
    scoring = Scoring(beta=1.0, t_max_s=10.0, f_max_n=50.0)
    with pytest.raises(ValueError, match='time_s'):
        scoring.score(success(float('nan')))


@pytest.mark.parametrize('outcome', [Outcome.TIMEOUT, Outcome.FORCE_LIMIT, Outcome.ERROR])
def test_a_failure_counts_as_t_max_in_expected_times(outcome):
    scoring = Scoring(beta=1.0, t_max_s=10.0, f_max_n=50.0)
    assert scoring.counted_time_s(AttemptResult(outcome, time_s=3.0)) == 10.0
    assert scoring.counted_time_s(success(3.0)) == 3.0


def test_bad_parameters_are_all_named():
    with pytest.raises(ValueError) as error:
        Scoring(beta=1.5, t_max_s=0.0, f_max_n=float('inf'))
    for name in ('beta', 't_max_s', 'f_max_n'):
        assert name in str(error.value)
