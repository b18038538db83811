"""
Benchmark GA throughput through the ROS graph with N cells against the machine's limit.

Run: ``.venv/bin/python benchmarks/bench_graph.py [--cells 4] [--rounds 2] [--hogs 0]
[--plot PNG]`` (after ``make install``). In one run, on one fixed reduced valve-body GA:

- **direct**: ``runner.run`` calling ``Cell.run_attempt`` in this process, every attempt
  committed to a SQLite store (synchronous=FULL, the driver's);
- **limit, N processes**: the direct run's attempts (genes and seed) dealt round-robin to N
  processes side by side, each with a ``Cell`` of its own, no ROS and no store: what N cells
  can do on this machine at best;
- **graph, N cells**: N ``controller`` processes and the ``GaDriver`` node in this process,
  so every attempt crosses DDS twice (``GeneSequence`` out, ``TrialResult`` back).

Wall time runs from the start signal (limit) or the driver's construction, cells already
up (graph), to the last result: the first round is included. Every variant runs
``--rounds`` times, interleaved (a busy spell of the shared machine hits all alike); the
table shows each one's fastest round. ``--hogs K`` keeps K busy processes running
throughout, a machine under load.
"""

import argparse
import contextlib
import multiprocessing
import os
import platform
import subprocess
import sys
import tempfile
import time
from typing import NamedTuple

import numpy as np

from masl_interfaces.msg import GeneSequence
from masl_ros.harness.graph import InProcessGraph, ProcessGraph, reserved_domain, wait_until
from masl_ros.nodes.ga_driver import GaDriver
from masl_ros.nodes.topics import TRIAL_QOS
from masl_ros.runs.runner import run
from masl_ros.search.gene_space import GAConfig
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore
from masl_ros.tasks.presets import valve_body_ga_parameters

SIZES = {'n_clans': 4, 'n_children': 5, 'n_repeats': 2, 'n_generations': 2, 'seed': 1}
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


class Timing(NamedTuple):
    """
    Wall seconds of a variant, CPU seconds of all its processes and of its driver side.

    ``robot_cpu_s``: of the cells' CPU, their robot threads' (each cell's busiest thread).
    """

    wall_s: float
    cpu_s: float
    driver_cpu_s: float = 0.0
    robot_cpu_s: float = 0.0


FOREVER = Timing(np.inf, np.inf)


def cpu_s(pid: int, thread: str = '') -> float:
    """Return the CPU seconds (user + system) process ``pid`` (or its ``thread``) used (/proc)."""
    path = f'/proc/{pid}/task/{thread}/stat' if thread else f'/proc/{pid}/stat'
    with open(path) as stream:
        fields = stream.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def thread_cpu_s(pid: int) -> dict:
    """Return each thread id of process ``pid`` with the CPU seconds it used so far."""
    seconds = {}
    for thread in os.listdir(f'/proc/{pid}/task'):
        with contextlib.suppress(FileNotFoundError):   # a thread that ended meanwhile
            seconds[thread] = cpu_s(pid, thread)
    return seconds


def busiest_thread_s(before: dict, after: dict) -> float:
    """Return the most CPU seconds one thread used between two ``thread_cpu_s`` readings."""
    return max(seconds - before.get(thread, 0.0) for thread, seconds in after.items())


def bench_direct(directory: str, label: str) -> tuple:
    """Return the Timing of ``runner.run`` on one in-process Cell and the attempts it ran."""
    cell = Cell(task='valve_body')
    attempts = []

    def evaluate(attempt):
        attempts.append((attempt.genes, attempt.seed))
        return cell.run_attempt(attempt.genes, attempt.seed)
    try:
        with TrialStore(os.path.join(directory, f'direct_{label}.db')) as store:
            start, start_cpu_s = time.perf_counter(), time.process_time()
            run(store, 'direct', CONFIG, evaluate, task='valve_body')
            return Timing(time.perf_counter() - start,
                          time.process_time() - start_cpu_s), attempts
    finally:
        cell.close()


