"""Specification of the pentagonal puzzle: lip by spiral, pocket by radial search, real physics."""

import numpy as np
import pytest

from masl_ros.genes import validate_genes
from masl_ros.sim.cell import Cell
from masl_ros.tasks import get_task, task_names
from masl_ros.tasks.presets import pentagon_reference_genes
from masl_ros.trial import Outcome

RANGE_RAD = 46     # stage 2 element 6: radial search range
SPEED_RAD_S = 47   # stage 2 element 7: rotational speed


@pytest.fixture(scope='module')
def puzzle():
    cell = Cell(task='pentagon_puzzle')
    yield cell
    cell.close()


def fixed_offset_cell(rotation_rad):
    """Return a puzzle cell whose every attempt starts centred, rotated by ``rotation_rad``."""
    return Cell(task='pentagon_puzzle', offset_range_m=0.0, rotation_range_rad=0.0,
                nominal_rotation_rad=rotation_rad)


def test_reference_genes_assemble_the_puzzle_in_90_percent_of_50_seeded_attempts(puzzle):
    task = puzzle.task
    # default uncertainty: +-2 mm on x and y, +-0.35 rad about z; the stage 2 search
    # (+-0.3 rad) plus the pocket's tolerance covers the rotation
    assert task.options.rotation_range_rad < 0.3 + task.rotation_tolerance_rad
    results = [puzzle.run_attempt(pentagon_reference_genes(), seed) for seed in range(50)]
    successes = [result for result in results if result.succeeded]
    assert len(successes) >= 45, [r.detail for r in results if not r.succeeded]
    assert all(result.stages_completed == 3 for result in successes)
    times = [result.time_s for result in successes]
    assert 0.5 < np.mean(times) < 5.0
    assert np.std(times) > 0.1


def test_reference_genes_are_three_stages_linear_spiral_radial_at_5_n():
    stages = validate_genes(pentagon_reference_genes())
    assert [stage.primitive.name for stage in stages] == ['LINEAR_MOVE', 'SPIRAL_SEARCH',
                                                          'RADIAL_SEARCH']
    assert stages[1].params['force_n'] == stages[2].params['force_n'] == 5.0


def test_a_radial_search_range_too_small_for_the_rotational_offset_is_exhausted():
    cell = fixed_offset_cell(0.3)
    try:
        genes = pentagon_reference_genes()
        genes[RANGE_RAD] = 0.2   # +-0.1 rad: with the pocket's tolerance still short of 0.3
        result = cell.run_attempt(genes, 0)
    finally:
        cell.close()
    assert result.outcome is Outcome.SEARCH_EXHAUSTED
    assert result.stages_completed == 2   # the spiral found the lip; the pocket was missed
    assert result.detail == 'stage 2: search pattern exhausted'


@pytest.mark.parametrize('rotation_rad, compensation_rad, assembles', [
    (0.0, 0.0, True),     # matching rotation drops in without searching
    (0.2, 0.0, False),    # 11 degrees off: the ledge holds it
    (0.2, 0.2, True),     # stage 0 rotates it back (tool z points down: same sign)
])
def test_only_a_matching_rotation_enters_the_pocket(rotation_rad, compensation_rad, assembles):
    cell = fixed_offset_cell(rotation_rad)
    try:
        genes = pentagon_reference_genes(compensation_rad)
        genes[RANGE_RAD] = 0.02     # practically no rotational search ...
        genes[SPEED_RAD_S] = 0.05   # ... for 2.4 s, time to drop in
        result = cell.run_attempt(genes, 0)
    finally:
        cell.close()
    assert result.succeeded is assembles, result.detail


def test_the_puzzle_is_a_task_plug_in_looked_up_by_name():
    assert {'pentagon_puzzle', 'valve_body'} <= set(task_names())
    task = get_task('pentagon_puzzle', pocket_clearance_m=0.0012)
    assert task.options.pocket_inradius_m == pytest.approx(0.0086)
    assert np.degrees(task.rotation_tolerance_rad) == pytest.approx(6.42, abs=0.01)


@pytest.mark.parametrize('options, message', [
    ({'pocket_clearance_m': 0.006}, 'leaves no ledge'),
    ({'rotation_range_rad': -0.1}, 'rotation_range_rad'),
    ({'lip_clearance_m': 0.0}, 'lip_clearance_m'),
    ({'insertion_depth_m': 0.01}, 'insertion_depth_m'),
])
def test_task_options_are_checked(options, message):
    with pytest.raises(ValueError, match=message):
        get_task('pentagon_puzzle', **options)
