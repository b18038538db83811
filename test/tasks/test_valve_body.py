"""Specification of the valve-body task: insertion by spiral search, with real physics."""

import numpy as np
import pytest

from masl_ros.sim.cell import Cell
from masl_ros.tasks import get_task, task_names
from masl_ros.tasks.presets import valve_body_reference_genes
from masl_ros.trial import Outcome

OFFSET_RANGE_M = 0.003    # lateral start offset, uniform on x and y: |offset| <= 4.2 mm
REFERENCE_RADIUS_M = valve_body_reference_genes()[6]


@pytest.fixture(scope='module')
def cell():
    cell = Cell(task='valve_body', offset_range_m=OFFSET_RANGE_M)
    yield cell
    cell.close()


def test_reference_genes_insert_the_plug_in_95_of_100_seeded_attempts(cell):
    assert OFFSET_RANGE_M * np.sqrt(2) < REFERENCE_RADIUS_M
    results = [cell.run_attempt(valve_body_reference_genes(), seed) for seed in range(100)]
    successes = sum(result.succeeded for result in results)
    assert successes >= 95, [r.detail for r in results if not r.succeeded]
    times = [result.time_s for result in results if result.succeeded]
    assert 0.2 < np.mean(times) < 5.0
    assert np.std(times) > 0.05


def test_a_spiral_smaller_than_the_offset_is_exhausted():
    cell = Cell(task='valve_body', offset_range_m=0.0, nominal_offset_xy_m=(0.004, 0.0))
    try:
        genes = valve_body_reference_genes()
        genes[6] = 0.002   # radius_m
        result = cell.run_attempt(genes, 0)
    finally:
        cell.close()
    assert result.outcome is Outcome.SEARCH_EXHAUSTED
    assert 'exhausted' in result.detail


def test_a_slower_spiral_takes_longer(cell):
    def mean_time(speed_m_s):
        genes = valve_body_reference_genes()
        genes[7] = speed_m_s
        results = [cell.run_attempt(genes, seed) for seed in range(20)]
        return np.mean([r.time_s for r in results if r.succeeded])

    assert mean_time(0.005) > 1.3 * mean_time(0.02)


def test_tasks_are_plug_ins_looked_up_by_name():
    assert 'valve_body' in task_names()
    assert get_task('valve_body', clearance_m=0.0005).hole_radius_m == pytest.approx(0.00625)
    with pytest.raises(ValueError, match='known tasks: .*valve_body'):
        get_task('gearbox')


def test_task_options_are_checked():
    with pytest.raises(ValueError, match='target_hole'):
        get_task('valve_body', target_hole=5)


@pytest.mark.parametrize('options, named', [
    ({'offset_range_m': float('nan')},
     'offset_range_m = nan is not allowed: a finite number (default 0.003)'),
    ({'clearance_m': 'wide'}, "clearance_m = 'wide' is not allowed: a finite number"),
    ({'clearance_m': True}, 'clearance_m = True is not allowed: a finite number'),
    ({'body_position': [0.5, 0.0]},
     'body_position = [0.5, 0.0] is not allowed: a list of 3 finite numbers '
     '(default [0.5, 0.0, 0.2])'),
    ({'body_position': 0.5}, 'body_position = 0.5 is not allowed: a list of 3 finite numbers'),
    ({'nominal_offset_xy_m': [0.0, float('inf')]}, 'nominal_offset_xy_m'),
    ({'target_hole': 1.5}, 'target_hole = 1.5 is not allowed: an integer (default 1)'),
], ids=['nan', 'string', 'bool', 'two-element-position', 'scalar-position', 'inf-element',
        'fractional-hole'])
def test_a_task_option_of_the_wrong_kind_is_refused_naming_it_and_what_is_allowed(
        options, named):
    with pytest.raises(ValueError) as error:
        get_task('valve_body', **options)
    assert named in str(error.value)


def test_an_integer_is_fine_for_a_float_option_and_a_tuple_for_a_list():
    task = get_task('valve_body', clearance_m=1, body_position=(0.5, 0, 0.2))
    assert task.hole_radius_m == pytest.approx(0.5 + 0.006)
