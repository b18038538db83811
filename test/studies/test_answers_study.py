"""
The answers study: runs resumable from their stores, their answers measured held out.

A tiny study of the puzzle's Table II genes (1 clan x 3 members x 2 repeats x 2 generations,
verified at the end on 2 repeats) runs in process for two arms; the report, the generation
table and the budget comparison are then computed from what the runs stored.
"""

import dataclasses
import json
import os

import numpy as np
import pytest

from masl_ros.search.gene_space import GAConfig
from masl_ros.search.verification import VerifySettings
from masl_ros.store import TrialStore
from masl_ros.studies import answers, answers_report, answers_runs
from masl_ros.trial import CHILD, Outcome

pytestmark = pytest.mark.physics

TINY = {'params': 'pentagon_puzzle_2param.yaml', 'n_generations': 2,
        'ga': {'n_clans': 1, 'n_children': 2, 'n_repeats': 2},
        'verify': VerifySettings(repeats=2), 'hidden': (4,), 'quality_per_generation': True}
ARMS = ['paper', 'paper_model_ranked']
HELD_OUT = 3


@pytest.fixture(scope='module')
def study(tmp_path_factory):
    """Run the tiny study's two arms (seed 1) into a work folder; yield it, study in place."""
    work = str(tmp_path_factory.mktemp('answers'))
    with pytest.MonkeyPatch.context() as patch:
        patch.setitem(answers_runs.STUDIES, 'tiny', TINY)
        patch.setitem(answers_report.COMPARISONS, 'tiny_task', {30: 'tiny'})
        for arm in ARMS:
            answers_runs.run_one(('tiny', arm, 1, work))
        yield work


def record(work, arm):
    with open(os.path.join(work, f'tiny_{arm}_s1.json')) as f:
        return json.load(f)


def test_a_run_writes_its_learning_curve_verdict_and_attempt_counts(study):
    paper = record(study, 'paper')
    assert (paper['study'], paper['arm'], paper['seed'], paper['assist']) == \
        ('tiny', 'paper', 1, 'none')
    assert [g['generation'] for g in paper['ga_curve']] == [0, 1]
    assert [g['attempts'] for g in paper['ga_curve']] == [6, 12]
    (point,) = paper['verification_points']
    verified = len(point['verdict']['candidates']) * 2
    assert point['generation'] == 1 and point['attempts'] == 12 + verified
    assert paper['n_attempts'] == 12 + verified == sum(paper['outcomes'].values())
    assert [q['generation'] for q in paper['quality_curve']] == [0, 1]
    assert set(paper['final_quality']) == set(answers_runs.QUALITY_FIELDS)
    assert record(study, 'paper_model_ranked')['assist'] == 'model_ranked'


def test_a_finished_run_is_not_run_again_and_a_lost_record_is_rebuilt_from_the_store(study):
    path = os.path.join(study, 'tiny_paper_s1.json')
    written = os.stat(path).st_mtime_ns
    assert answers_runs.run_one(('tiny', 'paper', 1, study)) == path
    assert os.stat(path).st_mtime_ns == written
    before = record(study, 'paper')
    os.rename(path, path + '.lost')
    try:
        answers_runs.run_one(('tiny', 'paper', 1, study))   # resumed: every attempt replayed
        again = record(study, 'paper')
    finally:
        os.replace(path + '.lost', path)
    with TrialStore(os.path.join(study, 'tiny_paper_s1.db')) as store:
        assert store.count('tiny_paper_s1') == before['n_attempts']
    for name in ('wall_s', 'quality_curve'):   # a resume sees no new generation
        before.pop(name), again.pop(name, None)
    assert again == before


def test_an_arm_is_the_study_file_with_the_arms_options_and_the_studys_budget(study):
    config, assist, params = answers_runs.arm_setup('tiny', 'robust', 4)
    assert (config.selection, config.lcb_z, config.common_offsets) == ('lcb', 2.0, True)
    assert (config.n_clans, config.n_children, config.n_repeats, config.n_generations,
            config.seed) == (1, 2, 2, 2, 4)
    assert assist == 'none' and params['task'] == 'pentagon_puzzle'
    assert answers_runs.arm_setup('tiny', 'cmaes_model_ranked', 1)[1] == 'model_ranked'


