#!/usr/bin/env python3
"""
The long fault-injection campaign: kills, malformed input and bursts, with figures.

    .venv/bin/python tools/fault_injection.py --kills 30 --fuzz 5000 --seed 1

Starts the installed executables on a domain of their own (loopback discovery), runs an
assisted valve-body run uninterrupted as the reference, then runs the same run again as
often as it takes to kill -9 the driver, the model and the cell ``--kills`` times in all
(each kill checked on the store, each run compared with the reference attempt by attempt);
then fuzzes every topic and service during an unassisted run and bursts requests and
results at it. Prints one table; exits 1 if anything was lost, changed or let through.
"""

import argparse
import os
import sys
import tempfile
import time

import numpy as np

from masl_ros.harness import faults
from masl_ros.harness.graph import (InProcessGraph, local_ros_environment, ProcessGraph,
                                    reserved_domain, wait_until)
from masl_ros.store import census, run_record


FUZZED_RUN = {'n_clans': 2, 'n_children': 3, 'n_repeats': 2, 'n_generations': 3, 'seed': 11,
              'verify_repeats': 0, 'exit_when_done': True}


def _fuzz(processes: ProcessGraph, local: InProcessGraph, folder: str, args, rng) -> dict:
    path = os.path.join(folder, 'trials.db')
    fuzzer = faults.Fuzzer(local.plain_node('fuzzer'))
    memory = {name: faults.rss_mib(p.pid) for name, p in processes.processes.items()}
    driver = processes.start('driver', 'ga_driver', parameters={
        **FUZZED_RUN, 'run_id': 'fuzzed', 'store_path': path})
    started = time.monotonic()
    sent, problems = 0, []
    while sent < args.fuzz:
        n, found = fuzzer.fuzz(rng, 'fuzzed', min(1000, args.fuzz - sent))
        sent, problems = sent + n, problems + found
    bursts = fuzzer.burst(args.burst_predicts, args.burst_results)
    wait_until(lambda: driver.poll() is not None, 900.0, 'the fuzzed run to end')
    for problem in problems[:10]:
        print('  ', problem)
    return {
        'inputs': sent, 'bad answers': len(problems), 'burst': bursts,
        'driver exit': driver.returncode, 'wall_s': time.monotonic() - started,
        'up': all(faults.alive(processes.processes[n]) for n in ('model', faults.CELL)),
        'rss growth MiB': {n: round(faults.rss_mib(p.pid) - memory[n], 1)
                           for n, p in processes.processes.items() if n in memory},
        'store': faults.store_problems(path, 'fuzzed', {}),
        'stored from fuzz': sum(n for (run_id, cell_id), n in census(path).items()
                                if cell_id == 'intruder' or run_id in ('fuzz', 'burst')),
        'identical': run_record(path, 'fuzzed') == faults.direct_record(
            os.path.join(folder, 'direct.db'), 'fuzzed', FUZZED_RUN)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--kills', type=int, default=30, help='kill -9 count in all')
    parser.add_argument('--fuzz', type=int, default=5000, help='malformed inputs to send')
    parser.add_argument('--burst-predicts', type=int, default=1000)
    parser.add_argument('--burst-results', type=int, default=20000)
    parser.add_argument('--max-delay-s', type=float, default=4.0,
                        help='largest random delay before a kill, s')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--keep', help='folder for the store and the logs (default: temp)')
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    folder = args.keep or tempfile.mkdtemp(prefix='masl_faults_')
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, 'trials.db')
    started = time.monotonic()
    with reserved_domain() as domain:
        os.environ.update(local_ros_environment(domain))   # this process's node, too
        with ProcessGraph(domain, log_dir=folder) as processes, \
                InProcessGraph(domain) as local:
            campaigns = faults.kill_runs(faults.AssistedGraph(processes, path), args.kills,
                                         rng, args.max_delay_s)
            for c in campaigns:
                print(f'{c.kills}, identical {c.identical}, {c.wall_s:.0f} s')
            fuzz = _fuzz(processes, local, folder, args, rng)
    kills = {name: sum(c.kills[name] for c in campaigns) for name in campaigns[0].kills}
    problems = [p for c in campaigns for p in c.problems] + fuzz['store']
    print(f'\nkills survived {sum(kills.values())} ({kills}) in {len(campaigns)} runs, '
          f'each identical to the uninterrupted one: {all(c.identical for c in campaigns)}')
    print(f'malformed inputs {fuzz["inputs"]}, answered as good or without a reason: '
          f'{fuzz["bad answers"]}; burst {fuzz["burst"]} requests and results; nodes up: '
          f'{fuzz["up"]}; RSS growth {fuzz["rss growth MiB"]}; stored from fuzz or burst: '
          f'{fuzz["stored from fuzz"]}; fuzzed run exit {fuzz["driver exit"]}, identical '
          f'to the direct loop: {fuzz["identical"]}')
    print(f'store problems (rows lost or changed, keys twice, integrity): {len(problems)}')
    for problem in problems:
        print('  ', problem)
    print(f'wall {time.monotonic() - started:.0f} s; store and logs in {folder}')
    bad = (problems or fuzz['bad answers'] or not fuzz['up'] or fuzz['driver exit']
           or fuzz['stored from fuzz'] or not fuzz['identical'])
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
