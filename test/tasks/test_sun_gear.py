"""Specification of the sun gear: spiral into the hub, rotational search to mesh, real physics."""

import math

import numpy as np
import pybullet
import pytest

from masl_ros.genes import validate_genes
from masl_ros.sim.cell import Cell
from masl_ros.tasks import get_task, task_names
from masl_ros.tasks.presets import sun_gear_reference_genes
from masl_ros.tasks.sun_gear import SUN_PITCH_RAD
from masl_ros.trial import Outcome

SPIRAL_RADIUS_M = 6   # stage 0 element 6
RANGE_RAD = 26        # stage 1 element 6: rotational search range
SPEED_RAD_S = 27      # stage 1 element 7: rotational speed


@pytest.fixture(scope='module')
def sun_gear():
    cell = Cell(task='sun_gear')
    yield cell
    cell.close()


def fixed_start_cell(offset_xy_m=(0.0, 0.0), rotation_rad=0.0):
    """Return a sun-gear cell whose every attempt starts at the given offset and rotation."""
    return Cell(task='sun_gear', offset_range_m=0.0, rotation_range_rad=0.0,
                nominal_offset_xy_m=offset_xy_m, nominal_rotation_rad=rotation_rad)


def run_once(cell, genes):
    try:
        return cell.run_attempt(genes, 0)
    finally:
        cell.close()


def test_reference_genes_mesh_the_sun_in_80_percent_of_20_seeded_attempts(sun_gear):
    # default uncertainty: +-1 mm on x and y, +-0.3 rad about z (more than a tooth pitch);
    # measured on seeds 0-99: see docs/genes.md
    task = sun_gear.task
    assert task.options.rotation_range_rad > SUN_PITCH_RAD
    results = [sun_gear.run_attempt(sun_gear_reference_genes(), seed) for seed in range(20)]
    successes = [result for result in results if result.succeeded]
    assert len(successes) >= 16, [r.detail for r in results if not r.succeeded]
    assert all(result.stages_completed == 2 for result in successes)
    times = [result.time_s for result in successes]
    assert 1.0 < np.mean(times) < 8.0
    assert np.std(times) > 0.1


def test_reference_genes_are_a_spiral_then_a_rotational_search_at_5_n():
    stages = validate_genes(sun_gear_reference_genes())
    assert [stage.primitive.name for stage in stages] == ['SPIRAL_SEARCH', 'RADIAL_SEARCH']
    assert stages[0].params['force_n'] == stages[1].params['force_n'] == 5.0
    # the search covers a whole tooth pitch: every start rotation has a mesh within reach
    assert stages[1].params['range_rad'] > SUN_PITCH_RAD


@pytest.mark.parametrize('rotation_rad, meshes', [
    (0.0, True),                     # the home rotation meshes all three planets
    (SUN_PITCH_RAD / 2.0, False),    # half a tooth off: teeth stand on teeth
    (SUN_PITCH_RAD, True),           # one tooth on: the next tooth meshes
])
def test_only_a_meshing_rotation_goes_into_the_planets(rotation_rad, meshes):
    genes = sun_gear_reference_genes()
    genes[RANGE_RAD] = 0.02     # practically no rotational search ...
    genes[SPEED_RAD_S] = 0.05   # ... for 2.4 s, time to drop in
    result = run_once(fixed_start_cell(rotation_rad=rotation_rad), genes)
    assert result.succeeded is meshes, result.detail
    assert result.stages_completed == (2 if meshes else 1)


def test_a_rotational_search_too_small_for_the_rotation_is_exhausted():
    genes = sun_gear_reference_genes()
    genes[RANGE_RAD] = 0.05   # +-0.025 rad, short of the half pitch (0.101 rad) it is off
    result = run_once(fixed_start_cell(rotation_rad=SUN_PITCH_RAD / 2.0), genes)
    assert result.outcome is Outcome.SEARCH_EXHAUSTED
    assert result.stages_completed == 1   # the spiral found the hub; the mesh was missed
    assert result.detail == 'stage 1: search pattern exhausted'


def test_a_spiral_too_small_for_the_offset_misses_the_hub():
    genes = sun_gear_reference_genes()
    genes[SPIRAL_RADIUS_M] = 0.0005   # the start is 1 mm off the hub's axis
    result = run_once(fixed_start_cell(offset_xy_m=(0.001, 0.0)), genes)
    assert result.outcome is Outcome.SEARCH_EXHAUSTED
    assert result.detail == 'stage 0: search pattern exhausted'


@pytest.mark.parametrize('torque_share, turns', [(2.0, True), (0.5, False)])
def test_planets_turn_on_their_pins_against_their_friction(sun_gear, torque_share, turns):
    cell = sun_gear
    cell.reset(np.random.default_rng(0))
    planet = cell.task.planets[0]
    torque_nm = torque_share * cell.task.options.planet_friction_nm
    for _ in range(120):   # 0.5 s
        pybullet.applyExternalTorque(planet, 0, [0.0, 0.0, torque_nm], pybullet.WORLD_FRAME,
                                     physicsClientId=cell.client)
        pybullet.stepSimulation(physicsClientId=cell.client)
    turned_rad = cell.task.planet_rotations_rad(cell.client)
    assert (abs(turned_rad[0]) > 0.1) is turns, turned_rad
    assert turned_rad[1:] == pytest.approx([0.0, 0.0], abs=1e-6)


def test_the_sun_gear_is_a_task_plug_in_looked_up_by_name():
    assert {'pentagon_puzzle', 'sun_gear', 'valve_body'} <= set(task_names())
    task = get_task('sun_gear', module_m=0.0015)
    assert task.centre_distance_m == pytest.approx(0.0015 * (31 + 15) / 2)
    assert task.tooth_width_m == pytest.approx((math.pi * 0.0015 - 0.001) / 2)
    assert task.hub_radius_m == pytest.approx(0.0015 * 33 / 2 + 0.0003)


@pytest.mark.parametrize('options, message', [
    ({'backlash_m': 0.004}, 'leaves no teeth'),
    ({'module_m': 0.0}, 'module_m'),
    ({'rotation_range_rad': -0.1}, 'rotation_range_rad'),
    ({'planet_friction_nm': -0.01}, 'planet_friction_nm'),
    ({'insertion_depth_m': 0.006}, 'insertion_depth_m'),
    ({'sun_length_m': 0.003}, 'too short'),
    ({'offset_range_m': 'wide'}, "offset_range_m = 'wide' is not allowed: a finite number"),
])
def test_task_options_are_checked(options, message):
    with pytest.raises(ValueError, match=message):
        get_task('sun_gear', **options)
