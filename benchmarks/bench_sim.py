"""Benchmark of the valve-body spiral attempt: wall time, real-time factor and steps/s.

Run: ``.venv/bin/python benchmarks/bench_sim.py [--attempts N]``. One process, one core.
Also sweeps the speed levers (control period, solver iterations, time step) so their
effect can be read as ratios on a busy machine.
"""

import argparse
import time

from masl_ros.genes import valve_body_reference_genes
from masl_ros.sim.cell import Cell, CellSettings


def measure(settings, attempts):
    """Return (wall s per attempt, real-time factor, physics steps/s, success rate)."""
    cell = Cell(task='valve_body', settings=settings)
    genes = valve_body_reference_genes()
    start = time.perf_counter()
    results = [cell.run_attempt(genes, seed) for seed in range(attempts)]
    wall_s = time.perf_counter() - start
    cell.close()
    simulated_s = sum(result.time_s for result in results)
    steps = simulated_s / settings.time_step_s
    successes = sum(result.succeeded for result in results) / attempts
    return wall_s / attempts, simulated_s / wall_s, steps / wall_s, successes


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--attempts', type=int, default=30)
    args = parser.parse_args()
    variants = [
        ('default (240 Hz physics, 120 Hz control, 10 iterations)', CellSettings()),
        ('control 80 Hz', CellSettings(control_period_steps=3)),
        ('control 240 Hz', CellSettings(control_period_steps=1)),
        ('solver 5 iterations', CellSettings(solver_iterations=5)),
        ('solver 50 iterations', CellSettings(solver_iterations=50)),
        ('physics 480 Hz, control 120 Hz', CellSettings(time_step_s=1 / 480,
                                                        control_period_steps=4)),
    ]
    print(f'{"variant":58s} {"wall/attempt":>12s} {"RTF":>6s} {"steps/s":>8s} {"success":>7s}')
    for name, settings in variants:
        wall_s, rtf, steps_s, success = measure(settings, args.attempts)
        print(f'{name:58s} {wall_s * 1e3:9.1f} ms {rtf:6.1f} {steps_s:8.0f} {success:7.0%}')


if __name__ == '__main__':
    main()
