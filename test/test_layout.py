"""The package's folders depend on each other one way: the core never imports nodes or studies."""

import ast
import graphlib
import pathlib

PACKAGE = pathlib.Path(__file__).resolve().parent.parent / 'masl_ros'
CORE = {'trial', 'genes', 'checks', 'search', 'learning', 'sim', 'tasks'}


def folder_imports() -> dict:
    """Map each folder (or top-level module) to the others it imports from."""
    edges = {}
    for path in PACKAGE.rglob('*.py'):
        parts = path.relative_to(PACKAGE).parts
        source = parts[0].removesuffix('.py')
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module == 'masl_ros':
                modules = [f'masl_ros.{alias.name}' for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                modules = [node.module or '']
            elif isinstance(node, ast.Import):
                modules = [alias.name for alias in node.names]
            else:
                continue
            for target in {m.split('.')[1] for m in modules if m.startswith('masl_ros.')}:
                if target != source:
                    edges.setdefault(source, set()).add(target)
    return edges


def test_the_core_imports_neither_nodes_nor_studies():
    edges = folder_imports()
    assert {(s, t) for s in CORE for t in edges.get(s, ()) if t in ('nodes', 'studies')} == set()


def test_the_folders_form_no_loop():
    edges = folder_imports()
    graphlib.TopologicalSorter(edges).prepare()   # raises graphlib.CycleError on a loop
