"""
The validate study: stored runs' grandparent and clan parents re-run on held-out offsets.

Two tiny valve-body runs (2 clans x 2 members x 2 repeats x 1 generation each) are stored
by the core, then validated on a bank of 2 offsets through the command line.
"""

import json

import numpy as np
import pytest

from masl_ros.runs.runner import run
from masl_ros.search.gene_space import GAConfig
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore
from masl_ros.studies import validate
from masl_ros.studies.held_out import held_out_seeds, run_sequences
from masl_ros.tasks.presets import valve_body_ga_parameters

pytestmark = pytest.mark.physics

RUNS = ('run_a', 'run_b')


@pytest.fixture(scope='module')
def store(tmp_path_factory):
    """Store the two runs (seeds 1 and 2); return the store's path."""
    path = str(tmp_path_factory.mktemp('validate') / 'trials.db')
    cell = Cell('valve_body')
    try:
        with TrialStore(path) as trials:
            for seed, run_id in enumerate(RUNS, start=1):
                config = GAConfig(**dict(valve_body_ga_parameters(), n_clans=2, n_children=1,
                                         n_repeats=2, n_generations=1, seed=seed))
                run(trials, run_id, config, lambda a: cell.run_attempt(a.genes, a.seed),
                    task='valve_body')
    finally:
        cell.close()
    return path


def test_each_run_gets_a_table_and_several_runs_a_row_each(store, tmp_path, capsys):
    numbers = str(tmp_path / 'numbers.json')
    assert validate.main([store, *RUNS, '--seeds', '2', '--json', numbers]) == 0
    out = capsys.readouterr().out
    assert out.startswith('2 held-out seeds (root 0); a failure counts as t_max')
    assert out.count(validate.HEADER) == 2 and out.count(validate.SUMMARY_HEADER) == 1
    assert out.count('(GA best)') == 2
    with open(numbers) as f:
        written = json.load(f)
    assert written['seeds'] == held_out_seeds(2).tolist()
    with TrialStore(store) as trials:
        for run_id, entry in zip(RUNS, written['runs']):
            sequences = run_sequences(trials, run_id)
            assert entry['run_id'] == run_id and entry['best_clan'] == sequences.best_clan
            assert [s['label'] for s in entry['sequences']] == list(sequences.labels)
            for s, genes in zip(entry['sequences'], sequences.genes):
                np.testing.assert_array_equal(s['genes'], genes)
                assert s['expected_time_s'] == pytest.approx(np.mean(s['times_s']))
                assert f"| {s['expected_time_s']:.2f} +- {s['time_se_s']:.2f} |" in out


def test_an_unknown_run_is_refused_naming_the_store(store, capsys):
    with pytest.raises(SystemExit) as stopped:
        validate.main([store, 'no_such_run'], prog='study validate')
    assert stopped.value.code == 2
    assert f"run 'no_such_run' is not in {store}" in capsys.readouterr().err


def test_the_genes_are_named_by_the_layout():
    genes = valve_body_ga_parameters()['grandparent']
    mutable = np.zeros(len(genes), dtype=bool)
    mutable[[6, 7]] = True
    assert validate.gene_text(genes, mutable) == 'radius_m 0.006, speed_m_s 0.02'
