"""The simulated IRC5 cell: runs gene sequences as force-controlled primitives on a task."""

from dataclasses import dataclass, field
import math

import numpy as np
import pybullet

from masl_ros.genes import GeneError, validate_genes
from masl_ros.sim.force_control import ForceControlSettings, Press
from masl_ros.sim.ft_sensor import FtSensor
from masl_ros.sim.primitives import pattern_for
from masl_ros.sim.robot import Robot
from masl_ros.tasks import get_task
from masl_ros.trial import AttemptResult, Outcome

SEED_JOINTS_RAD = (0.0, 0.5, 0.3, 0.0, 0.8, 0.0)


@dataclass(frozen=True)
class CellState:
    """What the controller sees each control tick (wrench: tool frame, tared, filtered)."""

    time_s: float
    wrench_tool: tuple
    joint_names: tuple
    joint_positions_rad: tuple
    joint_velocities_rad_s: tuple


@dataclass(frozen=True)
class CellSettings:
    """Simulation and controller rates; the physics levers of speed and fidelity."""

    time_step_s: float = 1.0 / 240.0
    control_period_steps: int = 2
    solver_iterations: int = 10
    force_control: ForceControlSettings = field(default_factory=ForceControlSettings)


class AttemptStopped(Exception):
    """The attempt was stopped from outside (``run_attempt``'s ``stop``); it has no result."""


class _StageEnd(Exception):
    def __init__(self, outcome, detail):
        super().__init__(detail)
        self.outcome = outcome
        self.detail = detail


