"""Parameter files: every shipped file loads; a broken one stops the node naming what is wrong."""

import glob
import math
import os

import pytest
import yaml

from helpers.paths import REPO
from masl_ros.harness.graph import InProcessGraph, local_ros_environment, ProcessGraph
from masl_ros.nodes.controller import Controller
from masl_ros.nodes.ga_driver import GaDriver
from masl_ros.nodes.model import Model
from masl_ros.nodes.parameters import ParameterError
from masl_ros.tasks.presets import valve_body_ga_parameters

pytestmark = pytest.mark.graph
PARAMS = os.path.join(REPO, 'params')
STUDIES = sorted(p for p in glob.glob(os.path.join(PARAMS, '*.yaml'))
                 if not p.endswith('controller.yaml'))


def build(node_class, ros_domain, tmp_path, params_file=None, **overrides):
    """Build one node in a private context from a parameter file and overrides."""
    args = ['--ros-args', '--params-file', params_file] if params_file else None
    graph = InProcessGraph(ros_domain, args=args)
    try:
        if node_class is not Controller:
            overrides.setdefault('store_path', str(tmp_path / 'trials.db'))
        return graph.add(node_class, parameters=overrides)
    finally:
        graph.close()


@pytest.mark.parametrize('study', STUDIES, ids=os.path.basename)
@pytest.mark.parametrize('node_class', [GaDriver, Model])
def test_every_study_file_is_accepted_by_the_driver_and_the_model(
        node_class, study, ros_domain, tmp_path):
    node = build(node_class, ros_domain, tmp_path, study)
    with open(study) as stream:
        assert node.config['task'] == yaml.safe_load(stream)['/**']['ros__parameters']['task']


def test_the_controller_file_is_accepted(ros_domain, tmp_path):
    node = build(Controller, ros_domain, tmp_path, os.path.join(PARAMS, 'controller.yaml'))
    assert node._cell.task.options.offset_range_m == 0.003


def broken_file(tmp_path, node_name, text):
    path = tmp_path / 'broken.yaml'
    path.write_text(f'{node_name}:\n  ros__parameters:\n' + ''.join(
        f'    {line}\n' for line in text.splitlines()))
    return str(path)


@pytest.mark.parametrize('node_class, node_name, text, named', [
    (Controller, 'controller', 'offset_rang_m: 0.002', 'offset_rang_m: unknown parameter'),
    (Controller, 'controller', 'wrench_rate_hz: 5000.0', 'wrench_rate_hz'),
    (Controller, 'controller', 'task_options: "{clearence_m: 0.001}"',
     "task 'valve_body' has no option(s) clearence_m; its options: plug_diameter_m"),
    (Controller, 'controller', 'task_options: "[0.001]"', 'is not a mapping'),
    (Controller, 'controller', 'task_options: "{offset_range_m: .nan}"',
     'task_options: offset_range_m = nan is not allowed: a finite number'),
    (Controller, 'controller', 'task_options: "{body_position: [0.5, 0.0]}"',
     'task_options: body_position = [0.5, 0.0] is not allowed: a list of 3 finite numbers'),
    (Controller, 'controller', 'task_options: "{clearance_m: wide}"',
     "task_options: clearance_m = 'wide' is not allowed: a finite number"),
    (Controller, 'controller', 'wrench_rate_hz: fast', 'wrench_rate_hz: wrong type'),
    (Controller, 'controller', 'task: sun_gear\ntask_options: "{backlash_m: 0.004}"',
     'backlash_m=0.004 leaves no teeth'),
    (Controller, 'controller', 'task: gearbox',
     "'gearbox' is not one of pentagon_puzzle, sun_gear, valve_body"),
    (Model, 'model', 'solver: newton', "'newton' is not one of lbfgs"),
    (Model, 'model', 'beta: 1.5', 'beta'),
    (GaDriver, 'ga_driver', 'n_clans: 0', 'n_clans'),
    (GaDriver, 'ga_driver', 'assist: always', "'always' is not one of none"),
    (GaDriver, 'ga_driver', 'task: no_such_task',
     "'no_such_task' is not one of pentagon_puzzle, sun_gear, valve_body"),
    (Model, 'model', 'task: no_such_task',
     "'no_such_task' is not one of '' (empty), pentagon_puzzle, sun_gear, valve_body"),
    (Model, 'model', 'hidden_layer_sizes: []',
     'hidden_layer_sizes: no value (an empty list has no type in ROS parameters); '
     'allowed: list like [20]'),
    (Model, 'model', 'hidden_layer_sizes: [20, 0]',
     'hidden_layer_sizes: element 0 is outside [1, 1000]'),
    (Model, 'model', 'max_epochs: 0', 'max_epochs'),
    (Model, 'model', 'grid_step: 0.0', 'grid_step'),
])
def test_a_broken_parameter_file_names_the_parameter_and_what_is_allowed(
        node_class, node_name, text, named, ros_domain, tmp_path):
    with pytest.raises(ParameterError) as error:
        build(node_class, ros_domain, tmp_path, broken_file(tmp_path, node_name, text))
    assert named in str(error.value)


