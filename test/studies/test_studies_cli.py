"""The studies' one command line: ``python -m masl_ros.studies <study> [arguments...]``."""

import subprocess
import sys

import pytest

from helpers.paths import REPO
from masl_ros.studies.__main__ import main, STUDIES


def test_help_lists_every_study_with_one_line_each(capsys):
    with pytest.raises(SystemExit) as stopped:
        main(['--help'])
    assert stopped.value.code == 0
    listed = capsys.readouterr().out
    assert list(STUDIES) == ['answers', 'assist', 'direct', 'pairs', 'validate']
    for name, (_, line) in STUDIES.items():
        assert f'\n  {name:<10}{line}\n' in listed


@pytest.mark.parametrize('arguments, message', [
    (['no_such_study'], "unknown study 'no_such_study'; allowed: answers, assist, direct, "
                        'pairs, validate'),
    ([], 'the following arguments are required: study'),
    (['--seeds', '1', 'answers'], '--seeds comes before the study: name the study first'),
])
def test_a_study_that_does_not_exist_is_refused_naming_the_allowed(arguments, message, capsys):
    with pytest.raises(SystemExit) as stopped:
        main(arguments)
    assert stopped.value.code == 2
    assert message in capsys.readouterr().err


def test_the_arguments_after_the_name_are_the_studys_own(capsys):
    with pytest.raises(SystemExit) as stopped:
        main(['validate', 'store.db'])
    assert stopped.value.code == 2
    error = capsys.readouterr().err
    assert ' validate [-h] [--seeds SEEDS]' in error
    assert 'the following arguments are required: run_id' in error


def test_python_dash_m_names_itself_and_a_pure_study_never_loads_ros():
    code = ('import sys, runpy; sys.argv = ["__main__.py", "pairs", "--help"]\n'
            'try:\n    runpy.run_module("masl_ros.studies", run_name="__main__")\n'
            'except SystemExit as stopped:\n    assert stopped.code == 0\n'
            'print("rclpy" in sys.modules)')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          cwd=REPO, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith('usage: python -m masl_ros.studies pairs [-h]')
    assert done.stdout.splitlines()[-1] == 'False'
