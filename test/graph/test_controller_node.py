"""The controller over real DDS: sequences in, results out, in-process and across processes."""

import time

from geometry_msgs.msg import WrenchStamped
import pytest
from rcl_interfaces.msg import Log
from rclpy.qos import QoSProfile, ReliabilityPolicy

from helpers.graph import call, Inbox, wait_for_subscriber
from masl_interfaces.msg import GeneSequence, TrialResult
from masl_interfaces.srv import RunAttempt
from masl_ros.genes import Primitive, stage_genes, STAGE_LENGTH
from masl_ros.nodes.controller import Controller
from masl_ros.nodes.topics import RESULTS_TOPIC, TRIAL_QOS
from masl_ros.tasks.presets import (pentagon_reference_genes, sun_gear_reference_genes,
                                    valve_body_reference_genes)

pytestmark = [pytest.mark.graph, pytest.mark.physics]
RELIABLE = ReliabilityPolicy.RELIABLE


def sequence(trial_id='t0', repeat=0, genes=None, stage_count=1, task='', seed=7):
    genes = valve_body_reference_genes().tolist() if genes is None else genes
    return GeneSequence(run_id='spec', trial_id=trial_id, repeat_index=repeat,
                        stage_count=stage_count, task=task, seed=seed, genes=genes)


@pytest.fixture
def cell(in_process):
    """One controller in namespace cell_1 and a probe node with a result inbox."""
    in_process.add(Controller, namespace='cell_1')
    probe = in_process.plain_node('probe')
    inbox = Inbox(probe, TrialResult, RESULTS_TOPIC, TRIAL_QOS)
    publisher = probe.create_publisher(GeneSequence, '/cell_1/gene_sequence', TRIAL_QOS)
    wait_for_subscriber(publisher)
    return probe, publisher, inbox


def test_a_gene_sequence_comes_back_as_a_result_with_its_ids(cell):
    _, publisher, inbox = cell
    publisher.publish(sequence(trial_id='g0-c1-m2', repeat=3))
    (result,) = inbox.wait_for(1)
    assert (result.run_id, result.trial_id, result.repeat_index) == ('spec', 'g0-c1-m2', 3)
    assert result.cell_id == 'cell_1' and result.task == 'valve_body'
    assert result.outcome == TrialResult.SUCCESS, result.detail
    assert 0.0 < result.time_s < 10.0
    assert 0.0 < result.mean_force_n <= result.peak_force_n
    assert list(result.genes) == list(valve_body_reference_genes())


@pytest.mark.parametrize('request_kwargs, reason', [
    ({'genes': [1.0] * 19, 'stage_count': 1}, 'needs 20 genes'),
    ({'genes': [float('nan')] * 20}, 'not finite'),
    ({'genes': [9.0] + [0.0] * 19}, 'primitive id'),
    ({'genes': valve_body_reference_genes().tolist()[:6] + [0.5]
      + valve_body_reference_genes().tolist()[7:]}, 'outside'),
    ({'task': 'gearbox'},
     "unknown task 'gearbox'; known tasks: pentagon_puzzle, sun_gear, valve_body"),
    ({'task': 'pentagon_puzzle'},
     "task 'pentagon_puzzle' is not this cell's: it runs 'valve_body'"),
])
def test_a_bad_request_is_answered_invalid_with_the_reason_and_logged(
        cell, request_kwargs, reason):
    probe, publisher, inbox = cell
    logs = Inbox(probe, Log, '/rosout', QoSProfile(depth=1000, reliability=RELIABLE))
    publisher.publish(sequence(trial_id='bad', **request_kwargs))
    (result,) = inbox.wait_for(1)
    assert result.outcome == TrialResult.INVALID_PARAMETERS
    assert reason in result.detail
    (logged,) = logs.wait_for(1, 10.0, where=lambda m: m.name == 'cell_1.controller'
                              and 'refused' in m.msg)
    assert "'spec'/'bad'/0" in logged.msg and reason in logged.msg


def test_the_service_answers_while_topic_attempts_are_queued(cell):
    probe, publisher, inbox = cell
    for i in range(3):
        publisher.publish(sequence(trial_id=f'queued{i}', seed=i))
    client = probe.create_client(RunAttempt, '/cell_1/run_attempt')
    answer = call(client, RunAttempt.Request(sequence=sequence(trial_id='on-demand')))
    assert answer.result.trial_id == 'on-demand'
    assert answer.result.outcome == TrialResult.SUCCESS, answer.result.detail
    assert len(inbox.wait_for(3)) == 3


