"""
The direct study: a study parameter file run on the core, resumable from its trial store.

The file is ``params/valve_body_reduced.yaml`` cut to 1 clan x 2 members x 2 repeats x 2
generations (8 attempts), as the ``ga_driver`` node would read it.
"""

import pytest
import yaml

from masl_ros.store import TrialStore
from masl_ros.studies import direct
from masl_ros.studies.files import params_path

pytestmark = pytest.mark.physics

TINY = {'n_clans': 1, 'n_children': 1, 'n_repeats': 2, 'n_generations': 2}


def tiny_study(folder, **driver) -> str:
    """Write the reduced valve-body file with the tiny budget (and ``driver`` values)."""
    with open(params_path('valve_body_reduced.yaml')) as f:
        sections = yaml.safe_load(f)
    sections['ga_driver']['ros__parameters'].update(TINY, **driver)
    path = str(folder / 'tiny.yaml')
    with open(path, 'w') as f:
        yaml.safe_dump(sections, f)
    return path


def test_the_study_parameters_are_the_drivers_with_the_shared_keys_first(tmp_path):
    params = direct.study_parameters(tiny_study(tmp_path))
    assert (params['run_id'], params['task'], params['n_children']) == \
        ('valve_body_reduced', 'valve_body', 1)
    config = direct.ga_config(params, 9)
    assert (config.seed, config.n_clans, config.n_generations) == (9, 1, 2)
    assert config.lo.tolist() == params['gene_lo'] and config.hi.tolist() == params['gene_hi']


def test_a_run_is_stored_under_its_seed_and_a_rerun_only_replays_it(tmp_path, capsys):
    study, store = tiny_study(tmp_path), str(tmp_path / 'trials.db')
    assert direct.main([study, '--seed', '3', '--store', store]) == 0
    first = capsys.readouterr().out.splitlines()
    assert [line.split(':')[0] for line in first] == [
        'valve_body_reduced_s3 generation 0', 'valve_body_reduced_s3 generation 1',
        'valve_body_reduced_s3']
    assert first[-1].startswith('valve_body_reduced_s3: 8 attempts evaluated, 0 replayed')
    with TrialStore(store) as trials:
        stored = [(a.key, a.result) for a in trials.attempts('valve_body_reduced_s3')]
    direct.main([study, '--seed', '3', '--store', store])
    assert capsys.readouterr().out.splitlines()[-1].startswith(
        'valve_body_reduced_s3: 0 attempts evaluated, 8 replayed')
    with TrialStore(store) as trials:
        assert [(a.key, a.result) for a in trials.attempts('valve_body_reduced_s3')] == stored


def test_an_assisted_study_file_is_refused(tmp_path):
    with pytest.raises(ValueError, match="assist is 'model_ranked'; the direct study runs "
                                         'unassisted studies only'):
        direct.main([tiny_study(tmp_path, assist='model_ranked'), '--seed', '1', '--store',
                     str(tmp_path / 'trials.db')])


def test_the_seed_and_store_are_required(tmp_path, capsys):
    with pytest.raises(SystemExit) as stopped:
        direct.main([tiny_study(tmp_path), '--seed', '1'], prog='study direct')
    assert stopped.value.code == 2
    assert 'the following arguments are required: --store' in capsys.readouterr().err