def _limit_worker(attempts, ready, go, finished) -> None:
    cell = Cell(task='valve_body')
    ready.put(True)
    go.wait()
    start_cpu_s = time.process_time()
    for genes, seed in attempts:
        cell.run_attempt(genes, seed)
    finished.put((time.monotonic(), time.process_time() - start_cpu_s))
    cell.close()


def bench_limit(attempts: list, n_processes: int) -> Timing:
    """Return the Timing of ``attempts`` dealt to ``n_processes`` bare Cell processes."""
    spawn = multiprocessing.get_context('spawn')
    ready, finished, go = spawn.Queue(), spawn.Queue(), spawn.Event()
    workers = [spawn.Process(target=_limit_worker,
                             args=(attempts[i::n_processes], ready, go, finished))
               for i in range(n_processes)]
    for worker in workers:
        worker.start()
    for _ in workers:
        ready.get(timeout=120.0)
    start = time.monotonic()
    go.set()
    ends, cpus_s = zip(*(finished.get(timeout=600.0) for _ in workers))
    for worker in workers:
        worker.join()
    return Timing(max(ends) - start, sum(cpus_s))


def bench_graph(directory: str, domain_id: int, n_cells: int, label: str) -> Timing:
    """
    Return the Timing of the run through ``n_cells`` controller processes.

    Timed from the driver's construction (cells already up) to the GA's last result, CPU
    of the cells and of this process (the driver; nothing else here listens to results).
    """
    names = [f'cell_{i + 1}' for i in range(n_cells)]
    with ProcessGraph(domain_id, log_dir=directory) as processes, \
            InProcessGraph(domain_id) as graph:
        for name in names:
            processes.start(name, 'controller', namespace='/' + name)
        probe = graph.plain_node('probe')
        for name in names:
            ready = probe.create_publisher(GeneSequence, f'/{name}/gene_sequence', TRIAL_QOS)
            wait_until(lambda: ready.get_subscription_count() > 0, 60.0, f'{name} up')
        run_id = f'graph_{n_cells}_{label}'
        pids = [processes.processes[name].pid for name in names]
        start, driver_cpu_s = time.perf_counter(), time.process_time()
        cells_cpu_s = sum(map(cpu_s, pids))
        threads_before = [thread_cpu_s(pid) for pid in pids]
        driver = graph.add(GaDriver, parameters={
            'run_id': run_id, 'store_path': os.path.join(directory, f'{run_id}.db'),
            'cells': names, 'verify_repeats': 0, **SIZES})
        wait_until(lambda: driver.ga.done, 600.0, f'the {n_cells}-cell run')
        wall_s, driver_cpu_s = time.perf_counter() - start, time.process_time() - driver_cpu_s
        robot_cpu_s = sum(busiest_thread_s(before, thread_cpu_s(pid))
                          for pid, before in zip(pids, threads_before))
        timing = Timing(wall_s, sum(map(cpu_s, pids)) - cells_cpu_s + driver_cpu_s,
                        driver_cpu_s, robot_cpu_s)
        used = driver.driver.dispatcher.cells
        assert len(used) == n_cells, f'driver used cells {used}'
    return timing


