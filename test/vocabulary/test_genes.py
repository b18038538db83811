"""Specification of the gene layout and its validator."""

import math

import numpy as np
import pytest

from masl_ros.genes import (GeneError, LAYOUT, Primitive, sequence_bounds, stage_bounds,
                            stage_genes, STAGE_LENGTH, USED_LENGTH, validate_genes)
from masl_ros.tasks.presets import valve_body_reference_genes


def test_a_stage_is_twenty_floats_with_at_most_fifteen_used():
    assert STAGE_LENGTH == 20
    for primitive, elements in LAYOUT.items():
        indices = [element.index for element in elements]
        assert len(set(indices)) == len(indices)
        assert max(indices) < USED_LENGTH
        lo, hi = stage_bounds(primitive)
        assert lo.shape == hi.shape == (20,)
        assert np.all(lo[USED_LENGTH:] == 0) and np.all(hi[USED_LENGTH:] == 0)
        assert lo[0] == hi[0] == int(primitive)


def test_sequence_bounds_chain_stage_bounds_in_order():
    primitives = [Primitive.LINEAR_MOVE, Primitive.SPIRAL_SEARCH, Primitive.RADIAL_SEARCH]
    lo, hi = sequence_bounds(primitives)
    assert lo.shape == (60,)
    for number, primitive in enumerate(primitives):
        stage_lo, stage_hi = stage_bounds(primitive)
        np.testing.assert_array_equal(lo[20 * number:20 * (number + 1)], stage_lo)
        np.testing.assert_array_equal(hi[20 * number:20 * (number + 1)], stage_hi)


def test_reference_genes_are_a_valid_spiral_stage():
    (stage,) = validate_genes(valve_body_reference_genes())
    assert stage.primitive is Primitive.SPIRAL_SEARCH
    assert stage.params['force_n'] == 5.0


def test_sixty_floats_are_three_stages_in_order():
    genes = np.concatenate([
        stage_genes(Primitive.LINEAR_MOVE, stop_force_n=5, timeout_s=2, force_limit_n=50,
                    torque_limit_nm=2, direction_z=1, distance_m=0.01, speed_m_s=0.01),
        valve_body_reference_genes(),
        stage_genes(Primitive.RADIAL_SEARCH, force_n=5, timeout_s=5, force_limit_n=50,
                    torque_limit_nm=2, depth_m=0.002, range_rad=1, speed_rad_s=1, sweeps=2)])
    stages = validate_genes(genes)
    assert [s.primitive for s in stages] == [Primitive.LINEAR_MOVE, Primitive.SPIRAL_SEARCH,
                                             Primitive.RADIAL_SEARCH]


def _reference_with(index, value):
    genes = valve_body_reference_genes()
    genes[index] = value
    return genes


@pytest.mark.parametrize('genes, message', [
    (np.zeros(19), 'gene vector has 19 elements; need a positive multiple of 20'),
    (np.zeros(0), 'gene vector has 0 elements'),
    (['a'] * 20, 'gene vector is not an array of floats'),
    (np.r_[math.nan, np.zeros(19)],
     'stage 0 element 0 (primitive id) = nan is not finite; allowed 1 (spiral_search), '
     '2 (linear_move), 3 (radial_search)'),
    (_reference_with(0, 7.0), 'stage 0 element 0 (primitive id) = 7.0 is unknown; allowed 1 '),
    (_reference_with(0, 1.5), 'element 0 (primitive id) = 1.5 is unknown'),
    (_reference_with(7, math.nan),
     'stage 0 element 7 (speed_m_s) = nan is not finite; allowed [0.001, 0.05] for '
     'spiral_search'),
    (_reference_with(2, math.inf), 'element 2 (timeout_s) = inf is not finite; allowed [0.1, 30]'),
    (_reference_with(6, 0.5),
     'stage 0 element 6 (radius_m) = 0.5 is outside the range; allowed [0.0005, 0.02] for '
     'spiral_search'),
    (_reference_with(1, -1.0), 'element 1 (force_n) = -1.0 is outside the range; allowed [1, 40]'),
    (_reference_with(17, 1.0), 'element 17 (reserved) = 1.0 is outside the range; allowed [0, 0]'),
    (_reference_with(12, 1.0), 'element 12 (unused) = 1.0 is outside the range; allowed [0, 0]'),
    (_reference_with(3, 5.0),
     'stage 0 element 3 (force_limit_n) = 5.0 must exceed element 1 (force_n) = 5.0; '
     'allowed (5, 150] for spiral_search'),
])
def test_validator_rejects_bad_vectors_naming_element_value_and_allowed_range(genes, message):
    with pytest.raises(GeneError) as error:
        validate_genes(genes)
    assert message in str(error.value)


def test_values_in_reasons_are_plain_numbers_not_numpy_reprs():
    genes = np.float32(_reference_with(6, 0.5))
    with pytest.raises(GeneError) as error:
        validate_genes(genes)
    assert 'np.' not in str(error.value) and '= 0.5 ' in str(error.value)


def test_a_bad_second_stage_is_named():
    genes = np.concatenate([valve_body_reference_genes(), _reference_with(8, 100.0)])
    with pytest.raises(GeneError, match=r'stage 1 element 8 \(turns\)'):
        validate_genes(genes)


def test_linear_move_needs_a_direction():
    genes = stage_genes(Primitive.LINEAR_MOVE, stop_force_n=5, timeout_s=2, force_limit_n=50,
                        torque_limit_nm=2, distance_m=0.01, speed_m_s=0.01)
    with pytest.raises(GeneError, match=r'elements 6-8 \(direction_x, direction_y, '
                       r'direction_z\) = \(0.0, 0.0, 0.0\) have norm 0; allowed norm >= 0.1'):
        validate_genes(genes)


def test_stage_genes_rejects_unknown_parameter_names():
    with pytest.raises(GeneError, match='no parameter'):
        stage_genes(Primitive.SPIRAL_SEARCH, radius=0.01)
