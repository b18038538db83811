"""
Each task's hand-tuned reference genes (the grandparents) and the valve body's search preset.

Pure data, no physics: the PC side (driver, model) reads its defaults here.
"""

import numpy as np

from masl_ros.genes import Primitive, sequence_bounds, stage_genes, STAGE_LENGTH


def valve_body_reference_genes():
    """Return a hand-tuned one-stage spiral search for the valve body (the grandparent)."""
    return stage_genes(Primitive.SPIRAL_SEARCH, force_n=5.0, timeout_s=10.0,
                       force_limit_n=60.0, torque_limit_nm=3.0, depth_m=0.003,
                       radius_m=0.006, speed_m_s=0.02, turns=6.0)


def pentagon_reference_genes(rotation_offset_rad=0.0):
    """
    Return a hand-written 3-stage sequence for the puzzle (the grandparent), 60 floats.

    Stage 0, linear move: 0.5 mm toward the housing while rotating by
    ``rotation_offset_rad`` (the learned start correction; none by default). Stage 1,
    spiral at 5 N into the lip (3 mm: the remaining 0.5 mm gap plus 2.5 mm down the 3 mm
    lip). Stage 2, radial search at 5 N, +-0.3 rad at 1 rad/s, 3 sweeps, no hopping,
    until 1.5 mm further (1 mm into the pocket).
    """
    return np.concatenate([
        stage_genes(Primitive.LINEAR_MOVE, stop_force_n=2.0, timeout_s=2.0,
                    force_limit_n=30.0, torque_limit_nm=3.0, direction_z=1.0,
                    distance_m=0.0005, speed_m_s=0.01, rotation_rad=rotation_offset_rad),
        stage_genes(Primitive.SPIRAL_SEARCH, force_n=5.0, timeout_s=10.0,
                    force_limit_n=60.0, torque_limit_nm=3.0, depth_m=0.003,
                    radius_m=0.004, speed_m_s=0.02, turns=4.0),
        stage_genes(Primitive.RADIAL_SEARCH, force_n=5.0, timeout_s=10.0,
                    force_limit_n=60.0, torque_limit_nm=5.0, depth_m=0.0015,
                    range_rad=0.6, speed_rad_s=1.0, hop_amplitude_m=0.0,
                    hop_frequency_hz=0.0, sweeps=3.0),
    ])


def sun_gear_reference_genes():
    """
    Return a hand-written 2-stage sequence for the sun gear (the grandparent), 40 floats.

    Stage 0, spiral at 5 N into the hub's opening: 2.5 mm (the 1 mm gap plus 1.5 mm of the
    2 mm hub), radius 2 mm (the start offsets reach 1.41 mm) in 8 turns (0.25 mm pitch,
    under the opening's 0.6 mm clearance) at 10 mm/s. Stage 1, rotational search at 5 N,
    +-0.125 rad (more than half a tooth pitch, 0.101 rad, either way) at 0.5 rad/s,
    3 sweeps, no hopping, until 2.5 mm further (the 0.8 mm left to the planets plus
    1.7 mm into the mesh).
    """
    return np.concatenate([
        stage_genes(Primitive.SPIRAL_SEARCH, force_n=5.0, timeout_s=10.0,
                    force_limit_n=60.0, torque_limit_nm=3.0, depth_m=0.0025,
                    radius_m=0.002, speed_m_s=0.01, turns=8.0),
        stage_genes(Primitive.RADIAL_SEARCH, force_n=5.0, timeout_s=10.0,
                    force_limit_n=60.0, torque_limit_nm=3.0, depth_m=0.0025,
                    range_rad=0.25, speed_rad_s=0.5, hop_amplitude_m=0.0,
                    hop_frequency_hz=0.0, sweeps=3.0),
    ])


# Valve body (Fig. 3-4): one spiral stage; force, radius, speed and turns evolve.
VALVE_BODY_EVOLVED = {'force_n': 1, 'radius_m': 6, 'speed_m_s': 7, 'turns': 8}
VALVE_BODY_SIGMA0 = {'force_n': 3.0, 'radius_m': 0.002, 'speed_m_s': 0.005, 'turns': 1.5}


def valve_body_ga_parameters() -> dict:
    """Return the GA's gene vectors for the valve-body study (names as in GAConfig)."""
    lo, hi = sequence_bounds([Primitive.SPIRAL_SEARCH])
    mutable = np.zeros(STAGE_LENGTH, dtype=bool)
    sigma0 = np.zeros(STAGE_LENGTH)
    for name, index in VALVE_BODY_EVOLVED.items():
        mutable[index] = True
        sigma0[index] = VALVE_BODY_SIGMA0[name]
    return {'lo': lo, 'hi': hi, 'mutable': mutable, 'sigma0': sigma0,
            'grandparent': valve_body_reference_genes()}


def random_valve_body_genes(rng: np.random.Generator, n: int) -> np.ndarray:
    """Return ``n`` valid valve-body sequences: the grandparent with its evolved genes redrawn."""
    study = valve_body_ga_parameters()
    genes = np.tile(study['grandparent'], (n, 1))
    mutable = study['mutable']
    genes[:, mutable] = rng.uniform(study['lo'][mutable], study['hi'][mutable],
                                    size=(n, int(mutable.sum())))
    return genes
