"""Specification of the reference patterns of the three primitives."""

import math

import numpy as np
import pytest

from masl_ros.genes import Primitive, stage_genes, validate_genes
from masl_ros.sim.primitives import pattern_for, PATTERNS, SearchPattern

DT_S = 1.0 / 120.0


def _run(genes, max_ticks=100000):
    pattern = pattern_for(validate_genes(genes)[0])
    offsets = []
    while not pattern.exhausted and len(offsets) < max_ticks:
        offsets.append(pattern.advance(DT_S))
    return np.array(offsets)


def test_spiral_reaches_its_radius_in_its_turns_at_its_path_speed():
    genes = stage_genes(Primitive.SPIRAL_SEARCH, force_n=5, timeout_s=5, force_limit_n=50,
                        torque_limit_nm=2, depth_m=0.005, radius_m=0.006, speed_m_s=0.02,
                        turns=6)
    offsets = _run(genes)
    radii = np.hypot(offsets[:, 0], offsets[:, 1])
    assert math.isclose(radii[-1], 0.006, rel_tol=1e-9)
    assert np.all(np.diff(radii) >= 0)
    angle = np.unwrap(np.arctan2(offsets[:, 1], offsets[:, 0]))
    assert math.isclose(angle[-1] / (2 * math.pi), 6.0, rel_tol=1e-9)
    steps = np.linalg.norm(np.diff(offsets[:, :2], axis=0), axis=1)
    assert abs(np.median(steps) / DT_S - 0.02) < 0.001


def test_radial_search_sweeps_within_its_range_and_hops():
    genes = stage_genes(Primitive.RADIAL_SEARCH, force_n=5, timeout_s=5, force_limit_n=50,
                        torque_limit_nm=2, depth_m=0.002, range_rad=1.0, speed_rad_s=2.0,
                        hop_amplitude_m=0.001, hop_frequency_hz=4.0, sweeps=2)
    offsets = _run(genes)
    assert math.isclose(offsets[:, 3].max(), 0.5, abs_tol=1e-9)
    assert math.isclose(offsets[:, 3].min(), -0.5, abs_tol=1e-9)
    assert math.isclose(len(offsets) * DT_S, 2 * 2 * 1.0 / 2.0, abs_tol=2 * DT_S)
    assert math.isclose(np.abs(offsets[:, 2]).max(), 0.001, rel_tol=0.01)


def test_linear_move_goes_its_distance_along_the_normalised_direction_and_rotates():
    genes = stage_genes(Primitive.LINEAR_MOVE, stop_force_n=5, timeout_s=5, force_limit_n=50,
                        torque_limit_nm=2, direction_x=3.0 / 5.0, direction_z=-4.0 / 5.0,
                        distance_m=0.01, speed_m_s=0.01, rotation_rad=0.3)
    offsets = _run(genes)
    np.testing.assert_allclose(offsets[-1], [0.006, 0.0, -0.008, 0.3], atol=1e-12)
    assert math.isclose(len(offsets) * DT_S, 1.0, abs_tol=2 * DT_S)


def test_every_primitive_of_the_gene_layout_has_a_search_pattern():
    assert set(PATTERNS) == set(Primitive)
    assert all(issubclass(pattern, SearchPattern) for pattern in PATTERNS.values())


def test_a_pattern_without_advance_or_exhausted_cannot_be_built():
    class HalfDone(SearchPattern):
        presses = False

        def __init__(self, params):
            pass

        def advance(self, dt_s):
            return np.zeros(4)

    with pytest.raises(TypeError, match='exhausted'):
        HalfDone({})
