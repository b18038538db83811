"""Specification of an attempt on the cell: reset, determinism, invalid genes, ticks."""

import numpy as np
import pytest

from masl_ros.genes import Primitive, stage_genes
from masl_ros.sim.cell import Cell, CellState
from masl_ros.tasks.presets import valve_body_reference_genes
from masl_ros.trial import Outcome


def test_same_seed_and_genes_give_the_same_result(cell):
    genes = valve_body_reference_genes()
    first = cell.run_attempt(genes, 7)
    cell.run_attempt(genes, 8)
    assert cell.run_attempt(genes, 7) == first


def test_other_seeds_scatter_the_time(cell):
    genes = valve_body_reference_genes()
    times = {cell.run_attempt(genes, seed).time_s for seed in range(5)}
    assert len(times) == 5


@pytest.mark.parametrize('genes, words', [
    ([1.0] * 21, '21 elements'),
    (np.full(20, np.nan), 'not finite'),
    (np.r_[9.0, np.zeros(19)], 'unknown'),
])
def test_invalid_genes_are_a_failed_attempt_with_a_reason_not_an_exception(cell, genes, words):
    result = cell.run_attempt(genes, 0)
    assert result.outcome is Outcome.INVALID_PARAMETERS
    assert words in result.detail
    assert result.time_s == 0.0


def test_on_tick_sees_time_tool_wrench_and_joint_state(cell):
    states = []
    result = cell.run_attempt(valve_body_reference_genes(), 1, on_tick=states.append)
    assert all(isinstance(state, CellState) for state in states)
    assert len(states[0].wrench_tool) == 6
    assert states[0].joint_names == tuple(f'joint_{i}' for i in range(1, 7))
    assert len(states[-1].joint_positions_rad) == len(states[-1].joint_velocities_rad_s) == 6
    times = [state.time_s for state in states]
    assert times == sorted(times) and times[-1] <= result.time_s


def test_two_cells_in_one_process_do_not_interfere(cell):
    other = Cell(task='valve_body')
    try:
        genes = valve_body_reference_genes()
        expected = cell.run_attempt(genes, 3)
        assert other.run_attempt(genes, 3) == expected
    finally:
        other.close()


def test_a_joint_target_beyond_its_limit_stops_the_attempt_with_error_and_says_which(cell):
    # Three half-turn spins of the tool add up to 3 pi rad on joint 6 (limit 400 deg).
    spin = stage_genes(Primitive.LINEAR_MOVE, stop_force_n=50.0, timeout_s=5.0,
                       force_limit_n=100.0, torque_limit_nm=5.0, direction_z=-1.0,
                       distance_m=0.005, speed_m_s=0.005, rotation_rad=np.pi)
    result = cell.run_attempt(np.concatenate([spin] * 3), 0)
    assert result.outcome is Outcome.ERROR
    assert result.stages_completed == 2
    assert result.detail.startswith('stage 2: joint limit: joint_6 target 6.98')
    assert 'outside its limits [-6.981, 6.981] rad' in result.detail
    assert result.time_s > 2.0


def test_a_task_starting_the_part_in_contact_is_refused():
    touching = Cell(task='valve_body', approach_gap_m=-0.0005)
    try:
        with pytest.raises(RuntimeError, match='in contact.*free space'):
            touching.run_attempt(valve_body_reference_genes(), 0)
    finally:
        touching.close()
