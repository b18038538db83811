"""
Benchmark GA throughput through the full ROS graph (1 and 2 cells) against the core directly.

Run: ``.venv/bin/python benchmarks/bench_graph.py`` (after ``make install``). The cells
are ``controller`` processes; the ``GaDriver`` node runs in this process on an executor
thread. The direct baseline is ``runner.run`` calling ``Cell.run_attempt`` in this
process. Both commit every attempt to a SQLite store (synchronous=FULL, the driver's).
The overhead ratio is graph attempts/s per cell over direct attempts/s.
"""

import os
import platform
import sqlite3
import sys
import tempfile
import time

import numpy as np

from masl_interfaces.msg import GeneSequence, TrialResult
from masl_ros.gene_space import GAConfig
from masl_ros.nodes.controller import RESULTS_TOPIC, TRIAL_QOS
from masl_ros.nodes.ga_driver import GaDriver
from masl_ros.nodes.graph import InProcessGraph, ProcessGraph, reserved_domain, wait_until
from masl_ros.runner import run
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore
from masl_ros.studies import valve_body_ga_parameters

SIZES = {'n_clans': 2, 'n_children': 5, 'n_repeats': 2, 'n_generations': 4, 'seed': 1}
STUDY = valve_body_ga_parameters()
CONFIG = GAConfig(lo=STUDY['lo'], hi=STUDY['hi'], mutable=STUDY['mutable'],
                  sigma0=STUDY['sigma0'], grandparent=STUDY['grandparent'], **SIZES)


def machine_facts() -> str:
    """Return CPU count and model, load average and Python version, on one line."""
    model = next((line.split(':', 1)[1].strip() for line in open('/proc/cpuinfo')
                  if line.startswith('model name')), platform.processor())
    load = ', '.join(f'{x:.2f}' for x in os.getloadavg())
    return (f'{os.cpu_count()} CPUs ({model}), load average {load}, '
            f'Python {platform.python_version()}')


def steady_rate(path: str) -> float:
    """Return attempts/s from the first to the last committed result (start-up left out)."""
    with sqlite3.connect(path) as db:
        n, first, last = db.execute(
            'SELECT COUNT(*), MIN(received_at), MAX(received_at) FROM attempts').fetchone()
    return (n - 1) / (last - first)


def bench_direct(directory: str) -> tuple:
    """Return wall seconds and steady rate of ``runner.run`` on one in-process Cell."""
    cell = Cell(task='valve_body')
    try:
        path = os.path.join(directory, 'direct.db')
        with TrialStore(path) as store:
            start = time.perf_counter()
            run(store, 'direct', CONFIG, lambda a: cell.run_attempt(a.genes, a.seed),
                task='valve_body')
            seconds = time.perf_counter() - start
        return seconds, steady_rate(path)
    finally:
        cell.close()


def bench_graph(directory: str, domain_id: int, n_cells: int) -> tuple:
    """
    Return the wall seconds of the run through ``n_cells`` controller processes.

    Timed from the driver's construction (cells already up) to its last result; also
    returns the steady rate and the mean time a cell spent on one attempt
    (``TrialResult.wall_time_s``).
    """
    names = [f'cell_{i + 1}' for i in range(n_cells)]
    with ProcessGraph(domain_id, log_dir=directory) as processes, \
            InProcessGraph(domain_id) as graph:
        for name in names:
            processes.start(name, 'controller', namespace='/' + name)
        probe = graph.plain_node('probe')
        cell_wall_s = []
        probe.create_subscription(TrialResult, RESULTS_TOPIC,
                                  lambda m: cell_wall_s.append(m.wall_time_s), TRIAL_QOS)
        for name in names:
            ready = probe.create_publisher(GeneSequence, f'/{name}/gene_sequence', TRIAL_QOS)
            wait_until(lambda: ready.get_subscription_count() > 0, 60.0, f'{name} up')
        run_id = f'graph_{n_cells}'
        path = os.path.join(directory, f'{run_id}.db')
        start = time.perf_counter()
        driver = graph.add(GaDriver, parameters={
            'run_id': run_id, 'store_path': path, 'cells': names, **SIZES})
        wait_until(lambda: driver.ga.done, 600.0, f'the {n_cells}-cell run')
        seconds = time.perf_counter() - start
        used = driver.driver.dispatcher.cells
        assert len(used) == n_cells, f'driver used cells {used}'
    return seconds, steady_rate(path), float(np.mean(cell_wall_s))


def main():
    """Run direct, 1-cell and 2-cell, then print one table."""
    os.environ.setdefault('AMENT_PREFIX_PATH', sys.prefix)
    n = CONFIG.n_attempts
    print(machine_facts())
    print(f'valve body, {CONFIG.n_clans} clans x {CONFIG.n_children + 1} x '
          f'{CONFIG.n_repeats} repeats x {CONFIG.n_generations} generations = {n} attempts, '
          f'seed {CONFIG.seed}')
    with tempfile.TemporaryDirectory() as directory, reserved_domain() as domain_id:
        rows = [('direct (runner.run + Cell)', 1, *bench_direct(directory), None)]
        for n_cells in (1, 2):
            rows.append((f'graph, {n_cells} controller process(es)', n_cells,
                         *bench_graph(directory, domain_id, n_cells)))
    direct_rate = n / rows[0][2]
    direct_steady = rows[0][3]
    print(f'{"":<36} {"wall s":>7} {"att/s":>6} {"ratio/cell":>10} {"steady att/s":>12} '
          f'{"ratio/cell":>10} {"cell s/att":>10}')
    for label, n_cells, seconds, steady, cell_wall_s in rows:
        rate = n / seconds
        busy = '' if cell_wall_s is None else f'{cell_wall_s:.3f}'
        print(f'{label:<36} {seconds:>7.2f} {rate:>6.2f} {rate / n_cells / direct_rate:>10.2f} '
              f'{steady:>12.2f} {steady / n_cells / direct_steady:>10.2f} {busy:>10}')
    print("ratio/cell = graph attempts/s / cells / direct attempts/s (wall: from the driver's "
          'construction; steady: first to last committed result); cell s/att = mean '
          'TrialResult.wall_time_s, the time one attempt takes inside the cell')


if __name__ == '__main__':
    main()
