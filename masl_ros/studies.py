"""Study presets: the gene space, grandparent and mutation spread of each study of the paper."""

import numpy as np

from masl_ros.genes import Primitive, sequence_bounds, STAGE_LENGTH, valve_body_reference_genes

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
