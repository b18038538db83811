"""
The three search primitives as reference patterns in the tool frame (FCRef* of the IRC5).

A pattern is advanced once per control tick and returns the reference offset from the
primitive's start pose: (x, y, z) in m and rotation about the tool axis in rad. Whether
it presses (force control along the tool axis) and when it is exhausted are its own.
"""

import abc
import math

import numpy as np

from masl_ros.genes import Primitive


class SearchPattern(abc.ABC):
    """
    A primitive's reference pattern, built from its stage's named parameters.

    ``presses``: whether force control holds the tool against the part during it.
    """

    presses: bool

    @abc.abstractmethod
    def __init__(self, params):
        """Take the stage's parameters (names as in ``genes.LAYOUT``)."""

    @abc.abstractmethod
    def advance(self, dt_s):
        """Move on by one tick; return the offset (x, y, z m, rotation rad) from the start."""

    @property
    @abc.abstractmethod
    def exhausted(self):
        """Whether the pattern has run its whole course."""


class SpiralSearch(SearchPattern):
    """Archimedean spiral r = pitch * theta / (2 pi) in the tool plane at constant path speed."""

    presses = True

    def __init__(self, params):
        self.radius_m = params['radius_m']
        self.speed_m_s = params['speed_m_s']
        self.theta_end = 2.0 * math.pi * params['turns']
        self.pitch_rad = self.radius_m / self.theta_end   # radius gained per radian
        self.theta = 0.0

    def advance(self, dt_s):
        """Move along the spiral by speed * dt of arc length; return the reference offset."""
        # ds = sqrt(r^2 + (dr/dtheta)^2) dtheta for r = b theta.
        radius = self.pitch_rad * self.theta
        self.theta += self.speed_m_s * dt_s / math.hypot(radius, self.pitch_rad)
        self.theta = min(self.theta, self.theta_end)
        radius = self.pitch_rad * self.theta
        return np.array([radius * math.cos(self.theta), radius * math.sin(self.theta), 0.0,
                         0.0])

    @property
    def exhausted(self):
        """Whether the spiral has reached its outer radius."""
        return self.theta >= self.theta_end


class LinearMove(SearchPattern):
    """A straight move in the tool frame with a proportional tool rotation, no pressing."""

    presses = False

    def __init__(self, params):
        direction = np.array([params['direction_x'], params['direction_y'],
                              params['direction_z']])
        self.direction = direction / np.linalg.norm(direction)
        self.distance_m = params['distance_m']
        self.speed_m_s = params['speed_m_s']
        self.rotation_rad = params['rotation_rad']
        self.travelled_m = 0.0

    def advance(self, dt_s):
        """Move on by speed * dt up to the distance; return the reference offset."""
        self.travelled_m = min(self.travelled_m + self.speed_m_s * dt_s, self.distance_m)
        fraction = self.travelled_m / self.distance_m if self.distance_m > 0 else 1.0
        return np.append(self.direction * self.travelled_m, self.rotation_rad * fraction)

    @property
    def exhausted(self):
        """Whether the distance is covered (for a linear move that is completion)."""
        return self.travelled_m >= self.distance_m


class RadialSearch(SearchPattern):
    """Back-and-forth rotation about the tool axis within +-range/2, with axial hopping."""

    presses = True

    def __init__(self, params):
        self.half_range_rad = params['range_rad'] / 2.0
        self.speed_rad_s = params['speed_rad_s']
        self.hop_amplitude_m = params['hop_amplitude_m']
        self.hop_frequency_hz = params['hop_frequency_hz']
        # One sweep: 0 -> +half -> -half -> 0, i.e. 2 * range of rotation.
        self.path_end_rad = params['sweeps'] * 4.0 * self.half_range_rad
        self.path_rad = 0.0
        self.time_s = 0.0

    def advance(self, dt_s):
        """Rotate on by speed * dt along the triangle wave; return the reference offset."""
        self.path_rad = min(self.path_rad + self.speed_rad_s * dt_s, self.path_end_rad)
        self.time_s += dt_s
        phase = (self.path_rad / self.half_range_rad + 1.0) % 4.0   # triangle wave
        angle = self.half_range_rad * (phase - 1.0 if phase < 2.0 else 3.0 - phase)
        hop = self.hop_amplitude_m * math.sin(2.0 * math.pi * self.hop_frequency_hz
                                              * self.time_s)
        return np.array([0.0, 0.0, -hop, angle])

    @property
    def exhausted(self):
        """Whether all sweeps are done."""
        return self.path_rad >= self.path_end_rad


PATTERNS = {
    Primitive.SPIRAL_SEARCH: SpiralSearch,
    Primitive.LINEAR_MOVE: LinearMove,
    Primitive.RADIAL_SEARCH: RadialSearch,
}


def pattern_for(stage):
    """Return a fresh reference pattern for a validated :class:`masl_ros.genes.Stage`."""
    return PATTERNS[stage.primitive](stage.params)
