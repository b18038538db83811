"""The README's workspace build: a fresh colcon workspace with this repository under src/."""

import os
import shutil
import subprocess
import sys

import pytest

from helpers.paths import REPO
from masl_ros.harness.graph import local_ros_environment

VENV_BIN = os.path.join(sys.prefix, 'bin')
COLCON = shutil.which('colcon', path=VENV_BIN)
NOT_COPIED = ('.git', '.venv', 'build', 'install', 'log', 'runs', '__pycache__',
              '.pytest_cache', '*.db', '*.egg-info')


def test_a_node_without_masl_interfaces_says_how_to_build_it():
    code = ("import sys; sys.modules['masl_interfaces'] = None; "
            'import masl_ros.nodes.controller')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60, cwd=REPO)
    assert done.returncode == 1
    assert 'colcon build --paths src/masl_ros/masl_interfaces src/masl_ros' in done.stderr
    assert 'make install' in done.stderr


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Build a fresh workspace with the README's command, as a user of the wheels would."""
    if COLCON is None:
        pytest.skip(f'colcon is not installed in this virtualenv ({VENV_BIN}): '
                    'the workspace build cannot be tried here')
    ws = tmp_path_factory.mktemp('ws')
    shutil.copytree(REPO, ws / 'src' / 'masl_ros', ignore=shutil.ignore_patterns(*NOT_COPIED))
    env = dict(os.environ, PATH=VENV_BIN + os.pathsep + os.environ['PATH'])
    done = subprocess.run(
        ['colcon', 'build', '--paths', 'src/masl_ros/masl_interfaces', 'src/masl_ros'],
        cwd=ws, env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout + done.stderr
    return ws, env


def in_sourced_shell(workspace, command: str, ros_domain: int):
    ws, env = workspace
    return subprocess.run(['bash', '-c', f'source install/setup.bash && {command}'], cwd=ws,
                          env=local_ros_environment(ros_domain, env), capture_output=True,
                          text=True, timeout=120)


def test_the_readme_command_builds_both_packages_and_makes_setup_bash(workspace):
    ws, _ = workspace
    assert (ws / 'install' / 'setup.bash').is_file()
    for package in ('masl_interfaces', 'masl_ros'):
        assert (ws / 'install' / package / 'share' / package / 'package.xml').is_file()


def test_the_workspace_interfaces_load_their_typesupport_in_a_node(workspace, ros_domain):
    code = ('import rclpy, masl_interfaces; from masl_interfaces.msg import TrialResult; '
            "rclpy.init(); node = rclpy.create_node('probe'); "
            "node.create_publisher(TrialResult, 'probe_results', 1); "
            'print(masl_interfaces.__file__); rclpy.shutdown()')
    done = in_sourced_shell(workspace, f'python -c "{code}"', ros_domain)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(str(workspace[0] / 'install' / 'masl_interfaces'))


def test_a_node_runs_from_the_workspace_install(workspace, ros_domain):
    controller = 'install/masl_ros/lib/masl_ros/controller'
    done = in_sourced_shell(workspace, f'{controller} --ros-args -p no_such_parameter:=1',
                            ros_domain)
    assert done.returncode == 2, done.stderr
    assert 'no_such_parameter: unknown parameter' in done.stderr
