"""
Time the paper's full valve-body study through the installed executables.

Run: ``.venv/bin/python benchmarks/bench_study.py [--cells 2]`` (after ``make install``).
``params/valve_body.yaml`` as installed (4 clans x 10 children x 5 repeats x 20 generations
= 4400 attempts, unassisted, as in the paper), verification off (the paper has none):
``--cells`` ``controller`` processes and the ``ga_driver`` process, started as
``ros2 run`` starts them, on a reserved domain with loopback discovery. Wall time runs
from starting the driver (cells up) to its exit when done.
"""

import argparse
import os
import sqlite3
import sys
import tempfile
import time

from ament_index_python.packages import get_package_share_directory
from bench_graph import machine_facts

from masl_interfaces.msg import GeneSequence
from masl_ros.harness.graph import InProcessGraph, ProcessGraph, reserved_domain, wait_until
from masl_ros.nodes.topics import TRIAL_QOS


def main():
    """Run the study once and print its wall time."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--cells', type=int, default=2, help='controller processes')
    parser.add_argument('--generations', type=int, default=20,
                        help='fewer for a quick look (the study has 20)')
    options = parser.parse_args()
    os.environ.setdefault('AMENT_PREFIX_PATH', sys.prefix)
    params = os.path.join(get_package_share_directory('masl_ros'), 'params', 'valve_body.yaml')
    print(f'{machine_facts()}; {params}, {options.generations} generations, '
          f'{options.cells} cells', flush=True)
    names = [f'cell_{i + 1}' for i in range(options.cells)]
    with tempfile.TemporaryDirectory() as folder, reserved_domain() as domain_id, \
            ProcessGraph(domain_id, log_dir=folder) as graph, \
            InProcessGraph(domain_id) as probe_graph:
        probe = probe_graph.plain_node('probe')
        for name in names:
            graph.start(name, 'controller', namespace='/' + name)
            ready = probe.create_publisher(GeneSequence, f'/{name}/gene_sequence', TRIAL_QOS)
            wait_until(lambda: ready.get_subscription_count() > 0, 120.0, f'{name} up')
        store = os.path.join(folder, 'trials.db')
        start = time.monotonic()
        driver = graph.start('ga_driver', 'ga_driver', params_file=params, parameters={
            'store_path': store, 'cells': names, 'verify_repeats': 0,
            'n_generations': options.generations, 'exit_when_done': True})
        wait_until(lambda: driver.poll() is not None, 7200.0, 'the driver to finish')
        wall_s = time.monotonic() - start
        assert driver.returncode == 0, open(graph.log_path('ga_driver')).read()[-3000:]
        with sqlite3.connect(store) as db:
            n, first, last = db.execute('SELECT COUNT(*), MIN(received_at), MAX(received_at) '
                                        'FROM attempts').fetchone()
            per_cell = db.execute('SELECT cell_id, COUNT(*) FROM attempts GROUP BY cell_id '
                                  'ORDER BY cell_id').fetchall()
    print(f'{n} attempts in {wall_s:.1f} s wall ({n / wall_s:.2f} attempts/s; first to last '
          f'result {last - first:.1f} s), per cell: '
          + ', '.join(f'{cell} {count}' for cell, count in per_cell))


if __name__ == '__main__':
    main()
