"""
Fault injection (short): kill -9 at random points, malformed input on every interface, bursts.

The long campaign is ``tools/fault_injection.py``; docs/reliability.md has its figures.
"""

import numpy as np
import pytest

from masl_interfaces.srv import Predict
from masl_ros.harness import faults
from masl_ros.harness.graph import wait_until
from masl_ros.store import census, run_record
from masl_ros.tasks.presets import valve_body_reference_genes

pytestmark = [pytest.mark.graph, pytest.mark.physics, pytest.mark.fault]

UNASSISTED_RUN = {'n_clans': 2, 'n_children': 2, 'n_repeats': 2, 'n_generations': 2,
                  'seed': 11, 'verify_repeats': 0, 'exit_when_done': True}


def test_kill_9_of_driver_model_and_cell_at_random_points_loses_and_changes_nothing(
        processes, tmp_path):
    graph = faults.AssistedGraph(processes, str(tmp_path / 'trials.db'), n_generations=3)
    campaigns = faults.kill_runs(graph, 3, np.random.default_rng(13), max_delay_s=2.0)
    assert [p for c in campaigns for p in c.problems] == []
    assert all(c.identical for c in campaigns)
    kills = {name: sum(c.kills[name] for c in campaigns) for name in graph.starts}
    assert kills == {'driver': 1, 'model': 1, faults.CELL: 1}


def test_malformed_input_and_bursts_are_refused_with_reasons_and_leave_the_run_unchanged(
        processes, in_process, tmp_path):
    path = str(tmp_path / 'trials.db')
    processes.start('cell', 'controller', namespace='/' + faults.CELL)
    processes.start('model', 'model', parameters={'store_path': path, 'sync_timeout_s': 0.01,
                                                  'min_sequences': 3})
    fuzzer = faults.Fuzzer(in_process.plain_node('fuzzer'))
    memory_before = {name: faults.rss_mib(p.pid) for name, p in processes.processes.items()}
    driver = processes.start('driver', 'ga_driver', parameters={
        **UNASSISTED_RUN, 'run_id': 'fuzzed', 'store_path': path})

    n_inputs, problems = fuzzer.fuzz(np.random.default_rng(5), 'fuzzed', 500)
    assert n_inputs == 500
    assert problems == []
    fuzzer.burst(n_predicts=100, n_results=2000)

    wait_until(lambda: driver.poll() is not None, 300.0, 'the fuzzed run to end')
    assert driver.returncode == 0, open(processes.log_path('driver')).read()
    for name in ('cell', 'model'):
        process = processes.processes[name]
        assert faults.alive(process), f'{name} went down'
        assert faults.rss_mib(process.pid) < memory_before[name] + 200.0, name
    good = valve_body_reference_genes().ravel().tolist()
    (answer,) = fuzzer.call_all('predict', [Predict.Request(gene_length=20, genes=good)])
    assert answer.success, answer.message
    assert faults.store_problems(path, 'fuzzed', {}) == []
    assert {run_id for run_id, cell_id in census(path)
            if cell_id != 'intruder'} == {'fuzzed'}   # nothing stored from the fuzz
    assert 'intruder' not in {cell_id for _, cell_id in census(path)}
    direct = faults.direct_record(str(tmp_path / 'direct.db'), 'fuzzed', UNASSISTED_RUN)
    assert run_record(path, 'fuzzed') == direct
