"""The task plug-in interface of the cell, and the registry of tasks by name."""

import abc
import inspect

import numpy as np
import pybullet

_REGISTRY = {}


def register_task(cls):
    """Class decorator: make ``cls`` available to :func:`get_task` under ``cls.name``."""
    _REGISTRY[cls.name] = cls
    return cls


def task_names():
    """Return the names of the registered tasks, sorted."""
    return sorted(_REGISTRY)


def get_task(name, **options):
    """Return a new task ``name`` built with ``options``; unknown name or option -> ValueError."""
    if name not in _REGISTRY:
        raise ValueError(f'unknown task {name!r}; known tasks: {", ".join(task_names())}')
    accepted = list(inspect.signature(_REGISTRY[name]).parameters)
    unknown = sorted(set(options) - set(accepted))
    if unknown:
        raise ValueError(f'task {name!r} has no option(s) {", ".join(unknown)}; '
                         f'its options: {", ".join(accepted)}')
    return _REGISTRY[name](**options)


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


class Task(abc.ABC):
    """
    An assembly the cell can run: fixture, tool, start uncertainty and success judgement.

    A task owns everything part-specific; the cell (arm, sensor, force control,
    primitives) never changes for a new task. Subclasses set ``name`` and
    ``tool_file`` (a tool fragment in ``urdf/``) and implement the methods below.
    """

    name = ''
    tool_file = ''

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
