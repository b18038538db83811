"""
Specification of the physics outcomes that speed work must leave alone.

The reference genes of each task on seeds 0..99 with the default cell, as measured at
commit 96457be (before issue 9's speed changes: Newton IK, fixture multibodies):

- valve body: 100 of 100 inserted, time of the successes mean 1.471 s, sd 0.551 s;
- pentagon puzzle: 99 of 100 assembled, mean 1.968 s, sd 0.527 s.

A change that keeps the physics reproduces these to the last digit; one that alters the
contact dynamics redraws every attempt, so the bounds allow an independent redraw of 100
attempts: 3 standard errors of the difference of two such samples, sqrt(2) * 3 * SE, with
SE = sd / sqrt(n) for the mean, sd / sqrt(2 (n - 1)) for the sd, and for the success rate
the 3 failures in 100 that a rate of 0.99 gives within 3 SE (sqrt(0.99 * 0.01 / 100) = 0.01).
"""

import math

import numpy as np
import pytest

from masl_ros.genes import valve_body_reference_genes
from masl_ros.sim.cell import Cell
from masl_ros.tasks.pentagon_puzzle import pentagon_reference_genes

SEEDS = range(100)
# task -> (reference genes, successes, mean time s, sd of time s) at 96457be
REFERENCE = {
    'valve_body': (valve_body_reference_genes, 100, 1.4712, 0.5508),
    'pentagon_puzzle': (pentagon_reference_genes, 99, 1.9679, 0.5267),
}
ALLOWED_EXTRA_FAILURES = 3


def _times(task):
    genes = REFERENCE[task][0]()
    cell = Cell(task=task)
    try:
        results = [cell.run_attempt(genes, seed) for seed in SEEDS]
    finally:
        cell.close()
    return np.array([result.time_s for result in results if result.succeeded])


@pytest.fixture(scope='module', params=sorted(REFERENCE))
def outcome(request):
    return request.param, _times(request.param)


def test_the_success_rate_is_the_reference_one_within_3_standard_errors(outcome):
    task, times = outcome
    successes = REFERENCE[task][1]
    assert successes - ALLOWED_EXTRA_FAILURES <= times.size <= min(successes + 3, 100)


def test_the_time_to_success_has_the_reference_mean_and_spread(outcome):
    task, times = outcome
    _, successes, mean_s, sd_s = REFERENCE[task]
    mean_tolerance_s = math.sqrt(2) * 3 * sd_s / math.sqrt(successes)
    sd_tolerance_s = math.sqrt(2) * 3 * sd_s / math.sqrt(2 * (successes - 1))
    assert times.mean() == pytest.approx(mean_s, abs=mean_tolerance_s)
    assert times.std(ddof=1) == pytest.approx(sd_s, abs=sd_tolerance_s)