def test_a_full_queue_answers_a_service_caller_at_once_with_the_reason(in_process):
    # 25 mm off, between two holes: three slow spiral stages never find one (90 s sim).
    in_process.add(Controller, namespace='cell_q', parameters={
        'max_queued_attempts': 1, 'task_options': '{nominal_offset_xy_m: [0.025, 0.0]}'})
    probe = in_process.plain_node('probe_q')
    inbox = Inbox(probe, TrialResult, RESULTS_TOPIC, TRIAL_QOS)
    publisher = probe.create_publisher(GeneSequence, '/cell_q/gene_sequence', TRIAL_QOS)
    wait_for_subscriber(publisher)
    slow = stage_genes(Primitive.SPIRAL_SEARCH, force_n=5.0, timeout_s=30.0,
                       force_limit_n=60.0, torque_limit_nm=3.0, depth_m=0.003,
                       radius_m=0.02, speed_m_s=0.001, turns=20.0).tolist() * 3
    publisher.publish(sequence(trial_id='running', genes=slow, stage_count=3))
    time.sleep(0.5)   # the robot thread takes it at once (it polls its queue every 0.1 s)
    for trial_id in ('waiting', 'refused'):
        publisher.publish(sequence(trial_id=trial_id, genes=slow, stage_count=3))
    (refused,) = inbox.wait_for(1)
    assert refused.trial_id == 'refused' and 'queue full' in refused.detail
    assert refused.outcome == TrialResult.BUSY   # not run: no failure to learn or store
    client = probe.create_client(RunAttempt, '/cell_q/run_attempt')
    answer = call(client, RunAttempt.Request(sequence=sequence(trial_id='by-hand')))
    assert answer.result.outcome == TrialResult.BUSY
    assert answer.result.trial_id == 'by-hand'
    assert 'cell cell_q queue full (1 attempts waiting)' in answer.result.detail


def test_a_service_call_after_the_robot_has_stopped_is_answered_not_left_waiting(in_process):
    controller = in_process.add(Controller, namespace='cell_s')
    controller._stopping.set()   # the moment of a shutdown: robot thread gone, service still up
    controller._robot.join(timeout=5.0)
    probe = in_process.plain_node('probe_s')
    client = probe.create_client(RunAttempt, '/cell_s/run_attempt')
    answer = call(client, RunAttempt.Request(sequence=sequence(trial_id='too-late')),
                  timeout_s=15.0)
    assert answer.result.outcome == TrialResult.ERROR
    assert 'cell cell_s stopped before the attempt ended' in answer.result.detail


def test_a_service_attempt_is_answered_under_the_cells_own_name_and_not_published(cell):
    # A result on /trial_results is GA data: the model learns it. An attempt run by
    # hand is answered to its caller alone, under the name of the cell that ran it.
    probe, publisher, inbox = cell
    client = probe.create_client(RunAttempt, '/cell_1/run_attempt')
    request = sequence(trial_id='by-hand')
    request.cell_id = 'cell_2'
    answer = call(client, RunAttempt.Request(sequence=request))
    assert answer.result.cell_id == 'cell_1' and answer.result.trial_id == 'by-hand'
    publisher.publish(sequence(trial_id='after'))   # topic results still go out, in order
    (published,) = inbox.wait_for(1)
    assert published.trial_id == 'after'


def test_the_same_seed_and_genes_give_the_same_result(cell):
    probe, _, _ = cell
    client = probe.create_client(RunAttempt, '/cell_1/run_attempt')
    first, second = (call(client, RunAttempt.Request(sequence=sequence(seed=11))).result
                     for _ in range(2))
    assert (first.outcome, first.time_s, first.mean_force_n, first.peak_force_n) == (
        second.outcome, second.time_s, second.mean_force_n, second.peak_force_n)


def test_the_wrist_wrench_streams_at_its_rate_when_switched_on(in_process):
    in_process.add(Controller, namespace='cell_3', parameters={'wrench_rate_hz': 50.0})
    probe = in_process.plain_node('probe')
    # Best effort like the stream, but a deep reader queue: an attempt's samples come in a burst.
    wrenches = Inbox(probe, WrenchStamped, '/cell_3/wrench',
                     QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT))
    client = probe.create_client(RunAttempt, '/cell_3/run_attempt')
    result = call(client, RunAttempt.Request(sequence=sequence())).result
    assert result.outcome == TrialResult.SUCCESS, result.detail
    # Best effort, as sensor streams are: a burst faster than real time may drop some.
    received = wrenches.wait_for(5)
    assert received[0].header.frame_id == 'cell_3/tool0'
    # It pressed on something: the press feeds 0.25 s in free space first, so not
    # necessarily in the first five samples, but in the stream of the attempt.
    wrenches.wait_for(1, where=lambda w: abs(w.wrench.force.z) > 1.0)


