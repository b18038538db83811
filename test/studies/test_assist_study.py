"""
The assist study's pure side: its arms, the run files, their held-out validation and summary.

The study runs its graphs over ROS (``assist.run_arm``, from the installed executables); here
two unassisted runs of the reduced valve-body file (2 clans x 2 members x 2 repeats x 2
generations) are stored by the core instead, and written, validated and summarised exactly
as the study does after a graph has ended. No ROS graph is started.
"""

import csv
import os

import numpy as np
import pytest
import yaml

from masl_ros.runs.runner import run
from masl_ros.search.plots import best_clan_time_s
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore
from masl_ros.studies import assist, assist_report
from masl_ros.studies.direct import ga_config, study_parameters
from masl_ros.studies.files import load_json, params_path

pytestmark = pytest.mark.physics

TINY = {'n_clans': 2, 'n_children': 1, 'n_repeats': 2, 'n_generations': 2}
SEEDS = (1, 2)


@pytest.fixture(scope='module')
def study(tmp_path_factory):
    """Store and write the unassisted arm's runs; return ``(out, work, {seed: GA history})``."""
    folder = tmp_path_factory.mktemp('assist')
    out, work = str(folder / 'out'), str(folder / 'work')
    os.makedirs(out)
    params = {**study_parameters(params_path('valve_body_reduced.yaml')), **TINY}
    histories = {}
    cell = Cell('valve_body')
    try:
        for seed in SEEDS:
            name = f'unassisted_seed{seed}'
            os.makedirs(os.path.join(work, name))
            store_path = os.path.join(work, name, 'trials.db')
            run_id = f'study_assist-{name}'
            with TrialStore(store_path) as store:
                outcome = run(store, run_id, ga_config(params, seed),
                              lambda a: cell.run_attempt(a.genes, a.seed), task='valve_body')
            histories[seed] = outcome.ga.history
            assist_report.write_run(out, name, store_path, run_id, arm='unassisted', seed=seed,
                                    wall_s=1.0, final_quality={'quality': 0.5})
    finally:
        cell.close()
    return out, work, histories


def test_a_run_file_holds_the_learning_curve_replayed_from_the_store(study):
    out, _, histories = study
    for seed in SEEDS:
        record = load_json(os.path.join(out, f'unassisted_seed{seed}.json'))
        assert (record['arm'], record['seed'], record['final_quality']) == \
            ('unassisted', seed, {'quality': 0.5})
        assert (record['n_attempts'], record['attempts_per_generation']) == (16, 8)
        assert record['best_clan_time_s'] == best_clan_time_s(histories[seed]).tolist()
        assert record['children_by_origin'] == {'0': {'random': 2}, '1': {'random': 2}}
        assert len(record['generations']) == 2


def test_a_run_files_attempts_are_every_stored_attempt_in_plan_order(study):
    out, work, _ = study
    with open(os.path.join(out, 'unassisted_seed1.csv'), newline='') as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == assist_report.ATTEMPT_COLUMNS
    with TrialStore(os.path.join(work, 'unassisted_seed1', 'trials.db')) as store:
        stored = store.attempts('study_assist-unassisted_seed1')
    keys = [(int(r[2]), int(r[3]), int(r[4]), int(r[1])) for r in rows[1:]]
    assert keys == sorted((a.attempt.trial.generation, a.attempt.trial.clan,
                           a.attempt.trial.member, a.attempt.repeat) for a in stored)


def test_the_report_validates_the_final_parents_and_summarises_the_arm(study, capsys):
    out, work, histories = study
    png = os.path.join(out, 'assist.png')
    arguments = ['--report', '--held-out', '2', '--out', out, '--work', work, '--png', png]
    assert assist.main(arguments, prog='study assist') == 0
    assert os.path.isfile(png) and os.path.isfile(os.path.join(out, 'grandparent_held_out.json'))
    summary = load_json(os.path.join(out, 'summary.json'))
    assert '"reached": "2/2"' in capsys.readouterr().out
    assert summary['seeds'] == list(SEEDS) and list(summary['arms']) == ['unassisted']
    arm = summary['arms']['unassisted']
    curves = np.array([best_clan_time_s(histories[s]) for s in SEEDS])
    np.testing.assert_allclose(arm['best_clan_time_s_mean'], curves.mean(axis=0))
    assert arm['final_time_s'] == {str(s): curves[i, -1] for i, s in enumerate(SEEDS)}
    for seed, best in zip(SEEDS, arm['held_out_best']):
        held_out = load_json(os.path.join(out, f'unassisted_seed{seed}.json'))['held_out']
        assert (held_out['n_seeds'], len(held_out['parents'])) == (2, 2)
        parent = held_out['parents'][held_out['best_clan']]
        assert best['expected_time_s'] == parent['expected_time_s'] == np.mean(parent['times_s'])


def test_the_attempts_to_reach_a_level_count_whole_generations():
    assert assist_report.attempts_to_reach([3.0, 2.0, 1.0], 2.0, 8) == 16
    assert assist_report.attempts_to_reach([3.0, 2.5], 2.0, 8) is None


def test_an_arm_is_its_valve_body_file_or_the_given_study_with_the_arm_as_assist():
    assert assist_report.arm_study('model_ranked') == ('valve_body_assisted', {})
    assert assist_report.arm_study('unassisted', 'pentagon_puzzle_2param') == \
        ('pentagon_puzzle_2param', {'assist': 'none'})
    with pytest.raises(ValueError, match=r"unknown arm 'gentle'; allowed: \['model_ranked'"):
        assist_report.arm_study('gentle')


def test_a_runs_parameter_file_is_the_study_file_with_the_runs_driver_values(tmp_path):
    path = assist_report.run_params('valve_body_reduced', str(tmp_path / 'params.yaml'),
                                    {'seed': 4, 'store_path': '/tmp/s.db', 'assist': 'none'})
    with open(path) as f:
        written = yaml.safe_load(f)
    study = assist_report.study_params('valve_body_reduced')
    driver = written['ga_driver']['ros__parameters']
    assert (driver['seed'], driver['store_path']) == (4, '/tmp/s.db')
    assert written['/**']['ros__parameters']['store_path'] == '/tmp/s.db'
    assert written['model'] == study['model']


@pytest.mark.parametrize('arguments, message', [
    (['--arms', 'gentle'], "argument --arms: invalid choice: 'gentle'"),
    (['--cells', 'two'], "argument --cells: invalid int value: 'two'"),
])
def test_the_command_line_refuses_bad_arguments(arguments, message, capsys):
    with pytest.raises(SystemExit) as stopped:
        assist.main(arguments, prog='study assist')
    assert stopped.value.code == 2
    error = capsys.readouterr().err
    assert error.startswith('usage: study assist') and message in error