def test_integers_in_a_file_are_taken_for_double_parameters(ros_domain, tmp_path):
    lo = [math.floor(v) for v in valve_body_ga_parameters()['lo']]   # doubles, as integers
    path = broken_file(tmp_path, 'model', f'beta: 1\ngene_lo: {lo}')
    node = build(Model, ros_domain, tmp_path, path)
    assert node.config['beta'] == 1.0 and isinstance(node.config['beta'], float)
    assert node.config['gene_lo'] == [float(v) for v in lo]


def test_inconsistent_ga_vectors_are_all_named_at_once(ros_domain, tmp_path):
    study = valve_body_ga_parameters()
    hi = study['hi'].copy()
    hi[9] = -1.0                                   # lo > hi on an unused element
    sigma0 = study['sigma0'].copy()
    sigma0[1] = 100.0                              # force sigma wider than its range
    grandparent = study['grandparent'].copy()
    grandparent[6] = 0.5                           # radius far outside its bounds
    with pytest.raises(ParameterError) as error:
        build(GaDriver, ros_domain, tmp_path, gene_hi=hi.tolist(), sigma0=sigma0.tolist(),
              grandparent=grandparent.tolist())
    message = str(error.value)
    assert '3 problem(s)' in message, message


@pytest.mark.parametrize('bounds, named', [
    ({'gene_hi': [-1.0] + valve_body_ga_parameters()['hi'].tolist()[1:]},
     'bound of element 0: lo 1.0 > hi -1.0'),
    ({'gene_lo': [0.0, 0.0]}, 'hi has 20 elements, expected 2'),
    ({'mutable': [True] * 3}, 'mutable has 3 elements, expected 20'),
])
def test_the_model_refuses_an_inconsistent_gene_space_at_start(
        bounds, named, ros_domain, tmp_path):
    with pytest.raises(ParameterError) as error:
        build(Model, ros_domain, tmp_path, **bounds)
    message = str(error.value)
    assert 'gene_lo, gene_hi, mutable' in message and named in message, message


def test_a_mutable_mask_of_the_wrong_length_is_named(ros_domain, tmp_path):
    with pytest.raises(ParameterError) as error:
        build(GaDriver, ros_domain, tmp_path, mutable=[True] * 3)
    assert 'mutable has 3 elements, expected 20' in str(error.value)