def test_cells_in_separate_processes_answer_on_topic_and_service(processes, in_process):
    for name in ('cell_1', 'cell_2'):
        processes.start(name, 'controller', namespace=name)
    probe = in_process.plain_node('probe')
    inbox = Inbox(probe, TrialResult, RESULTS_TOPIC, TRIAL_QOS)
    publisher = probe.create_publisher(GeneSequence, '/cell_2/gene_sequence', TRIAL_QOS)
    wait_for_subscriber(publisher, timeout_s=60.0)
    publisher.publish(sequence(trial_id='over-dds'))
    (result,) = inbox.wait_for(1, where=lambda m: m.trial_id == 'over-dds')
    assert result.cell_id == 'cell_2' and result.outcome == TrialResult.SUCCESS
    client = probe.create_client(RunAttempt, '/cell_1/run_attempt')
    answer = call(client, RunAttempt.Request(sequence=sequence(genes=[0.0] * 20)))
    assert answer.result.cell_id == 'cell_1'
    assert answer.result.outcome == TrialResult.INVALID_PARAMETERS


@pytest.mark.parametrize('task, options, genes', [
    ('pentagon_puzzle', '{rotation_range_rad: 0.2}', pentagon_reference_genes()),
    ('sun_gear', '{offset_range_m: 0.0005}', sun_gear_reference_genes()),
])
def test_a_cell_set_up_for_another_task_runs_its_stages(in_process, task, options, genes):
    in_process.add(Controller, namespace='cell_4', parameters={
        'task': task, 'task_options': options})
    probe = in_process.plain_node('probe')
    client = probe.create_client(RunAttempt, '/cell_4/run_attempt')
    stage_count = len(genes) // STAGE_LENGTH
    result = call(client, RunAttempt.Request(sequence=sequence(
        genes=genes.tolist(), stage_count=stage_count, task=task, seed=1))).result
    assert result.task == task
    assert result.outcome == TrialResult.SUCCESS, result.detail
    assert result.stages_completed == stage_count


@pytest.fixture
def limited_cell(in_process):
    """Build a controller allowing 2 stages and 25 s of stage timeouts per attempt; a probe."""
    in_process.add(Controller, namespace='cell_1',
                   parameters={'max_stages': 2, 'max_attempt_time_s': 25.0})
    probe = in_process.plain_node('probe')
    inbox = Inbox(probe, TrialResult, RESULTS_TOPIC, TRIAL_QOS)
    publisher = probe.create_publisher(GeneSequence, '/cell_1/gene_sequence', TRIAL_QOS)
    wait_for_subscriber(publisher)
    return publisher, inbox


def stages(count, timeouts_s=()):
    """Return ``count`` reference valve-body stages, the first stages' timeouts replaced."""
    genes = []
    for number in range(count):
        stage = valve_body_reference_genes().tolist()
        stage[2] = timeouts_s[number] if number < len(timeouts_s) else stage[2]
        genes += stage
    return genes


@pytest.mark.parametrize('count, timeouts_s, reason', [
    (5000, (), 'stage_count 5000 is more than max_stages 2'),
    (3, (), 'stage_count 3 is more than max_stages 2'),
    (2, (10.0, 20.0), 'stage timeouts add up to 30 s of simulated time, more than '
                      'max_attempt_time_s 25'),
], ids=['5000-stages', '3-stages', 'stage-timeouts'])
def test_a_request_beyond_the_cells_limits_is_refused_naming_the_limit_and_the_next_runs(
        limited_cell, count, timeouts_s, reason):
    publisher, inbox = limited_cell
    publisher.publish(sequence(trial_id='big', genes=stages(count, timeouts_s),
                               stage_count=count))
    publisher.publish(sequence(trial_id='next'))
    big, after = inbox.wait_for(2, 60.0)
    assert big.trial_id == 'big' and big.outcome == TrialResult.INVALID_PARAMETERS
    assert reason in big.detail and 'controller parameter' in big.detail
    assert after.trial_id == 'next' and after.outcome == TrialResult.SUCCESS, after.detail
