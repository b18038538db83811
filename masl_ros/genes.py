"""
The gene layout: a 20-float stage vector per search primitive, its bounds and validation.

A stage is 20 floats: element 0 is the primitive id, elements 1-14 its parameters
(at most 15 used), 15-19 reserved (must be 0). Stages chain: 60 floats are 3 stages run
in order. Every element has a finite range [lo, hi] per primitive; an unused element has
the range [0, 0]. ``docs/genes.md`` is the table in prose.
"""

from dataclasses import dataclass
import enum
import math

import numpy as np

STAGE_LENGTH = 20
USED_LENGTH = 15


class Primitive(enum.IntEnum):
    """Search primitives of the robot controller (Fig. 2 of the paper)."""

    SPIRAL_SEARCH = 1
    LINEAR_MOVE = 2
    RADIAL_SEARCH = 3


class GeneError(ValueError):
    """A gene vector the controller refuses; the message names element, value and range."""


@dataclass(frozen=True)
class Element:
    """One stage element: index, name (with unit suffix), bounds, meaning."""

    index: int
    name: str
    lo: float
    hi: float
    meaning: str


_COMMON = (
    Element(2, 'timeout_s', 0.1, 30.0, 'end with TIMEOUT after this simulated time'),
    Element(3, 'force_limit_n', 5.0, 150.0,
            'supervision: end with FORCE_LIMIT when |F| exceeds it'),
    Element(4, 'torque_limit_nm', 0.2, 5.0,
            'supervision: end with FORCE_LIMIT when |M| exceeds it'),
)
_PRESSED = (
    Element(1, 'force_n', 1.0, 40.0, 'commanded pressing force along the tool axis'),
) + _COMMON + (
    Element(5, 'depth_m', 0.0005, 0.03,
            'success when the tool has advanced this far along its axis from the start'),
)

LAYOUT = {
    Primitive.SPIRAL_SEARCH: _PRESSED + (
        Element(6, 'radius_m', 0.0005, 0.02, 'outer radius of the Archimedean spiral'),
        Element(7, 'speed_m_s', 0.001, 0.05, 'path speed along the spiral'),
        Element(8, 'turns', 0.5, 20.0,
                'turns to reach the radius (pitch = radius / turns); then exhausted'),
    ),
    Primitive.LINEAR_MOVE: (
        Element(1, 'stop_force_n', 0.5, 100.0,
                'end (done) when the contact force along the tool axis exceeds it'),
    ) + _COMMON + (
        Element(6, 'direction_x', -1.0, 1.0, 'move direction, tool frame (normalised)'),
        Element(7, 'direction_y', -1.0, 1.0, 'move direction, tool frame (normalised)'),
        Element(8, 'direction_z', -1.0, 1.0, 'move direction, tool frame (normalised)'),
        Element(9, 'distance_m', 0.0, 0.1, 'end (done) after this distance'),
        Element(10, 'speed_m_s', 0.001, 0.1, 'move speed'),
        Element(11, 'rotation_rad', -math.pi, math.pi,
                'tool rotation about its axis, spread over the move'),
    ),
    Primitive.RADIAL_SEARCH: _PRESSED + (
        Element(6, 'range_rad', 0.01, math.pi,
                'rotate back and forth within +-range/2 about the tool axis'),
        Element(7, 'speed_rad_s', 0.05, 6.0, 'rotational speed'),
        Element(8, 'hop_amplitude_m', 0.0, 0.003, 'amplitude of the axial hopping'),
        Element(9, 'hop_frequency_hz', 0.0, 10.0, 'frequency of the axial hopping'),
        Element(10, 'sweeps', 0.5, 20.0, 'full back-and-forth sweeps; then exhausted'),
    ),
}
MIN_DIRECTION_NORM = 0.1


def stage_bounds(primitive):
    """Return (lo, hi) arrays of the 20 elements of a stage of ``primitive``."""
    primitive = Primitive(primitive)
    lo = np.zeros(STAGE_LENGTH)
    hi = np.zeros(STAGE_LENGTH)
    lo[0] = hi[0] = float(primitive)
    for element in LAYOUT[primitive]:
        lo[element.index], hi[element.index] = element.lo, element.hi
    return lo, hi


