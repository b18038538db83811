"""Parameters as `ros2 param` sees them: list, describe, get and set over the services."""

import os
import re
import shlex
import signal
import subprocess

from geometry_msgs.msg import WrenchStamped
import pytest
from rclpy.logging import LoggingSeverity
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import qos_profile_sensor_data

from helpers.graph import call, Inbox
from helpers.paths import REPO
from masl_interfaces.msg import GeneSequence, TrialResult
from masl_interfaces.srv import RunAttempt
from masl_ros.harness.graph import InProcessGraph, ProcessGraph, wait_until
from masl_ros.nodes.controller import Controller
from masl_ros.tasks.presets import valve_body_reference_genes

pytestmark = pytest.mark.graph

CONTROLLER = '/cell_p/controller'


@pytest.fixture
def controller(in_process):
    """One controller in namespace cell_p, and a parameter client on it as ros2 param has."""
    node = in_process.add(Controller, namespace='cell_p')
    probe = in_process.plain_node('probe')
    client = AsyncParameterClient(probe, CONTROLLER)
    assert client.wait_for_services(timeout_sec=30.0), 'no parameter services'
    return node, probe, client


def answer(future, timeout_s: float = 30.0):
    wait_until(future.done, timeout_s, 'a parameter service answer')
    return future.result()


def set_one(client, name, value):
    """Set one parameter as ``ros2 param set`` does: the value typed as written."""
    (result,) = answer(client.set_parameters([Parameter(name, value=value)])).results
    return result


def test_an_integer_for_a_double_parameter_is_taken_on_the_command_line(ros_domain):
    # The README's own example: -p wrench_rate_hz:=100 (an integer, the parameter a double).
    with InProcessGraph(ros_domain, args=['--ros-args', '-p', 'wrench_rate_hz:=100']) as graph:
        node = graph.add(Controller, namespace='cell_q')
        assert node.config['wrench_rate_hz'] == 100.0
        assert node.get_parameter('wrench_rate_hz').type_ == Parameter.Type.DOUBLE


def test_an_integer_for_a_double_parameter_is_taken_when_set(controller):
    node, _, client = controller
    result = set_one(client, 'wrench_rate_hz', 100)
    assert result.successful, result.reason
    (value,) = answer(client.get_parameters(['wrench_rate_hz'])).values
    assert value.type == Parameter.Type.DOUBLE.value and value.double_value == 100.0
    assert node.config['wrench_rate_hz'] == 100.0


def test_every_declared_parameter_is_listed_and_described(controller):
    _, _, client = controller
    names = answer(client.list_parameters()).result.names
    for name in ('cell_id', 'task', 'task_options', 'wrench_rate_hz', 'max_queued_attempts',
                 'log_level'):
        assert name in names
    task, rate = answer(client.describe_parameters(['task', 'wrench_rate_hz'])).descriptors
    assert task.read_only and 'restart' in task.additional_constraints
    assert not rate.read_only and rate.floating_point_range[0].to_value == 1000.0


def test_a_parameter_read_only_at_start_refuses_a_set_and_says_why(controller):
    node, _, client = controller
    result = set_one(client, 'task', 'pentagon_puzzle')
    assert not result.successful
    assert 'read-only' in result.reason
    assert node.config['task'] == 'valve_body'


def test_a_live_parameter_is_checked_like_at_start(controller):
    node, _, client = controller
    assert not set_one(client, 'wrench_rate_hz', 5000.0).successful      # out of range
    assert not set_one(client, 'wrench_rate_hz', 'fast').successful      # wrong type
    result = set_one(client, 'wrench_rate_hz', float('nan'))
    assert not result.successful and 'wrench_rate_hz' in result.reason
    assert node.config['wrench_rate_hz'] == 0.0


def test_the_log_level_changes_at_once_and_only_to_a_known_level(controller):
    node, _, client = controller
    assert set_one(client, 'log_level', 'debug').successful
    assert node.get_logger().get_effective_level() == LoggingSeverity.DEBUG
    result = set_one(client, 'log_level', 'loud')
    assert not result.successful and "'loud' is not one of debug, info" in result.reason
    assert node.get_logger().get_effective_level() == LoggingSeverity.DEBUG


@pytest.mark.physics
def test_the_wrench_stream_switched_on_while_running_streams_the_next_attempt(controller):
    _, probe, client = controller
    wrenches = Inbox(probe, WrenchStamped, '/cell_p/wrench', qos_profile_sensor_data)
    assert set_one(client, 'wrench_rate_hz', 50).successful
    run_attempt = probe.create_client(RunAttempt, '/cell_p/run_attempt')
    sequence = GeneSequence(run_id='manual', trial_id='t1', stage_count=1, seed=3,
                            genes=valve_body_reference_genes().tolist())
    result = call(run_attempt, RunAttempt.Request(sequence=sequence)).result
    assert result.outcome == TrialResult.SUCCESS, result.detail
    assert wrenches.wait_for(5)[0].header.frame_id == 'cell_p/tool0'


def readme_command(executable: str) -> list:
    """Return the README's ``ros2 run masl_ros <executable> ...`` example, split as bash does."""
    readme = os.path.join(REPO,
                          'README.md')
    with open(readme) as stream:
        (line,) = re.findall(rf'`(ros2 run masl_ros {executable} [^`]*)`', stream.read())
    return shlex.split(line)[4:]


def test_the_readmes_task_options_command_line_starts_a_cell_with_those_options(
        ros_domain, tmp_path):
    arguments = readme_command('controller')
    assert any(a.startswith('task_options:=') for a in arguments), arguments
    graph = ProcessGraph(ros_domain, log_dir=str(tmp_path))
    process = subprocess.Popen([graph.executable('controller')] + arguments, env=graph.env,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        for line in process.stdout:
            if 'ready for task' in line or 'FATAL' in line:
                break
        assert "ready for task 'pentagon_puzzle'" in line, line
    finally:
        process.send_signal(signal.SIGINT)
        process.communicate(timeout=30)


def test_a_mapping_given_bare_on_the_command_line_exits_2_showing_the_quoted_form(
        ros_domain, tmp_path):
    graph = ProcessGraph(ros_domain, log_dir=str(tmp_path))
    done = subprocess.run([graph.executable('controller'), '--ros-args', '-p',
                           'task_options:={offset_range_m: 0.002}'], env=graph.env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert 'Traceback' not in done.stderr
    assert "-p \"task_options:='{offset_range_m: 0.002}'\"" in done.stderr, done.stderr
