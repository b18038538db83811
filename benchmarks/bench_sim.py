"""
Benchmark of the simulated attempt: wall time, real-time factor and steps/s.

Run: ``.venv/bin/python benchmarks/bench_sim.py [--attempts N] [--rounds R] [--against REV..]``
(one process, one core). Prints the machine, the settings, a sweep of the speed levers
(control period, solver iterations, time step) on the valve body to read as ratios on a
busy machine, the sun-gear attempt (reference genes, default settings) in the same rounds,
and where the time of a default attempt goes (cProfile). ``--against REV..`` first times the
default attempt of the valve body and the puzzle with the code of each git revision and of
this tree, in separate processes, rounds interleaved so that the load hits all alike.
"""

import argparse
import cProfile
import dataclasses
import importlib
import json
import os
import platform
import pstats
import subprocess
import sys
import tempfile
import time

import numpy as np
import pybullet

from masl_ros.sim.cell import Cell, CellSettings

TASK_OPTIONS = {'offset_range_m': 0.003}
# task -> (reference genes function, options); the function is looked up when measured, in
# the first of REFERENCE_MODULES that has it (--against runs revisions of other layouts,
# or that predate a task); the sweep runs the valve body, the sun gear its default.
TASKS = {'valve_body': ('valve_body_reference_genes', TASK_OPTIONS),
         'pentagon_puzzle': ('pentagon_reference_genes', {}),
         'sun_gear': ('sun_gear_reference_genes', {})}
REFERENCE_MODULES = ('masl_ros.tasks.presets',   # since the first re-layout (13423af)
                     'masl_ros.genes', 'masl_ros.tasks.pentagon_puzzle', 'masl_ros.tasks.sun_gear')
BEFORE_AFTER = ('valve_body', 'pentagon_puzzle')   # the tasks --against compares
TREE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Where an attempt's wall time goes: (label, function name in the profile, time measure).
PROFILE_PARTS = (
    ('physics (stepSimulation)', 'stepSimulation', 'tottime'),
    ('inverse kinematics (closed form)', 'inverse', 'cumtime'),
    ('F/T sensor reads', 'sample', 'cumtime'),
    ('joint servo commands', 'command', 'cumtime'),
)


def cpu_model():
    """Return the CPU model name from /proc/cpuinfo (or the platform's guess)."""
    try:
        with open('/proc/cpuinfo') as cpuinfo:
            for line in cpuinfo:
                if line.startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or 'unknown'


def print_machine_and_settings(attempts):
    """Print the facts a reader needs to compare these numbers with another run."""
    load = ', '.join(f'{value:.2f}' for value in os.getloadavg())
    print(f'machine: {cpu_model()}, nproc {os.cpu_count()}, load average {load}')
    print(f'python {platform.python_version()}, numpy {np.__version__}, pybullet API '
          f'{pybullet.getAPIVersion()}')
    genes = reference_genes(TASKS['valve_body'][0])
    print(f'task valve_body {TASK_OPTIONS}, reference genes (stage 1) '
          f'[{", ".join(f"{value:g}" for value in genes[:9])}], seeds 0..{attempts - 1}')
    print(f'default {CellSettings()}')
    print()


def measure(settings, attempts, task='valve_body'):
    """Return (wall s per attempt, real-time factor, physics steps/s, success rate, CPU s)."""
    function, options = TASKS[task]
    cell = Cell(task=task, settings=settings, **options)
    genes = reference_genes(function)
    start, start_cpu = time.perf_counter(), time.process_time()
    results = [cell.run_attempt(genes, seed) for seed in range(attempts)]
    wall_s, cpu_s = time.perf_counter() - start, time.process_time() - start_cpu
    cell.close()
    simulated_s = sum(result.time_s for result in results)
    steps = simulated_s / settings.time_step_s
    successes = sum(result.succeeded for result in results) / attempts
    return wall_s / attempts, simulated_s / wall_s, steps / wall_s, successes, cpu_s / attempts


def reference_genes(function: str):
    """Return the genes ``function()`` gives, from the first module of the tree that has it."""
    for module in REFERENCE_MODULES:
        try:
            found = getattr(importlib.import_module(module), function, None)
        except ModuleNotFoundError:
            continue
        if found is not None:
            return found()
    raise LookupError(f'no module of {REFERENCE_MODULES} has {function}()')


def revision_tree(revision, folder):
    """Write the ``masl_ros`` and ``urdf`` of git ``revision`` into ``folder``; return it."""
    archive = subprocess.run(['git', '-C', TREE, 'archive', revision, 'masl_ros', 'urdf'],
                             check=True, capture_output=True).stdout
    os.makedirs(folder)
    subprocess.run(['tar', '-x', '-C', folder], input=archive, check=True)
    return folder


def measure_in(tree, task, attempts):
    """Return :func:`measure` of the default settings run by the code in ``tree``."""
    env = dict(os.environ, PYTHONPATH=tree)
    output = subprocess.run([sys.executable, __file__, '--child', task, '--attempts',
                             str(attempts)], env=env, cwd=tree, check=True,
                            capture_output=True, text=True).stdout
    return tuple(json.loads(output.splitlines()[-1]))


