"""
Specification of the physics outcomes that speed work must leave alone.

The reference genes of each task on seeds 0..99 with the default cell, as measured at
commit 96457be (before the speed changes of 15ea6ff-9e8d73c: Newton IK, fixture multibodies):

- valve body: 100 of 100 inserted, time of the successes mean 1.471 s, sd 0.551 s; peak
  force of all attempts mean 7.57 N, sd 3.32 N;
- pentagon puzzle: 99 of 100 assembled, mean 1.968 s, sd 0.527 s; peak 11.88 N, sd 6.02 N.

A change that keeps the physics reproduces these to the last digit; one that alters the
contact dynamics redraws every attempt, so the bounds allow an independent redraw of 100
attempts: 3 standard errors of the difference of two such samples, sqrt(2) * 3 * SE, with
SE = sd / sqrt(n) for a mean, sd / sqrt(2 (n - 1)) for the sd, and for the success rate
the 3 failures in 100 that a rate of 0.99 gives within 3 SE (sqrt(0.99 * 0.01 / 100) = 0.01).
The peak force is the touch-down: a change of the contact model shows there first (a
contact breaking threshold of 2 mm instead of pybullet's default raised the valve body's
mean peak by 1.8 N, 3.8 SE, while success and time stayed within noise).
"""

import math

import numpy as np
import pytest

from masl_ros.sim.cell import Cell
from masl_ros.tasks.presets import pentagon_reference_genes, valve_body_reference_genes

SEEDS = range(100)
# task -> (reference genes, successes, mean and sd of time s, mean and sd of peak force N)
REFERENCE = {
    'valve_body': (valve_body_reference_genes, 100, 1.4712, 0.5508, 7.5664, 3.3231),
    'pentagon_puzzle': (pentagon_reference_genes, 99, 1.9679, 0.5267, 11.8760, 6.0189),
}
ALLOWED_EXTRA_FAILURES = 3


def redraw_tolerance(sd, count, of_sd=False):
    """Return 3 SE of the difference of two independent samples of ``count``."""
    return math.sqrt(2) * 3 * sd / math.sqrt(2 * (count - 1) if of_sd else count)


@pytest.fixture(scope='module', params=sorted(REFERENCE))
def outcome(request):
    task = request.param
    genes = REFERENCE[task][0]()
    cell = Cell(task=task)
    try:
        results = [cell.run_attempt(genes, seed) for seed in SEEDS]
    finally:
        cell.close()
    return task, results


def test_the_success_rate_is_the_reference_one_within_3_standard_errors(outcome):
    task, results = outcome
    successes = REFERENCE[task][1]
    assert (successes - ALLOWED_EXTRA_FAILURES <= sum(r.succeeded for r in results)
            <= min(successes + ALLOWED_EXTRA_FAILURES, len(SEEDS)))


def test_the_time_to_success_has_the_reference_mean_and_spread(outcome):
    task, results = outcome
    _, successes, mean_s, sd_s, _, _ = REFERENCE[task]
    times_s = np.array([result.time_s for result in results if result.succeeded])
    assert times_s.mean() == pytest.approx(mean_s, abs=redraw_tolerance(sd_s, successes))
    assert times_s.std(ddof=1) == pytest.approx(
        sd_s, abs=redraw_tolerance(sd_s, successes, of_sd=True))


def test_the_peak_force_has_the_reference_mean(outcome):
    task, results = outcome
    _, _, _, _, mean_n, sd_n = REFERENCE[task]
    peaks_n = np.array([result.peak_force_n for result in results])
    assert peaks_n.mean() == pytest.approx(mean_n, abs=redraw_tolerance(sd_n, len(peaks_n)))
