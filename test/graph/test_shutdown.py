"""SIGINT stops every installed executable within 2 s with exit code 0, a busy cell included."""

import signal
import time

import pytest

from helpers.graph import wait_for_subscriber
from masl_interfaces.msg import GeneSequence
from masl_ros.genes import Primitive, stage_genes
from masl_ros.harness.graph import wait_until
from masl_ros.nodes.topics import TRIAL_QOS

pytestmark = [pytest.mark.graph]

STOP_WITHIN_S = 2.0


def interrupt(processes, name: str) -> tuple:
    """Send SIGINT to process ``name``; return (seconds until it exited, exit code)."""
    process = processes.processes[name]
    assert process.poll() is None, open(processes.log_path(name)).read()
    started = time.monotonic()
    process.send_signal(signal.SIGINT)
    try:
        returncode = process.wait(timeout=30.0)
    finally:
        elapsed_s = time.monotonic() - started
    processes.stop(name)
    return elapsed_s, returncode


def wait_for_node(probe, name: str, namespace: str = '/') -> None:
    wait_until(lambda: (name, namespace) in probe.get_node_names_and_namespaces(), 60.0,
               f'node {namespace}{name} on the graph')


@pytest.mark.parametrize('executable, parameters', [
    ('ga_driver', {'cells': ['nobody'], 'n_generations': 1}),
    ('model', {}),
    ('controller', {}),
])
def test_an_idle_node_stops_on_sigint_within_2_s(processes, in_process, tmp_path,
                                                 executable, parameters):
    if executable == 'ga_driver':
        parameters = {**parameters, 'store_path': str(tmp_path / 'trials.db')}
    # A namespace of its own: a node of an earlier test may linger in the graph cache.
    namespace = f'/sigint_{executable}'
    processes.start(executable, executable, namespace=namespace, parameters=parameters)
    wait_for_node(in_process.plain_node('probe'), executable, namespace)
    time.sleep(2.0)   # past its constructor, spinning
    elapsed_s, returncode = interrupt(processes, executable)
    log = open(processes.log_path(executable)).read()
    print(f'{executable}: {elapsed_s:.2f} s, exit {returncode}')
    assert returncode == 0 and elapsed_s < STOP_WITHIN_S, (elapsed_s, returncode, log)
    assert 'Traceback' not in log, log


@pytest.mark.physics
def test_a_cell_busy_with_a_long_attempt_stops_on_sigint_within_2_s(processes, in_process):
    processes.start('cell', 'controller', namespace='/cell_1')
    probe = in_process.plain_node('probe')
    publisher = probe.create_publisher(GeneSequence, '/cell_1/gene_sequence', TRIAL_QOS)
    wait_for_subscriber(publisher, 60.0)
    # Ten slow 29 mm moves to and fro in free space, 29 s of simulated time each (within
    # the default limits): about 12 s of wall time on this machine.
    genes = []
    for number in range(10):
        genes += stage_genes(Primitive.LINEAR_MOVE, stop_force_n=100.0, timeout_s=30.0,
                             force_limit_n=150.0, torque_limit_nm=5.0,
                             direction_x=(-1.0) ** number, distance_m=0.029,
                             speed_m_s=0.001).tolist()
    publisher.publish(GeneSequence(run_id='long', trial_id='t0', stage_count=10, seed=1,
                                   genes=genes))
    time.sleep(2.0)   # the attempt is under way
    elapsed_s, returncode = interrupt(processes, 'cell')
    log = open(processes.log_path('cell')).read()
    print(f'{elapsed_s:.2f} s, exit {returncode}')
    assert returncode == 0 and elapsed_s < STOP_WITHIN_S, (elapsed_s, returncode, log)
    assert 'Traceback' not in log and 'failed' not in log, log