class Cell:
    """
    One robot cell in its own pybullet DIRECT client: the IRB-140, the F/T sensor, a task.

    ``options`` go to the task (see its class); ``settings`` is a :class:`CellSettings`.
    """

    def __init__(self, task='valve_body', settings=None, **options):
        self.settings = settings or CellSettings()
        self.task = get_task(task, **options)
        self.client = pybullet.connect(pybullet.DIRECT)
        client = self.client
        pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
        pybullet.setPhysicsEngineParameter(
            fixedTimeStep=self.settings.time_step_s,
            numSolverIterations=self.settings.solver_iterations, physicsClientId=client)
        self.robot = Robot(client, self.task.tool_file, self.task.tool_substitutions())
        self.robot.contact_links(self.task.contact_links())
        self.sensor = FtSensor(client, self.robot.body, self.robot.sensor_joint)
        self.task.build(client, self.robot)
        self.home_joints_rad = self.robot.inverse_kinematics(self.task.home_pose(),
                                                             SEED_JOINTS_RAD)
        self.robot.set_joints(self.home_joints_rad)
        self._initial_state = pybullet.saveState(physicsClientId=client)

    def close(self):
        """Disconnect the pybullet client."""
        if self.client is not None:
            pybullet.disconnect(physicsClientId=self.client)
            self.client = None

    def reset(self, rng):
        """
        Restore the initial scene and put the tool at this attempt's start pose.

        The start pose must be in free space, so that the first stage tares the sensor
        on the tool weight alone; a task that starts the part in contact is refused.
        """
        pybullet.restoreState(self._initial_state, physicsClientId=self.client)
        start = self.robot.inverse_kinematics(self.task.start_pose(rng), self.home_joints_rad)
        self.robot.set_joints(start)
        self._joints_rad = start
        self._target = self.robot.chain.forward(start)
        self._step()
        if self._in_contact():
            raise RuntimeError(f'task {self.task.name!r} starts the part in contact; the '
                               'start pose must be in free space to tare the F/T sensor')

    def run_attempt(self, genes, seed, on_tick=None, stop=None):
        """
        Run one attempt of ``genes`` from the start uncertainty of ``seed``.

        Invalid genes give ``INVALID_PARAMETERS`` with the reason; the same seed and
        genes give the same result. ``stop() -> bool``, if given, is asked every control
        tick; once true the attempt ends at once by raising :class:`AttemptStopped`.
        """
        try:
            stages = validate_genes(genes)
        except GeneError as error:
            return AttemptResult(Outcome.INVALID_PARAMETERS, detail=str(error))
        self.reset(np.random.default_rng(seed))
        self._time_s = 0.0
        self._forces_n = []
        self._on_tick = on_tick
        self._stop = stop
        for number, stage in enumerate(stages):
            try:
                self._run_stage(stage)
            except _StageEnd as end:
                return self._result(end.outcome, number, f'stage {number}: {end.detail}')
        assembled, detail = self.task.is_assembled(self.client, self.robot)
        if assembled:
            return self._result(Outcome.SUCCESS, len(stages), detail)
        return self._result(Outcome.SEARCH_EXHAUSTED, len(stages),
                            f'all stages ended but the part is not assembled: {detail}')

    def _result(self, outcome, stages_completed, detail):
        forces = np.clip(self._forces_n, 0.0, None) if self._forces_n else np.zeros(1)
        return AttemptResult(outcome, time_s=self._time_s, mean_force_n=float(forces.mean()),
                             peak_force_n=float(forces.max()),
                             stages_completed=stages_completed, detail=detail)

    def _in_contact(self):
        return bool(pybullet.getContactPoints(bodyA=self.robot.body,
                                              physicsClientId=self.client))

    def _step(self):
        for _ in range(self.settings.control_period_steps):
            pybullet.stepSimulation(physicsClientId=self.client)
            self.sensor.sample()

    def _run_stage(self, stage):
        """Run one primitive until an end condition; raise _StageEnd unless it succeeded."""
        params = stage.params
        pattern = pattern_for(stage)
        press = Press(self.settings.force_control, params['force_n']) if pattern.presses \
            else None
        pattern_reference = np.zeros(4)
        if not self._in_contact():
            self.sensor.tare()
        self.sensor.wrench()
        start_pose = np.asarray(self._target, dtype=float)
        start = (start_pose[:3, :3].tolist(), start_pose[:3, 3].tolist())
        start_tcp = self.robot.tcp_position()
        axis = start_pose[:3, 2].tolist()
        dt_s = self.settings.time_step_s * self.settings.control_period_steps
        stage_time_s = 0.0
        while True:
            if self._stop is not None and self._stop():
                raise AttemptStopped(f'stopped after {self._time_s:.2f} s of simulated time')
            wrench = self.sensor.wrench().tolist()   # floats: cheaper per tick than numpy
            self._supervise(wrench, params)
            if self._on_tick is not None:
                self._on_tick(self._state(wrench))
            advance_m = sum((now - then) * along for now, then, along
                            in zip(self.robot.tcp_position(), start_tcp, axis))
            if pattern.presses and advance_m >= params['depth_m']:
                return
            if not pattern.presses and wrench[2] >= params['stop_force_n']:
                return
            if pattern.exhausted:
                if pattern.presses:
                    raise _StageEnd(Outcome.SEARCH_EXHAUSTED, 'search pattern exhausted')
                return
            if stage_time_s >= params['timeout_s']:
                raise _StageEnd(Outcome.TIMEOUT, f'timeout after {stage_time_s:.2f} s')
            if press is None:
                reference = pattern.advance(dt_s)
            else:
                compliance = press.update(wrench, dt_s)
                if press.in_contact:   # the pattern holds while the press feeds to contact
                    pattern_reference = pattern.advance(dt_s)
                reference = pattern_reference + compliance
            self._command(start, reference)
            self._step()
            stage_time_s += dt_s
            self._time_s += dt_s

    def _supervise(self, wrench, params):
        fx, fy, fz, mx, my, mz = wrench
        force_n = math.sqrt(fx * fx + fy * fy + fz * fz)
        torque_nm = math.sqrt(mx * mx + my * my + mz * mz)
        self._forces_n.append(fz)
        if force_n > params['force_limit_n']:
            raise _StageEnd(Outcome.FORCE_LIMIT, f'force {force_n:.3f} N exceeds the limit '
                                                 f'{params["force_limit_n"]:g} N')
        if torque_nm > params['torque_limit_nm']:
            raise _StageEnd(Outcome.FORCE_LIMIT, f'torque {torque_nm:.3f} N·m exceeds the '
                                                 f'limit {params["torque_limit_nm"]:g} N·m')

    def _command(self, start, reference):
        """Send the arm to the start pose (rotation rows, position) displaced by ``reference``."""
        rotation, position = start
        x_m, y_m, z_m, rz_rad = reference.tolist()
        c, s = math.cos(rz_rad), math.sin(rz_rad)
        # target = start . Trans(x, y, z) . Rz(rz), in the start pose's (tool) frame
        target = [[r0 * c + r1 * s, r1 * c - r0 * s, r2, p + r0 * x_m + r1 * y_m + r2 * z_m]
                  for (r0, r1, r2), p in zip(rotation, position)] + [[0.0, 0.0, 0.0, 1.0]]
        joints = self.robot.inverse_kinematics(target, self._joints_rad)
        robot = self.robot
        outside = robot.outside_limits(joints)
        if outside:
            # The IRC5 stops the program on a joint out of range (position supervision);
            # none of the paper's failures (time, force, pattern) fits, so it is ERROR.
            k = outside[0]
            raise _StageEnd(Outcome.ERROR, f'joint limit: {robot.joint_names[k]} target '
                                           f'{joints[k]:.3f} rad is outside its limits '
                                           f'[{robot.lower_rad[k]:.3f}, '
                                           f'{robot.upper_rad[k]:.3f}] rad; the controller '
                                           f'stopped the arm before it')
        robot.command(joints)
        self._joints_rad = joints
        self._target = target

    def _state(self, wrench):
        positions, velocities = self.robot.joint_state()
        return CellState(self._time_s, tuple(wrench), self.robot.joint_names,
                         tuple(positions), tuple(velocities))
