"""
The package's rooms hold what their names say, and depend on each other one way.

The core (the shared vocabulary, search/, runs/, store/, learning/, sim/, tasks/) never
imports the ROS nodes, the graph harness or the studies; the algorithms (search/) know
nothing of the run machinery (runs/, store/); nodes/ holds the executables' nodes and
their ROS face only; every folder names its public API in ``__all__``.
"""

import ast
import graphlib
import importlib
import pathlib
import re

from helpers.paths import REPO

PACKAGE = pathlib.Path(REPO) / 'masl_ros'
VOCABULARY = {'trial', 'genes', 'checks', 'seeds', '_exports'}
CORE = VOCABULARY | {'search', 'runs', 'store', 'learning', 'sim', 'tasks'}
MAX_MODULE_LINES = 400


def _imported_modules(path: pathlib.Path) -> set:
    """Return the ``masl_ros.*`` modules a source file imports (any import form)."""
    modules = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module == 'masl_ros':
            modules |= {f'masl_ros.{alias.name}' for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            modules.add(node.module)
        elif isinstance(node, ast.Import):
            modules |= {alias.name for alias in node.names}
    return {m for m in modules if m.startswith('masl_ros.')}


def folder_imports() -> dict:
    """Map each folder (or top-level module) to the others it imports from."""
    edges = {}
    for path in PACKAGE.rglob('*.py'):
        source = path.relative_to(PACKAGE).parts[0].removesuffix('.py')
        for target in {m.split('.')[1] for m in _imported_modules(path)}:
            if target != source:
                edges.setdefault(source, set()).add(target)
    return edges


def test_the_core_imports_neither_nodes_nor_the_harness_nor_studies():
    edges = folder_imports()
    assert {(s, t) for s in CORE for t in edges.get(s, ())
            if t in ('nodes', 'harness', 'studies')} == set()


def test_the_algorithms_know_nothing_of_the_run_machinery():
    edges = folder_imports()
    assert edges.get('search', set()) & {'runs', 'store'} == set()


def test_the_store_uses_only_the_shared_vocabulary():
    assert folder_imports().get('store', set()) <= VOCABULARY


def test_the_folders_form_no_loop():
    graphlib.TopologicalSorter(folder_imports()).prepare()   # raises CycleError on a loop


def test_nodes_holds_the_executables_nodes_and_their_ros_face_only():
    scripts = re.findall(r'= masl_ros\.nodes\.(\w+):main', (pathlib.Path(REPO) / 'setup.py')
                         .read_text())
    nodes = {path.stem: path for path in (PACKAGE / 'nodes').glob('*.py')
             if path.stem != '__init__'}
    used_by_a_node = {m.split('.')[2] for path in nodes.values()
                      for m in _imported_modules(path) if m.startswith('masl_ros.nodes.')}
    strangers = sorted(set(nodes) - set(scripts) - used_by_a_node)
    assert scripts and not strangers, (
        f'nodes/ modules that are neither an executable nor used by one: {strangers}')


def test_no_module_is_over_the_size_a_reader_takes_in_at_once():
    long = {str(path.relative_to(PACKAGE)): n for path in PACKAGE.rglob('*.py')
            if (n := len(path.read_text().splitlines())) > MAX_MODULE_LINES}
    assert not long, f'modules over {MAX_MODULE_LINES} lines: {long}'


def test_every_folder_names_its_public_api_and_every_name_resolves():
    for init in PACKAGE.rglob('__init__.py'):
        package = '.'.join(('masl_ros',) + init.parent.relative_to(PACKAGE).parts)
        if package in ('masl_ros.nodes', 'masl_ros.harness'):
            continue   # the ROS side: imported by module (they need a ROS environment)
        module = importlib.import_module(package)
        assert getattr(module, '__all__', None), f'{package} has no __all__'
        missing = [name for name in module.__all__ if getattr(module, name, None) is None]
        assert not missing, f'{package}.__all__ names what it does not have: {missing}'
        submodules = {path.stem for path in init.parent.glob('*.py')} | {
            path.name for path in init.parent.iterdir() if (path / '__init__.py').exists()}
        shadowed = sorted(set(module.__all__) & submodules)
        assert not shadowed, f'{package} exports names of its own modules: {shadowed}'
