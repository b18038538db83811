"""The simulated IRC5 controller: a cell that runs gene sequences as attempts and reports them."""

import concurrent.futures
import queue
import threading
import time

from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState

from masl_interfaces.msg import GeneSequence, TrialResult
from masl_interfaces.srv import RunAttempt
from masl_ros.nodes.convert import genes_of, request_problem, result_msg, task_options
from masl_ros.nodes.entry import REPEAT_LOG_PERIOD_S, run
from masl_ros.nodes.parameters import declare_parameters, ParameterError, ParamSpec
from masl_ros.nodes.spinning import SideNode
from masl_ros.nodes.topics import (GENE_SEQUENCE, JOINT_STATES, RESULTS_TOPIC, RUN_ATTEMPT,
                                   TRIAL_QOS, WRENCH)
from masl_ros.sim.cell import AttemptStopped, Cell
from masl_ros.tasks import task_names
from masl_ros.trial import AttemptResult, Outcome


PARAMETERS = (
    ParamSpec('cell_id', '', 'Name reported with results of requests that name no cell; '
              'empty: the node namespace.'),
    ParamSpec('task', 'valve_body', 'The task this cell is set up for.', choices=task_names()),
    ParamSpec('task_options', '',
              'Options of the task as a YAML mapping, e.g. "{offset_range_m: 0.003, '
              'clearance_m: 0.001}" (docs/genes.md, Tasks); empty: the task defaults.'),
    ParamSpec('wrench_rate_hz', 0.0,
              'Rate of the wrist wrench and joint state streams in simulated time, Hz; 0 = off. '
              'Live: a new rate applies at once, switching on from 0 from the next attempt.',
              minimum=0.0, maximum=1000.0, live=True),
    ParamSpec('max_queued_attempts', 1000, 'Attempts held while the robot is busy.',
              minimum=1, maximum=100000),
    ParamSpec('max_stages', 10, 'Most stages per attempt; a longer gene sequence is refused '
              '(INVALID_PARAMETERS naming this parameter).', minimum=1, maximum=1000),
    ParamSpec('max_attempt_time_s', 300.0, 'Most simulated time per attempt, s: a request '
              'whose stage timeouts add up to more is refused (INVALID_PARAMETERS naming '
              'this parameter). A stage ends by its timeout at the latest.', 0.1, 86400.0),
)


