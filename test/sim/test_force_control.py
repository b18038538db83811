"""Specification of the emulated IRC5 force control and the wrist F/T sensing."""

import numpy as np
import pytest

from masl_ros.genes import Primitive, stage_genes
from masl_ros.sim.cell import Cell, CellSettings
from masl_ros.sim.force_control import ForceControlSettings
from masl_ros.tasks.presets import valve_body_reference_genes
from masl_ros.trial import Outcome

SETTLED_AFTER_S = 0.8


# 18 mm beside the middle hole the plug rests on the flat top of one sector piece of the
# plate (docs/genes.md: where the plug spans a seam between pieces, contact spikes appear).
FLAT_OFFSET_XY_M = (0.0, 0.018)


@pytest.fixture(scope='module')
def flat_cell():
    cell = Cell(offset_range_m=0.0, nominal_offset_xy_m=FLAT_OFFSET_XY_M)
    yield cell
    cell.close()


def _press_bound_n(force_n):
    """Return the touch-down bound of an IRC5-like press: 1.5 x command + 2 N."""
    return 1.5 * force_n + 2.0


def _spiral_press(force_n, force_limit_n, torque_limit_nm, timeout_s=1.5):
    """Return a spiral too small to move (r 0.5 mm): it only presses on the flat top."""
    return stage_genes(Primitive.SPIRAL_SEARCH, force_n=force_n, timeout_s=timeout_s,
                       force_limit_n=force_limit_n, torque_limit_nm=torque_limit_nm,
                       depth_m=0.03, radius_m=0.0005, speed_m_s=0.001, turns=20.0)


def _press(cell, force_n):
    """Press on the flat top with a force limit far above the touch-down; return (t, Fz)."""
    genes = _spiral_press(force_n, force_limit_n=100.0, torque_limit_nm=5.0)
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
    # The attempt's mean force covers the feed (no force), the ramp and the hold.
    assert result.mean_force_n == pytest.approx(np.clip(samples[:, 1], 0.0, None).mean())
    assert 0.5 * force_n < result.mean_force_n < force_n


@pytest.mark.parametrize('force_n', [5.0, 20.0])
def test_the_press_touches_down_within_one_and_a_half_times_the_command(flat_cell, force_n):
    result, samples = _press(flat_cell, force_n)
    assert samples[:, 1].max() <= _press_bound_n(force_n)
    assert result.peak_force_n <= _press_bound_n(force_n)


@pytest.mark.parametrize('force_n', [5.0, 20.0])
def test_the_press_keeps_the_valve_body_touch_downs_within_bound_on_median(force_n):
    cell = Cell(task='valve_body')
    try:
        genes = valve_body_reference_genes()
        genes[1] = force_n
        peaks_n = [cell.run_attempt(genes, seed).peak_force_n for seed in range(10)]
    finally:
        cell.close()
    assert np.median(peaks_n) <= _press_bound_n(force_n), peaks_n


def test_the_press_feeds_at_the_approach_speed_until_contact(flat_cell):
    result, samples = _press(flat_cell, 20.0)
    settings = flat_cell.settings.force_control
    first_contact_s = samples[np.flatnonzero(samples[:, 1] >= settings.contact_force_n)[0], 0]
    gap_m = flat_cell.task.options.approach_gap_m
    # The gap closes at the approach speed (not at 20 N / damping = 33 mm/s).
    assert first_contact_s == pytest.approx(gap_m / settings.approach_speed_m_s, rel=0.25)
    ramp_end = samples[:, 0] <= first_contact_s + settings.ramp_time_s
    assert samples[ramp_end, 1].max() < 20.0 * 1.1


def test_without_the_press_a_bare_admittance_touch_down_overshoots_several_times():
    bare = CellSettings(force_control=ForceControlSettings(approach_speed_m_s=0.0))
    cell = Cell(offset_range_m=0.0, nominal_offset_xy_m=FLAT_OFFSET_XY_M, settings=bare)
    try:
        result, samples = _press(cell, 5.0)
    finally:
        cell.close()
    assert samples[:, 1].max() > 2.5 * 5.0


