"""
The pairs study: every piece saved as it is done, reused on a rerun, summarised from the files.

A tiny study (3 samples x 2 repeats per pair, two GA runs of 1 clan x 2 members x 2 repeats
x 1 generation per pair, 2 check offsets) runs once through the command line.
"""

import csv
import json
import os

import numpy as np
import pytest

from masl_ros.studies import pairs, pairs_model

pytestmark = pytest.mark.physics

TINY = ['--samples', '3', '--repeats', '2', '--runs', '2', '--generations', '1', '--clans', '1',
        '--children', '1', '--check-seeds', '2']


def files(out):
    return {name: os.stat(os.path.join(out, name)).st_mtime_ns for name in os.listdir(out)}


@pytest.fixture(scope='module')
def study(tmp_path_factory):
    """Run the tiny study; yield its ``--out`` folder and its PNG path."""
    folder = tmp_path_factory.mktemp('pairs')
    out, png = str(folder / 'out'), str(folder / 'pairs.png')
    assert pairs.main(TINY + ['--out', out, '--png', png]) == 0
    return out, png


def load(out, name):
    with open(os.path.join(out, name)) as f:
        return json.load(f)


def test_every_piece_of_the_study_is_written(study):
    out, png = study
    expected = {'settings.json', 'check.json', 'summary.json', 'table.csv'}
    for pair in pairs_model.PAIRS:
        expected |= {f'samples_{pair}.csv', f'ga_{pair}_run0.json', f'ga_{pair}_run1.json',
                     f'curves_{pair}.png'}
    assert set(os.listdir(out)) == expected
    assert os.path.isfile(png)


def test_the_samples_are_the_pairs_genes_each_run_repeats_times(study):
    out, _ = study
    for pair in pairs_model.PAIRS:
        rows = pairs_model.read_csv(os.path.join(out, f'samples_{pair}.csv'))
        assert [(r['sample'], r['repeat']) for r in rows] == \
            [(s, k) for s in range(3) for k in range(2)]
        genes = pairs_model.draw_samples(pair, 3, 13)   # the default root seed
        np.testing.assert_array_equal(pairs_model.rows_to_genes(pair, rows[::2]), genes)


def test_the_summary_and_table_are_computed_from_the_stored_pieces(study):
    out, _ = study
    summary, check = load(out, 'summary.json'), load(out, 'check.json')
    assert summary['settings'] == load(out, 'settings.json')
    with open(os.path.join(out, 'table.csv'), newline='') as f:
        table = {row['pair']: row for row in csv.DictReader(f)}
    assert set(table) == set(pairs_model.PAIRS) == set(summary['pairs'])
    for pair, p in summary['pairs'].items():
        rows = pairs_model.read_csv(os.path.join(out, f'samples_{pair}.csv'))
        runs = [load(out, f'ga_{pair}_run{k}.json') for k in range(2)]
        assert p['samples']['attempts'] == len(rows) == 6
        assert p['samples']['success_rate'] == np.mean([r['outcome'] == 'SUCCESS'
                                                        for r in rows])
        assert p['grandparent_time_s']['values'] == [r['grandparent_time_s'] for r in runs]
        assert p['final_best_clan_time_s']['values'] == [r['best_clan_time_s'][-1]
                                                         for r in runs]
        assert p['winners_check_time_s']['values'] == [w['time_s']
                                                       for w in check['winners'][pair]]
        assert float(table[pair]['Q']) == pytest.approx(p['quality_score_units']['quality'])
        assert float(table[pair]['check_grandparent_time_s']) == \
            pytest.approx(check['grandparent']['time_s'])
    assert sorted(summary['ranking_by_q']) == sorted(pairs_model.PAIRS)


@pytest.mark.parametrize('report_only', [False, True])
def test_a_rerun_reuses_every_stored_piece(study, report_only):
    out, png = study
    simulated = {name: t for name, t in files(out).items()
                 if name.startswith(('samples_', 'ga_', 'check'))}
    summary = load(out, 'summary.json')
    pairs.main(TINY + ['--out', out, '--png', png] + (['--report'] if report_only else []))
    assert {name: files(out)[name] for name in simulated} == simulated
    assert load(out, 'summary.json') == summary


def test_a_rerun_with_other_settings_is_refused_naming_them(study):
    out, png = study
    with pytest.raises(SystemExit, match=r'holds results of other settings \(differ in '
                                         r"\['samples'\]\)"):
        pairs.main(TINY + ['--samples', '4', '--out', out, '--png', png])


@pytest.mark.parametrize('arguments, message', [
    (['--runs', '0'], '--runs must be >= 1, got 0'),
    (['--repeats', '1'], '--repeats must be >= 2: the natural variance needs repeated'),
    (['--samples', 'many'], "argument --samples: invalid int value: 'many'"),
])
def test_the_command_line_refuses_bad_sizes(arguments, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as stopped:
        pairs.main(TINY + arguments + ['--out', str(tmp_path)], prog='study pairs')
    assert stopped.value.code == 2
    error = capsys.readouterr().err
    assert error.startswith('usage: study pairs') and message in error