def test_an_arm_may_change_the_studys_verification_and_nothing_else():
    study = answers_runs.STUDIES['valve_body']['verify']
    keep = answers_runs.arm_verify('valve_body', 'paper_keep_answer')
    assert keep.keep_answer and keep == dataclasses.replace(study, keep_answer=True)
    assert answers_runs.arm_verify('valve_body', 'paper') == study
    assert answers_runs.arm_setup('valve_body', 'paper_keep_answer', 1)[0].to_dict() == \
        answers_runs.arm_setup('valve_body', 'paper', 1)[0].to_dict()


def test_the_report_measures_every_answer_on_the_held_out_bank(study, tmp_path):
    summary, cache = answers_report.report(study, 'tiny', str(tmp_path), HELD_OUT, ARMS, 1)
    assert os.path.isfile(tmp_path / 'tiny.png')
    with open(tmp_path / 'tiny_summary.json') as f:
        assert json.load(f) == json.loads(json.dumps(summary))
    assert (summary['held_out_seeds'], [r['arm'] for r in summary['runs']]) == (HELD_OUT, ARMS)
    for run in summary['runs']:
        stored = record(study, run['arm'])
        t_max = GAConfig.from_dict(stored['config']).scoring.t_max_s

        def times(genes):
            return np.array([r['time_s'] if r['outcome'] == Outcome.SUCCESS else t_max
                             for r in cache[json.dumps(list(genes))]])
        answer, grandparent = times(stored['answer_genes']), times(stored['config']['grandparent'])
        assert len(answer) == HELD_OUT
        assert run['answer']['expected_time_s'] == pytest.approx(answer.mean())
        assert run['answer']['minus_grandparent_s'] == pytest.approx((answer - grandparent).mean())
        assert run['ga_best']['expected_time_s'] == pytest.approx(times(stored['ga_best_genes'])
                                                                  .mean())
        assert run['ga_self_estimate_s'] == stored['ga_curve'][-1]['best_clan_time_s']
        assert [p['generation'] for p in run['curve']] == [1]


def test_a_second_report_reuses_the_held_out_cache(study, tmp_path):
    first, _ = answers_report.report(study, 'tiny', str(tmp_path), HELD_OUT, ARMS, 1)
    cache = os.path.join(study, f'tiny_held_out_{HELD_OUT}.json')
    measured = os.stat(cache).st_mtime_ns
    again, _ = answers_report.report(study, 'tiny', str(tmp_path), HELD_OUT, ARMS, 1)
    assert os.stat(cache).st_mtime_ns == measured and again == first


def test_the_generation_table_is_computed_from_the_stored_children(study, tmp_path):
    table = answers_report.generation_table(study, 'tiny', str(tmp_path), ARMS)
    assert [(t['generation'], t['arm']) for t in table] == \
        [(0, 'paper'), (0, 'paper_model_ranked'), (1, 'paper'), (1, 'paper_model_ranked')]
    assert os.path.isfile(tmp_path / 'tiny_generations.png')
    with open(tmp_path / 'tiny_generations.json') as f:
        assert json.load(f) == table
    with TrialStore(os.path.join(study, 'tiny_paper_s1.db')) as store:
        children = [a for a in store.attempts('tiny_paper_s1')
                    if a.attempt.trial.role == CHILD and a.attempt.trial.generation == 1]
    t_max = GAConfig.from_dict(record(study, 'paper')['config']).scoring.t_max_s
    mean = np.mean([a.result.time_s if a.result.succeeded else t_max for a in children])
    assert table[2]['children_time_s'] == pytest.approx(mean)
    assert table[2]['quality'] == record(study, 'paper')['quality_curve'][1]['quality']


