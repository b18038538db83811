"""A cell that dies mid-run: its attempts go to the cells still there, each counted once."""

import signal

import pytest

from helpers.graph import wait_for_subscriber
from masl_interfaces.msg import GeneSequence
from masl_ros.harness.graph import wait_until
from masl_ros.nodes.ga_driver import GaDriver
from masl_ros.nodes.topics import TRIAL_QOS

pytestmark = [pytest.mark.graph, pytest.mark.physics]


def test_a_killed_cells_attempts_go_to_the_other_and_the_run_completes(
        processes, in_process, tmp_path):
    probe = in_process.plain_node('probe')
    for name in ('cell_1', 'cell_2'):
        processes.start(name, 'controller', namespace=name)
    # Both cells listening before the driver starts: 36 attempts take about a second, so a
    # cell that joins later than that finds the run over.
    for name in ('cell_1', 'cell_2'):
        wait_for_subscriber(probe.create_publisher(GeneSequence, f'/{name}/gene_sequence',
                                                   TRIAL_QOS), 60.0)
    driver = in_process.add(GaDriver, parameters={
        'store_path': str(tmp_path / 'trials.db'), 'run_id': 'failover', 'n_clans': 1,
        'n_children': 5, 'n_repeats': 2, 'n_generations': 3, 'attempt_timeout_s': 3.0,
        'verify_repeats': 0})
    wait_until(lambda: driver.driver.dispatcher.cells.keys() == {'cell_1', 'cell_2'}, 60.0,
               'both cells to join')
    wait_until(lambda: any(a.cell_id == 'cell_2' for a in driver.store.attempts('failover')),
               120.0, 'a result from cell_2')
    processes.stop('cell_2', sig=signal.SIGKILL)
    wait_until(lambda: driver.ga.done, 300.0, 'the run to finish on cell_1')
    attempts = driver.store.attempts('failover')
    assert len(attempts) == len({a.key for a in attempts}) == 1 * 6 * 2 * 3
    assert {a.cell_id for a in attempts} == {'cell_1', 'cell_2'}