class Controller(Node):
    """
    A cell: gene sequences in on ``gene_sequence``, results out on ``/trial_results``.

    An attempt asked for on the ``run_attempt`` service is answered to the caller only.
    """

    def __init__(self, **kwargs):
        super().__init__('controller', **kwargs)
        self.config = declare_parameters(self, PARAMETERS)
        self.cell_id = self.config['cell_id'] or self.get_namespace().strip('/') or 'cell'
        try:
            options = task_options(self.config['task_options'])
        except ValueError as error:
            raise ParameterError(f'cannot build the {self.config["task"]} cell: {error}') \
                from error
        try:
            self._cell = Cell(task=self.config['task'], **options)
        except ValueError as error:
            raise ParameterError(f'cannot build the {self.config["task"]} cell: '
                                 f'task_options: {error}') from error
        self._results = self.create_publisher(TrialResult, RESULTS_TOPIC, TRIAL_QOS)
        self._wrench = self.create_publisher(WrenchStamped, WRENCH, qos_profile_sensor_data)
        self._joints = self.create_publisher(JointState, JOINT_STATES, qos_profile_sensor_data)
        self.create_subscription(GeneSequence, GENE_SEQUENCE, self._on_sequence, TRIAL_QOS)
        self._attempts = queue.Queue(maxsize=self.config['max_queued_attempts'])
        self._stopping = threading.Event()
        self._callers_lock = threading.Lock()
        self._robot_ended = False
        self._last_stream_s = float('-inf')
        self._robot = threading.Thread(target=self._robot_loop, name='robot', daemon=True)
        self._robot.start()
        # The service waits for the robot thread: on a node and executor thread of its own,
        # so topics and parameters keep flowing (nodes/spinning.py).
        self._side = SideNode(self, 'services')
        self._side.node.create_service(RunAttempt, RUN_ATTEMPT, self._on_run_attempt)
        self.get_logger().info(
            f'cell {self.cell_id!r} ready for task {self.config["task"]!r}')

    def _queue_full(self) -> AttemptResult:
        return AttemptResult(Outcome.BUSY, detail=f'cell {self.cell_id} queue full '
                             f'({self.config["max_queued_attempts"]} attempts waiting)')

    def _on_sequence(self, msg: GeneSequence) -> None:
        try:
            self._attempts.put_nowait((msg, None))
        except queue.Full:
            self._publish(msg, self._queue_full(), 0.0)

    def _on_run_attempt(self, request, response):
        done = concurrent.futures.Future()
        with self._callers_lock:   # the robot thread, ending, answers every caller queued
            if self._robot_ended:
                done.set_result(self._stopped_reply())
            else:
                try:
                    self._attempts.put_nowait((request.sequence, done))
                except queue.Full:   # answered at once: the caller may try again or elsewhere
                    done.set_result(self._reply(request.sequence, self._queue_full(),
                                                self.cell_id, 0.0))
        response.result = done.result()
        return response

    def _robot_loop(self) -> None:
        done = None
        try:
            while not self._stopping.is_set():
                try:
                    msg, done = self._attempts.get(timeout=0.1)
                except queue.Empty:
                    continue
                started = time.perf_counter()
                try:
                    result = self._attempt(msg)
                except AttemptStopped:   # shutting down: no result, nothing published
                    break
                if result.outcome == Outcome.INVALID_PARAMETERS:
                    self.get_logger().warning(
                        f'refused {msg.run_id!r}/{msg.trial_id!r}/{msg.repeat_index}: '
                        f'{result.detail}', throttle_duration_sec=REPEAT_LOG_PERIOD_S)
                if done is None:
                    self._publish(msg, result, time.perf_counter() - started)
                else:  # by hand: the caller's answer only, kept off the GA's data
                    done.set_result(self._reply(msg, result, self.cell_id,
                                                time.perf_counter() - started))
                done = None
        finally:
            self._cell.close()
            with self._callers_lock:
                self._robot_ended = True
                self._answer_waiting_callers(done)

    def _answer_waiting_callers(self, done) -> None:
        """Answer every service call still waiting, so no executor thread hangs on exit."""
        waiting = [done]
        while True:
            try:
                waiting.append(self._attempts.get_nowait()[1])
            except queue.Empty:
                break
        for future in waiting:
            if future is not None and not future.done():
                future.set_result(self._stopped_reply())

    def _stopped_reply(self) -> TrialResult:
        return TrialResult(cell_id=self.cell_id, outcome=TrialResult.ERROR,
                           detail=f'cell {self.cell_id} stopped before the attempt ended')

    def _stopped(self) -> bool:
        """Tell whether the attempt under way must end now: the node is shutting down."""
        return self._stopping.is_set() or not self.context.ok()

    def _attempt(self, msg: GeneSequence) -> AttemptResult:
        problem = request_problem(msg, self.config['task'], self.config['max_stages'],
                                  self.config['max_attempt_time_s'])
        if problem:
            return AttemptResult(Outcome.INVALID_PARAMETERS, detail=problem)
        self._last_stream_s = float('-inf')
        on_tick = self._stream if self.config['wrench_rate_hz'] > 0.0 else None
        try:
            return self._cell.run_attempt(genes_of(msg), msg.seed, on_tick=on_tick,
                                          stop=self._stopped)
        except AttemptStopped:
            raise
        except Exception as error:  # the cell must answer even when the simulation fails
            if self._stopped():   # e.g. a stream publish after the context shut down
                raise AttemptStopped(str(error)) from error
            self.get_logger().error(f'attempt {msg.trial_id}/{msg.repeat_index} failed: {error}')
            return AttemptResult(Outcome.ERROR, detail=f'{type(error).__name__}: {error}')

    def _publish(self, msg, result: AttemptResult, wall_time_s: float) -> None:
        # Answer under the name the driver addressed this cell by, so it can match the reply.
        self._results.publish(self._reply(msg, result, msg.cell_id or self.cell_id,
                                          wall_time_s))

    def _reply(self, msg, result: AttemptResult, cell_id: str, wall_time_s: float):
        return result_msg(msg, result, cell_id, self.config['task'], wall_time_s,
                          self.get_clock().now().to_msg())

    def _stream(self, state) -> None:
        rate_hz = self.config['wrench_rate_hz']  # live: may change during an attempt
        if rate_hz <= 0.0 or state.time_s - self._last_stream_s < 1.0 / rate_hz:
            return
        self._last_stream_s = state.time_s
        stamp = self.get_clock().now().to_msg()
        wrench = WrenchStamped()
        wrench.header.stamp = stamp
        wrench.header.frame_id = f'{self.cell_id}/tool0'
        fx, fy, fz, tx, ty, tz = (float(v) for v in state.wrench_tool)
        wrench.wrench.force.x, wrench.wrench.force.y, wrench.wrench.force.z = fx, fy, fz
        wrench.wrench.torque.x, wrench.wrench.torque.y, wrench.wrench.torque.z = tx, ty, tz
        self._wrench.publish(wrench)
        joints = JointState(name=list(state.joint_names),
                            position=[float(q) for q in state.joint_positions_rad],
                            velocity=[float(v) for v in state.joint_velocities_rad_s])
        joints.header.stamp = stamp
        self._joints.publish(joints)

    def destroy_node(self):
        """Stop the robot thread (the attempt under way ends unreported), leave the graph."""
        self._stopping.set()
        self._robot.join(timeout=5.0)
        self._side.close()
        return super().destroy_node()


def main(args=None):
    return run(Controller, args)


if __name__ == '__main__':
    raise SystemExit(main())