@pytest.mark.parametrize('name, value', [('approach_speed_m_s', -0.001),
                                         ('contact_force_n', 0.0), ('ramp_time_s', -1.0),
                                         ('damping_axial_n_s_m', 0.0)])
def test_force_control_settings_refuse_values_out_of_range(name, value):
    with pytest.raises(ValueError, match=name):
        ForceControlSettings(**{name: value})


def test_sensor_reads_zero_in_free_space_after_the_tare(flat_cell):
    genes = stage_genes(Primitive.LINEAR_MOVE, stop_force_n=50.0, timeout_s=1.0,
                        force_limit_n=100.0, torque_limit_nm=5.0, direction_z=-1.0,
                        distance_m=0.005, speed_m_s=0.02)
    wrenches = []
    result = flat_cell.run_attempt(genes, 0, on_tick=lambda s: wrenches.append(s.wrench_tool))
    assert result.outcome is Outcome.SEARCH_EXHAUSTED   # moved up and away: not assembled
    # Only the tool's inertia as the move starts: below the Gamma's 1/40 N resolution x 4.
    assert np.max(np.abs(wrenches)) < 0.1


def test_first_stage_tares_in_free_space_whatever_the_previous_zero(flat_cell):
    flat_cell.sensor.bias[:] = 7.0   # as if an earlier attempt had tared somewhere odd
    wrenches = []
    flat_cell.run_attempt(_spiral_press(5.0, force_limit_n=100.0, torque_limit_nm=5.0), 0,
                          on_tick=lambda s: wrenches.append(s.wrench_tool))
    np.testing.assert_allclose(wrenches[0], np.zeros(6), atol=1e-9)
    tool_weight_n = 0.137 * 9.81
    assert flat_cell.sensor.bias[2] == pytest.approx(-tool_weight_n, rel=0.01)


def test_a_stage_starting_in_contact_keeps_the_previous_zero(flat_cell):
    touch = stage_genes(Primitive.LINEAR_MOVE, stop_force_n=3.0, timeout_s=2.0,
                        force_limit_n=60.0, torque_limit_nm=5.0, direction_z=1.0,
                        distance_m=0.01, speed_m_s=0.005)
    genes = np.concatenate([touch, _spiral_press(5.0, force_limit_n=100.0,
                                                 torque_limit_nm=5.0, timeout_s=0.3)])
    forces_n = []
    result = flat_cell.run_attempt(genes, 0, on_tick=lambda s: forces_n.append(
        s.wrench_tool[2]))
    assert result.stages_completed == 1 and result.outcome is Outcome.TIMEOUT
    stop_tick = int(np.flatnonzero(np.array(forces_n) >= 3.0)[0])
    # Re-taring in contact would read 0 here; the kept zero reads the contact force.
    assert forces_n[stop_tick + 1] > 3.0


def test_force_supervision_ends_a_press_over_its_limit_with_force_limit(flat_cell):
    # The press ramps to 20 N with a slight overshoot (20.9 N); a limit of 20.5 N trips.
    result = flat_cell.run_attempt(_spiral_press(20.0, force_limit_n=20.5,
                                                 torque_limit_nm=5.0), 0)
    assert result.outcome is Outcome.FORCE_LIMIT
    assert result.detail.startswith('stage 0: force ')
    assert result.detail.endswith('N exceeds the limit 20.5 N')


def test_torque_supervision_ends_a_dragged_touch_down_with_force_limit(flat_cell):
    # A 20 N press while spiralling at 20 mm/s: friction (0.3 x 20 N) on the plug tip
    # is a moment at the wrist sensor of about 0.3-0.6 N·m.
    genes = stage_genes(Primitive.SPIRAL_SEARCH, force_n=20.0, timeout_s=1.0,
                        force_limit_n=150.0, torque_limit_nm=0.2, depth_m=0.03,
                        radius_m=0.01, speed_m_s=0.02, turns=3.0)
    result = flat_cell.run_attempt(genes, 0)
    assert result.outcome is Outcome.FORCE_LIMIT
    assert result.detail.startswith('stage 0: torque ')
    assert result.detail.endswith('N·m exceeds the limit 0.2 N·m')
    genes[4] = 5.0   # torque_limit_nm
    assert flat_cell.run_attempt(genes, 0).outcome is Outcome.TIMEOUT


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
