"""The simulation benchmark runs to its end on this tree (speed itself is not asserted)."""

import os
import subprocess
import sys

import pytest

from helpers.paths import REPO

pytestmark = [pytest.mark.physics]


def test_bench_sim_prints_every_variant_and_both_tasks_physics_ceiling():
    # One attempt per variant: a layout change that breaks the benchmark fails here.
    finished = subprocess.run(
        [sys.executable, os.path.join(REPO, 'benchmarks', 'bench_sim.py'), '--attempts', '1',
         '--rounds', '1'], capture_output=True, text=True, timeout=300, cwd=REPO,
        env=dict(os.environ, PYTHONPATH=REPO, OMP_NUM_THREADS='1'))
    assert finished.returncode == 0, finished.stderr[-2000:]
    assert 'sun_gear, default' in finished.stdout
    assert finished.stdout.count('with no Python at all, at most') == 2
