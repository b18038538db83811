"""Specification of the emulated IRC5 force control and the wrist F/T sensing."""

import numpy as np
import pytest

from masl_ros.genes import Primitive, stage_genes
from masl_ros.sim.cell import Cell
from masl_ros.trial import Outcome

SETTLED_AFTER_S = 0.8


@pytest.fixture(scope='module')
def flat_cell():
    # Start 15 mm beside the middle hole: the plug rests on flat body top.
    cell = Cell(offset_range_m=0.0, nominal_offset_xy_m=(0.0, 0.015))
    yield cell
    cell.close()


def _press(cell, force_n):
    """Press on the flat top with a spiral too small to move (r 0.5 mm); return (t, Fz)."""
    genes = stage_genes(Primitive.SPIRAL_SEARCH, force_n=force_n, timeout_s=1.5,
                        force_limit_n=100.0, torque_limit_nm=5.0, depth_m=0.03,
                        radius_m=0.0005, speed_m_s=0.001, turns=20.0)
    samples = []
    result = cell.run_attempt(genes, 0, on_tick=lambda state: samples.append(
        (state.time_s, state.wrench_tool[2])))
    return result, np.array(samples)


@pytest.mark.parametrize('force_n', [5.0, 20.0])
def test_pressing_force_settles_within_ten_percent_of_the_command(flat_cell, force_n):
    result, samples = _press(flat_cell, force_n)
    assert result.outcome is Outcome.TIMEOUT
    settled = samples[samples[:, 0] > SETTLED_AFTER_S, 1]
    assert np.all(np.abs(settled - force_n) <= 0.1 * force_n)
    assert abs(result.mean_force_n - force_n) < 0.2 * force_n


def test_sensor_reads_zero_in_free_space_after_the_tare(flat_cell):
    genes = stage_genes(Primitive.LINEAR_MOVE, stop_force_n=50.0, timeout_s=1.0,
                        force_limit_n=100.0, torque_limit_nm=5.0, direction_z=-1.0,
                        distance_m=0.005, speed_m_s=0.02)
    wrenches = []
    result = flat_cell.run_attempt(genes, 0, on_tick=lambda s: wrenches.append(s.wrench_tool))
    assert result.outcome is Outcome.SEARCH_EXHAUSTED   # moved up and away: not assembled
    # Only the tool's inertia as the move starts: below the Gamma's 1/40 N resolution x 4.
    assert np.max(np.abs(wrenches)) < 0.1


def test_force_supervision_stops_a_primitive_over_its_limit(flat_cell):
    genes = stage_genes(Primitive.LINEAR_MOVE, stop_force_n=100.0, timeout_s=2.0,
                        force_limit_n=10.0, torque_limit_nm=5.0, direction_z=1.0,
                        distance_m=0.01, speed_m_s=0.01)
    result = flat_cell.run_attempt(genes, 0)
    assert result.outcome is Outcome.FORCE_LIMIT
    assert 'exceeds the limit 10 N' in result.detail


def test_linear_move_ends_on_contact_force(flat_cell):
    genes = stage_genes(Primitive.LINEAR_MOVE, stop_force_n=3.0, timeout_s=2.0,
                        force_limit_n=60.0, torque_limit_nm=5.0, direction_z=1.0,
                        distance_m=0.01, speed_m_s=0.005)
    result = flat_cell.run_attempt(genes, 0)
    assert result.stages_completed == 1
    assert result.peak_force_n >= 3.0
    assert 'not assembled' in result.detail


def test_joint_speeds_stay_within_the_data_sheet(flat_cell):
    speeds = []
    genes = stage_genes(Primitive.LINEAR_MOVE, stop_force_n=50.0, timeout_s=1.0,
                        force_limit_n=100.0, torque_limit_nm=5.0, direction_x=1.0,
                        distance_m=0.05, speed_m_s=0.1, rotation_rad=3.0)
    flat_cell.run_attempt(genes, 0, on_tick=lambda s: speeds.append(s.joint_velocities_rad_s))
    limit = flat_cell.robot.max_speed_rad_s
    assert np.all(np.abs(speeds) <= limit * 1.01)