def sequence_bounds(primitives):
    """Return (lo, hi) arrays for a chained sequence of stages of ``primitives``."""
    bounds = [stage_bounds(primitive) for primitive in primitives]
    return (np.concatenate([lo for lo, _ in bounds]),
            np.concatenate([hi for _, hi in bounds]))


@dataclass(frozen=True)
class Stage:
    """One validated stage: its primitive and named parameters."""

    primitive: Primitive
    params: dict


def _allowed_primitives():
    return ', '.join(f'{int(p)} ({p.name.lower()})' for p in Primitive)


def _parse_stage(number, values):
    where = f'stage {number}'
    code = float(values[0])
    if code not in {float(p) for p in Primitive}:
        problem = 'is not finite' if not math.isfinite(code) else 'is unknown'
        raise GeneError(f'{where} element 0 (primitive id) = {code!r} {problem}; allowed '
                        + _allowed_primitives())
    primitive = Primitive(int(code))
    lo, hi = stage_bounds(primitive)
    names = {element.index: element.name for element in LAYOUT[primitive]}
    for index in range(1, STAGE_LENGTH):
        value = float(values[index])
        if not lo[index] <= value <= hi[index]:
            name = names.get(index, 'reserved' if index >= USED_LENGTH else 'unused')
            problem = 'is not finite' if not math.isfinite(value) else 'is outside the range'
            raise GeneError(f'{where} element {index} ({name}) = {value!r} {problem}; '
                            f'allowed [{lo[index]:g}, {hi[index]:g}] for '
                            f'{primitive.name.lower()}')
    params = {element.name: float(values[element.index]) for element in LAYOUT[primitive]}
    _check_consistency(where, primitive, params)
    return Stage(primitive, params)


def _check_consistency(where, primitive, params):
    if primitive is Primitive.LINEAR_MOVE:
        direction = [params[f'direction_{axis}'] for axis in 'xyz']
        norm = math.hypot(*direction)
        if norm < MIN_DIRECTION_NORM:
            raise GeneError(f'{where} elements 6-8 (direction_x, direction_y, direction_z) = '
                            f'({", ".join(repr(v) for v in direction)}) have norm {norm:g}; '
                            f'allowed norm >= {MIN_DIRECTION_NORM:g}')
    elif params['force_limit_n'] <= params['force_n']:
        high = stage_bounds(primitive)[1][3]
        raise GeneError(f'{where} element 3 (force_limit_n) = {params["force_limit_n"]!r} '
                        f'must exceed element 1 (force_n) = {params["force_n"]!r}; allowed '
                        f'({params["force_n"]:g}, {high:g}] for {primitive.name.lower()}')


def validate_genes(genes):
    """
    Return the list of :class:`Stage` of a gene vector, or raise :class:`GeneError`.

    Rejects a length that is not a positive multiple of 20, non-finite values,
    unknown primitive ids and values outside their element's range; the message
    names the stage, the element (index and name), the value and what is allowed.
    """
    try:
        values = np.asarray(genes, dtype=float).ravel()
    except (TypeError, ValueError) as error:
        raise GeneError(f'gene vector is not an array of floats: {error}') from None
    if values.size == 0 or values.size % STAGE_LENGTH:
        raise GeneError(f'gene vector has {values.size} elements; need a positive multiple '
                        f'of {STAGE_LENGTH} (one stage = {STAGE_LENGTH} floats)')
    return [_parse_stage(number, values[start:start + STAGE_LENGTH])
            for number, start in enumerate(range(0, values.size, STAGE_LENGTH))]


def stage_timeouts_s(genes) -> float:
    """
    Return the sum of the stage timeouts (element 2 of every stage) of a gene vector.

    The most simulated time an attempt of ``genes`` can take: every stage ends by its
    timeout at the latest, and a stage that times out ends the attempt.
    """
    values = np.asarray(genes, dtype=float)
    return float(np.sum(values[2::STAGE_LENGTH]))


def stage_genes(primitive, **params):
    """Return the 20 floats of one stage from named parameters (unnamed ones are 0)."""
    primitive = Primitive(primitive)
    index = {element.name: element.index for element in LAYOUT[primitive]}
    unknown = sorted(set(params) - set(index))
    if unknown:
        raise GeneError(f'{primitive.name.lower()} has no parameter(s) {unknown}; '
                        f'known: {sorted(index)}')
    values = np.zeros(STAGE_LENGTH)
    values[0] = float(primitive)
    for name, value in params.items():
        values[index[name]] = value
    return values
