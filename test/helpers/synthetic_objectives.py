"""Synthetic noisy objectives with a known optimum, for specs of selection and verification."""

import numpy as np

from masl_ros.trial import AttemptResult, Outcome

T_MAX_S = 10.0


def failure_probability(x):
    """Return the cliff: faster with x, but failing more and more beyond x = 0.5."""
    return np.clip((x - 0.5) / 0.5, 0.0, 1.0)


def true_expected_time_s(x):
    """Return the exact expected time (failure = t_max) of the cliff; optimum 2.0 s at 0.5."""
    p = failure_probability(x)
    return (1.0 - p) * (3.0 - 2.0 * x) + p * T_MAX_S


def cliff(attempt):
    """Evaluate one attempt of the cliff: like pressing harder, faster until it trips."""
    x = attempt.genes[0]
    rng = np.random.default_rng(attempt.seed)
    if rng.uniform() < failure_probability(x):
        return AttemptResult(Outcome.FORCE_LIMIT, time_s=0.1)
    return AttemptResult(Outcome.SUCCESS, time_s=max(0.05, 3.0 - 2.0 * x + rng.normal(0, 0.3)))


BOWL_OPTIMUM = np.array([0.7, 0.3])


def bowl_true_time_s(genes):
    """Return the exact expected time of the bowl: 1 s at (0.7, 0.3), 5 s at (0.2, 0.8)."""
    genes = np.asarray(genes, dtype=float)
    return 1.0 + 8.0 * float(np.sum((genes[:2] - BOWL_OPTIMUM) ** 2))


def bowl(attempt):
    """Evaluate one attempt of a smooth 2-gene bowl with noise of 0.5 s; it never fails."""
    rng = np.random.default_rng(attempt.seed)
    time_s = bowl_true_time_s(attempt.genes) + rng.normal(0.0, 0.5)
    return AttemptResult(Outcome.SUCCESS, time_s=max(0.05, time_s))