def compare(revisions, attempts, rounds):
    """Print the default attempt of each task with the code of each of ``revisions`` and ours."""
    with tempfile.TemporaryDirectory() as folder:
        trees = {revision: revision_tree(revision, os.path.join(folder, revision))
                 for revision in revisions}
        trees['this tree'] = TREE
        best = {}
        for _ in range(rounds):
            for task in BEFORE_AFTER:
                for name, tree in trees.items():
                    run = measure_in(tree, task, attempts)
                    best[task, name] = min(best.get((task, name), run), run)
    print(f'before/after: fastest of {rounds} interleaved rounds of {attempts} attempts, '
          'default settings, separate processes')
    print(f'{"task":16s} {"code":12s} {"wall/attempt":>12s} {"RTF":>6s} {"CPU/attempt":>11s} '
          f'{"RTF CPU":>7s} {"success":>7s}')
    for (task, name), (wall_s, rtf, _, success, cpu_s) in sorted(
            best.items(), key=lambda item: BEFORE_AFTER.index(item[0][0])):
        print(f'{task:16s} {name:12s} {wall_s * 1e3:9.1f} ms {rtf:6.1f} {cpu_s * 1e3:8.1f} ms '
              f'{rtf * wall_s / cpu_s:7.1f} {success:7.0%}')
    print()


def profile_shares(attempts, task='valve_body'):
    """Return [(label, share of wall time)] of a default run of ``task``, from cProfile."""
    profiler = cProfile.Profile()
    profiler.runcall(measure, CellSettings(), attempts, task)
    stats = pstats.Stats(profiler).stats
    total_s = max(entry[3] for entry in stats.values())   # measure()'s cumulative time
    shares = []
    for label, name, kind in PROFILE_PARTS:
        column = 2 if kind == 'tottime' else 3
        spent_s = sum(entry[column] for (_, _, function), entry in stats.items()
                      if function in (name, f'<built-in method pybullet.{name}>'))
        shares.append((label, spent_s / total_s))
    rest = 1.0 - sum(share for _, share in shares)
    return shares + [('the rest (Python control loop)', rest)]


VARIANTS = (
    ('default (240 Hz physics, 120 Hz control, 10 iterations)', CellSettings()),
    ('control 80 Hz', CellSettings(control_period_steps=3)),
    ('control 240 Hz', CellSettings(control_period_steps=1)),
    ('solver 5 iterations', CellSettings(solver_iterations=5)),
    ('solver 50 iterations', CellSettings(solver_iterations=50)),
    ('physics 480 Hz, control 120 Hz', CellSettings(time_step_s=1 / 480,
                                                    control_period_steps=4)),
    ('physics 120 Hz, control 120 Hz', CellSettings(time_step_s=1 / 120,
                                                    control_period_steps=1)),
)


def changed_settings(settings):
    """Return the fields of ``settings`` that differ from the default, for the table."""
    default = dataclasses.asdict(CellSettings())
    return {key: value for key, value in dataclasses.asdict(settings).items()
            if value != default[key]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--attempts', type=int, default=40, help='seeded attempts per run')
    parser.add_argument('--rounds', type=int, default=3,
                        help='round-robin repeats of the sweep; the fastest round is shown')
    parser.add_argument('--against', metavar='REV', nargs='+', default=[],
                        help='first compare the valve body and the puzzle with the code of '
                        'these git revisions')
    parser.add_argument('--child', choices=sorted(TASKS), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:   # one measurement for compare(), by the code on PYTHONPATH
        print(json.dumps(measure(CellSettings(), args.attempts, args.child)))
        return
    print_machine_and_settings(args.attempts)
    if args.against:
        compare(args.against, args.attempts, args.rounds)
    best = {}
    for _ in range(args.rounds):   # interleaved, so a busy spell hits all variants alike
        for name, settings in VARIANTS:
            run = measure(settings, args.attempts)
            best[name] = min(best.get(name, run), run)
        run = measure(CellSettings(), args.attempts, 'sun_gear')
        best['sun_gear'] = min(best.get('sun_gear', run), run)
    print(f'fastest of {args.rounds} interleaved rounds of {args.attempts} attempts each')
    print(f'{"variant":58s} {"wall/attempt":>12s} {"RTF":>6s} {"steps/s":>8s} {"success":>7s}')
    for name, settings in VARIANTS:
        wall_s, rtf, steps_s, success, _ = best[name]
        changed = changed_settings(settings)
        print(f'{name:58s} {wall_s * 1e3:9.1f} ms {rtf:6.1f} {steps_s:8.0f} {success:7.0%}'
              + (f'   {changed}' if changed else ''))
    wall_s, rtf, steps_s, success, _ = best['sun_gear']
    print(f'{"sun_gear, default (2 stages, reference genes)":58s} {wall_s * 1e3:9.1f} ms '
          f'{rtf:6.1f} {steps_s:8.0f} {success:7.0%}')
    print()
    for task in ('valve_body', 'sun_gear'):
        print(f'where a default {task} attempt spends its wall time (cProfile, '
              f'{args.attempts} attempts; profiling slows the Python, not the physics):')
        shares = profile_shares(args.attempts, task)
        for label, share in shares:
            print(f'  {label:30s} {share:6.1%}')
        rtf = best[VARIANTS[0][0] if task == 'valve_body' else task][1]
        print(f'  with no Python at all, at most {rtf / shares[0][1]:.1f}x real time '
              f'({rtf:.1f}x now / physics share)')


if __name__ == '__main__':
    main()
