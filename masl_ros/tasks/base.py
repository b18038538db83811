"""The task plug-in interface of the cell, its start options, and the fixtures' helpers."""

import abc
import dataclasses
import math

import numpy as np
import pybullet


def soft_contacts(client, robot, part_link, fixture_bodies, stiffness_n_m, friction):
    """
    Give the held part a compliant, critically damped contact and the fixture high friction.

    Damping is critical for an effective mass of 0.2 kg (part plus the arm's share).
    """
    damping = 2.0 * np.sqrt(stiffness_n_m * 0.2)
    pybullet.changeDynamics(robot.body, robot.link(part_link), contactStiffness=stiffness_n_m,
                            contactDamping=damping, lateralFriction=friction,
                            physicsClientId=client)
    for body in fixture_bodies:
        pybullet.changeDynamics(body, -1, lateralFriction=1.0, physicsClientId=client)


def tool_down_pose(position):
    """Return the 4x4 world pose of a TCP at ``position`` with the tool axis pointing down."""
    pose = np.eye(4)
    pose[:3, :3] = np.diag([-1.0, 1.0, -1.0])
    pose[:3, 3] = position
    return pose


def rotation_z(angle_rad):
    """Return the 3x3 rotation by ``angle_rad`` about z."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def tool_x_angle_rad(rotation):
    """Return the world angle about z of the tool's +x axis for a TCP rotation (3x3)."""
    tool_x = rotation @ np.array([1.0, 0.0, 0.0])
    return math.atan2(tool_x[1], tool_x[0])


def check_signs(positive, non_negative):
    """Raise ValueError naming the first option in ``positive`` not > 0 or ``non_negative`` < 0."""
    for option, value in positive.items():
        if value <= 0:
            raise ValueError(f'{option}={value} must be > 0')
    for option, value in non_negative.items():
        if value < 0:
            raise ValueError(f'{option}={value} must be >= 0')


@dataclasses.dataclass(frozen=True, kw_only=True)
class TaskOptions:
    """A task's options: frozen, by keyword only; a list (from a parameter file) is a tuple."""

    def __post_init__(self):
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, list):
                object.__setattr__(self, field.name, tuple(value))


@dataclasses.dataclass(frozen=True, kw_only=True)
class OffsetRotatedOptions(TaskOptions):
    """Where an offset-rotated task's fixture stands and how its attempts start (m, rad)."""

    fixture_position: tuple = (0.5, 0.0, 0.2)
    approach_gap_m: float = 0.001
    offset_range_m: float = 0.002
    rotation_range_rad: float = 0.3
    nominal_offset_xy_m: tuple = (0.0, 0.0)
    nominal_rotation_rad: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        check_signs({}, {'offset_range_m': self.offset_range_m,
                         'rotation_range_rad': self.rotation_range_rad})


class Task(abc.ABC):
    """
    An assembly the cell can run: fixture, tool, start uncertainty and success judgement.

    A task owns everything part-specific; the cell (arm, sensor, force control,
    primitives) never changes for a new task. Subclasses set ``name``, ``tool_file`` (a
    tool fragment in ``urdf/``) and ``options_type`` (a frozen dataclass of the task's
    options with their defaults, which checks them when built), take an instance of it
    as their one constructor argument, and implement the methods below.
    """

    name = ''
    tool_file = ''
    options_type = None

    @abc.abstractmethod
    def tool_substitutions(self):
        """Return the placeholder values (m) of the tool fragment."""

    @abc.abstractmethod
    def contact_links(self):
        """Return the names of the tool links that touch the fixture (the part)."""

    @abc.abstractmethod
    def build(self, client, robot):
        """Create the fixture bodies and set contact properties of the part links."""

    @abc.abstractmethod
    def home_pose(self):
        """Return the nominal 4x4 TCP start pose (world), before uncertainty."""

    @abc.abstractmethod
    def start_pose(self, rng):
        """Return the TCP start pose with this attempt's start uncertainty from ``rng``."""

    @abc.abstractmethod
    def is_assembled(self, client, robot):
        """Return (assembled, detail) for the current scene."""


class OffsetRotatedTask(Task):
    """
    A task whose attempt starts at its home pose shifted on world x, y and turned about z.

    The offsets are ``nominal_offset_xy_m`` plus uniform draws in +-``offset_range_m``
    (x, then y), and ``nominal_rotation_rad`` plus a uniform draw in
    +-``rotation_range_rad``, in that order from the attempt's generator.
    """

    def _set_start(self, options):
        """Keep the fixture position, the approach gap and the start uncertainty."""
        self.fixture_position = np.asarray(options.fixture_position, dtype=float)
        self.nominal_offset_xy_m = np.asarray(options.nominal_offset_xy_m, dtype=float)

    def start_pose(self, rng):
        """Home pose shifted and rotated (about world z) by nominal plus random offsets."""
        o = self.options
        pose = self.home_pose()
        offset = self.nominal_offset_xy_m + rng.uniform(-o.offset_range_m, o.offset_range_m,
                                                        size=2)
        rotation_rad = o.nominal_rotation_rad + rng.uniform(-o.rotation_range_rad,
                                                            o.rotation_range_rad)
        pose[:2, 3] += offset
        pose[:3, :3] = rotation_z(rotation_rad) @ pose[:3, :3]
        return pose