def test_the_comparison_sets_every_arm_against_the_reference_arm(study, tmp_path):
    rows = answers_report.compare(study, 'tiny_task', str(tmp_path), HELD_OUT, ARMS, 1)
    assert [(r['budget'], r['arm']) for r in rows] == [(30, 'paper'), (30, 'paper_model_ranked')]
    assert os.path.isfile(tmp_path / 'tiny_task_compare.png')
    with open(tmp_path / 'tiny_task_compare.json') as f:
        assert json.load(f) == json.loads(json.dumps(rows))
    with open(tmp_path / 'tiny_summary.json') as f:   # the report of the budget's study
        runs = {r['arm']: r for r in json.load(f)['runs']}
    reference = runs[answers_report.REFERENCE_ARM]['answer']['expected_time_s']
    assert rows[1]['minus_reference_s'] == pytest.approx(0.0)
    assert rows[0]['minus_reference_s'] == pytest.approx(
        runs['paper']['answer']['expected_time_s'] - reference)


def summary_of(*runs):
    """Return a report summary of ``(arm, seed, answer genes, held-out answer time s)``."""
    return {'runs': [{'arm': arm, 'seed': seed, 'answer_genes': genes,
                      'answer': {'expected_time_s': time_s},
                      'grandparent': {'expected_time_s': 2.0}}
                     for arm, seed, genes, time_s in runs]}


def test_drift_sets_the_same_runs_of_two_reports_side_by_side_per_arm_and_over_all():
    before = summary_of(('paper', 1, [1.0], 1.0), ('paper', 2, [2.0], 1.2),
                        ('tpe', 1, [3.0], 1.5), ('tpe', 9, [4.0], 9.9))   # seed 9: before only
    after = summary_of(('paper', 1, [1.0], 1.0), ('paper', 2, [2.5], 1.6),
                       ('tpe', 1, [3.0], 1.3))
    rows = answers_report.drift(before, after, ['paper', 'tpe'])
    assert [(r['arm'], r['runs'], r['same_answer_genes']) for r in rows] == [
        ('paper', 2, 1), ('tpe', 1, 1), ('all', 3, 2)]
    assert rows[0]['before_s'] == pytest.approx(1.1) and rows[0]['after_s'] == pytest.approx(1.3)
    assert rows[2]['change_s'] == pytest.approx((0.0 + 0.4 - 0.2) / 3)
    assert rows[2]['mean_abs_change_s'] == pytest.approx(0.6 / 3)
    assert answers_report.drift(before, after, None) == rows   # default: the arms of after
    with pytest.raises(ValueError, match='no run of the arms robust is in both reports'):
        answers_report.drift(before, after, ['robust'])


@pytest.mark.parametrize('arguments, message', [
    (['report'], 'report needs --study'),
    (['run', '--arms', 'paper'], 'run needs --study'),
    (['compare'], 'compare needs --task'),
    (['drift', '--study', 'valve_body'], 'drift takes one --study and --before'),
    (['report', '--study', 'sun_gear', 'puzzle_full'], 'report takes one --study'),
    (['run', '--study', 'no_such_study'], "invalid choice: 'no_such_study'"),
    (['run', '--study', 'sun_gear', '--arms', 'no_such_arm'], "invalid choice: 'no_such_arm'"),
    (['rerun', '--study', 'sun_gear'], "invalid choice: 'rerun'"),
])
def test_the_command_line_refuses_what_it_cannot_run(arguments, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as stopped:
        answers.main(arguments + ['--work', str(tmp_path)], prog='study answers')
    assert stopped.value.code == 2
    error = capsys.readouterr().err
    assert error.startswith('usage: study answers') and message in error


def test_every_command_but_drift_needs_a_work_folder(capsys):
    with pytest.raises(SystemExit) as stopped:
        answers.main(['report', '--study', 'valve_body'], prog='study answers')
    assert stopped.value.code == 2 and 'report needs --work' in capsys.readouterr().err