def save_scaling_plot(rows: list, path: str, title: str) -> None:
    """Write attempts/s against cells, graph and limit side by side, to ``path``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    figure = Figure(figsize=(6.4, 4.0), dpi=100)
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    cells = np.array([row[0] for row in rows])
    for offset, column, label in ((-0.2, 1, 'limit: N bare Cell processes, no ROS'),
                                  (0.2, 2, 'graph: N controller processes + driver')):
        axes.bar(cells + offset, [row[column] for row in rows], width=0.4, label=label)
    axes.set_xticks(cells)
    axes.set_xlabel('cells (processes)')
    axes.set_ylabel('attempts / s')
    axes.set_title(title, fontsize=9)
    axes.legend(loc='upper left', fontsize=8)
    figure.tight_layout()
    figure.savefig(path)


def main():
    """Run direct, then limit and graph for 1..N cells; print one table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--cells', type=int, default=4, help='largest number of cells')
    parser.add_argument('--rounds', type=int, default=2, help='runs of every variant')
    parser.add_argument('--hogs', type=int, default=0, help='busy processes kept running')
    parser.add_argument('--plot', default='', help='write the scaling plot (PNG) here')
    options = parser.parse_args()
    os.environ.setdefault('AMENT_PREFIX_PATH', sys.prefix)
    hogs = [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
            for _ in range(options.hogs)]
    try:
        facts = machine_facts()
        print(facts)
        n = CONFIG.n_attempts
        print(f'valve body, {CONFIG.n_clans} clans x {CONFIG.n_children + 1} x '
              f'{CONFIG.n_repeats} repeats x {CONFIG.n_generations} generations = {n} '
              f'attempts, seed {CONFIG.seed}, {options.hogs} busy processes beside, best of '
              f'{options.rounds} rounds')
        with tempfile.TemporaryDirectory() as directory, reserved_domain() as domain_id:
            direct, attempts = bench_direct(directory, 'r0')
            limit, graph = {}, {}
            for round_index in range(options.rounds):
                if round_index:
                    direct = min(direct, bench_direct(directory, f'r{round_index}')[0])
                for n_cells in range(1, options.cells + 1):
                    limit[n_cells] = min(limit.get(n_cells, FOREVER),
                                         bench_limit(attempts, n_cells))
                    graph[n_cells] = min(graph.get(n_cells, FOREVER),
                                         bench_graph(directory, domain_id, n_cells,
                                                     f'r{round_index}'))
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()
    print(f'direct (runner.run + Cell + store): {n / direct.wall_s:.2f} attempts/s, '
          f'{1e3 * direct.cpu_s / n:.1f} CPU ms/attempt; graph with 1 cell / direct: '
          f'{direct.wall_s / graph[1].wall_s:.2f}')
    print(f'{"cells":>5} {"limit att/s":>11} {"graph att/s":>11} {"graph/limit":>11} '
          f'{"limit xN":>8} {"graph xN":>8} {"limit CPU ms/att":>16} {"graph CPU ms/att":>16} '
          f'{"of it driver":>12} {"of it robots":>12}')
    rows = []
    for n_cells in sorted(limit):
        rows.append((n_cells, n / limit[n_cells].wall_s, n / graph[n_cells].wall_s))
        print(f'{n_cells:>5} {rows[-1][1]:>11.2f} {rows[-1][2]:>11.2f} '
              f'{limit[n_cells].wall_s / graph[n_cells].wall_s:>11.2f} '
              f'{limit[1].wall_s / limit[n_cells].wall_s:>8.2f} '
              f'{graph[1].wall_s / graph[n_cells].wall_s:>8.2f} '
              f'{1e3 * limit[n_cells].cpu_s / n:>16.1f} {1e3 * graph[n_cells].cpu_s / n:>16.1f} '
              f'{1e3 * graph[n_cells].driver_cpu_s / n:>12.1f} '
              f'{1e3 * graph[n_cells].robot_cpu_s / n:>12.1f}')
    print('limit = the same attempts dealt to N bare Cell processes (no ROS, no store); '
          "graph wall from the driver's construction; xN = rate over the 1-process rate; "
          'CPU = all processes of the variant (graph: cells + this one, the driver side; '
          "robots: the cells' robot threads, the rest of the cells is their executors and "
          'DDS)')
    if options.plot:
        save_scaling_plot(rows, options.plot, f'valve body GA, {n} attempts, best of '
                          f'{options.rounds} rounds\n{facts.split(", Python")[0]}')
        print(f'plot: {options.plot}')


if __name__ == '__main__':
    main()