def test_the_installed_executable_exits_2_and_says_why(ros_domain, tmp_path):
    path = broken_file(tmp_path, 'controller', 'task_options: "{clearance_m: -1.0}"')
    graph = ProcessGraph(ros_domain, log_dir=str(tmp_path))
    process = graph.start('bad_cell', 'controller', params_file=path)
    assert process.wait(timeout=60) == 2
    nan = graph.start('nan_cell', 'controller', params_file=broken_file(
        tmp_path, 'controller', 'task_options: "{body_position: [0.5, 0.0]}"'))
    assert nan.wait(timeout=60) == 2
    graph.close()
    assert 'clearance_m' in open(graph.log_path('bad_cell')).read()
    log = open(graph.log_path('nan_cell')).read()
    assert 'body_position = [0.5, 0.0] is not allowed' in log and 'Traceback' not in log
    assert local_ros_environment(ros_domain)['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'


def test_the_valve_body_study_files_hold_the_study_presets_gene_space():
    study = valve_body_ga_parameters()
    for path in STUDIES:
        with open(path) as stream:
            sections = yaml.safe_load(stream)
        if sections['/**']['ros__parameters']['task'] != 'valve_body':
            continue
        shared = sections['/**']['ros__parameters']
        assert shared['gene_lo'] == study['lo'].tolist(), path
        assert shared['gene_hi'] == study['hi'].tolist(), path
        assert shared['mutable'] == study['mutable'].tolist(), path
        assert sections['ga_driver']['ros__parameters']['sigma0'] == study['sigma0'].tolist()


def test_the_driver_refuses_an_empty_store_path_naming_it_and_what_is_allowed(
        ros_domain, tmp_path):
    with pytest.raises(ParameterError) as error:
        build(GaDriver, ros_domain, tmp_path, store_path='')
    message = str(error.value)
    assert 'store_path' in message and 'empty' in message, message
    assert 'allowed: a path' in message, message


def store_problem(tmp_path, problem):
    """Return a store path with ``problem`` and the words that must name it."""
    if problem == 'missing folder':
        return str(tmp_path / 'nowhere' / 'trials.db'), 'does not exist'
    if problem == 'a folder':
        return str(tmp_path), 'is a folder'
    if problem == 'garbage file':
        (tmp_path / 'notes.db').write_text('shopping list: pegs, holes\n')
        return str(tmp_path / 'notes.db'), 'not an SQLite database'
    if problem == 'foreign file':
        import sqlite3
        db = sqlite3.connect(tmp_path / 'theirs.db')
        db.execute('CREATE TABLE runs (id INTEGER PRIMARY KEY, started TEXT)')
        db.close()
        return str(tmp_path / 'theirs.db'), 'not a masl trial store'
    raise AssertionError(problem)


STORE_PROBLEMS = ['missing folder', 'a folder', 'garbage file', 'foreign file']


@pytest.mark.parametrize('problem', STORE_PROBLEMS)
@pytest.mark.parametrize('node_class', [GaDriver, Model])
def test_a_store_problem_at_start_names_store_path_the_path_and_the_problem(
        node_class, problem, ros_domain, tmp_path):
    path, found = store_problem(tmp_path, problem)
    with pytest.raises(ParameterError) as error:
        build(node_class, ros_domain, tmp_path, store_path=path)
    message = str(error.value)
    assert 'store_path' in message and path in message and found in message, message


def test_a_read_only_store_folder_is_refused_at_start(ros_domain, tmp_path):
    if os.geteuid() == 0:
        pytest.skip('root writes into read-only folders')
    folder = tmp_path / 'locked'
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.raises(ParameterError, match='store_path.*not writable'):
            build(GaDriver, ros_domain, tmp_path, store_path=str(folder / 'trials.db'))
    finally:
        folder.chmod(0o755)


@pytest.mark.parametrize('executable, problem', [('ga_driver', 'garbage file'),
                                                 ('model', 'foreign file')])
def test_the_installed_nodes_exit_2_on_a_store_problem_without_a_traceback(
        executable, problem, ros_domain, tmp_path):
    path, found = store_problem(tmp_path, problem)
    before = open(path, 'rb').read()
    graph = ProcessGraph(ros_domain, log_dir=str(tmp_path))
    process = graph.start(executable, executable, parameters={'store_path': path})
    assert process.wait(timeout=60) == 2
    graph.close()
    log = open(graph.log_path(executable)).read()
    assert 'store_path' in log and path in log and found in log, log
    assert 'Traceback' not in log, log
    assert open(path, 'rb').read() == before
