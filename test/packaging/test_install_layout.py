"""The install space has the layout `colcon build` gives an ament_python package."""

import os
import subprocess
import sys

from ament_index_python.packages import get_package_prefix, get_package_share_directory
import pytest

from helpers.paths import REPO
from masl_ros.harness.graph import local_ros_environment, ProcessGraph

NODES = ('controller', 'ga_driver', 'model')
EXECUTABLES = NODES + ('study',)


def test_the_package_is_found_in_the_venv_prefix_through_the_ament_index():
    assert get_package_prefix('masl_ros') == sys.prefix
    marker = os.path.join(sys.prefix, 'share', 'ament_index', 'resource_index', 'packages')
    assert os.path.isfile(os.path.join(marker, 'masl_ros'))
    assert os.path.isfile(os.path.join(marker, 'masl_interfaces'))


def test_the_share_directory_holds_the_manifest_parameter_files_and_robot_model():
    share = get_package_share_directory('masl_ros')
    assert os.path.isfile(os.path.join(share, 'package.xml'))
    for folder in ('params', 'urdf'):
        shipped = sorted(os.listdir(os.path.join(REPO, folder)))
        assert sorted(os.listdir(os.path.join(share, folder))) == shipped


@pytest.mark.parametrize('executable', EXECUTABLES)
def test_each_executable_is_installed_where_ros2_run_looks(executable):
    path = ProcessGraph.executable(executable)
    assert path == os.path.join(sys.prefix, 'lib', 'masl_ros', executable)
    assert os.access(path, os.X_OK)


@pytest.mark.parametrize('executable', NODES)
def test_each_node_executable_runs_and_refuses_an_unknown_parameter(executable, ros_domain):
    done = subprocess.run(
        [ProcessGraph.executable(executable), '--ros-args', '-p', 'no_such_parameter:=1'],
        env=local_ros_environment(ros_domain), capture_output=True, text=True, timeout=60)
    assert done.returncode == 2, done.stderr
    assert 'no_such_parameter: unknown parameter' in done.stderr


def test_the_study_executable_lists_every_study_and_refuses_an_unknown_one():
    from masl_ros.studies.__main__ import STUDIES
    study = ProcessGraph.executable('study')
    listed = subprocess.run([study, '--help'], capture_output=True, text=True, timeout=60)
    assert listed.returncode == 0, listed.stderr
    assert listed.stdout.startswith('usage: study ')
    for name, (_, line) in STUDIES.items():
        assert f'{name:<10}{line}' in listed.stdout
    refused = subprocess.run([study, 'no_such_study'], capture_output=True, text=True,
                             timeout=60)
    assert refused.returncode == 2
    assert f"unknown study 'no_such_study'; allowed: {', '.join(STUDIES)}" in refused.stderr


def test_the_interfaces_import_from_a_fresh_process_started_in_the_prefix():
    code = ('from masl_interfaces.msg import GeneSequence, TrialResult; '
            'from masl_interfaces.srv import GetQuality, Predict, RunAttempt; '
            'print(TrialResult.INVALID_PARAMETERS)')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60, cwd='/')
    assert done.stdout.strip() == '4', done.stderr
