"""Public names of a folder, imported only when first used (PEP 562), so imports stay light."""

import importlib


def lazy_exports(package: str, exports: dict):
    """
    Return ``(__all__, __getattr__)`` for ``package`` from ``{module: (names, ...)}``.

    A name is imported from its module when first asked for: ``import masl_ros.search.scoring``
    does not load every optimizer (Optuna), nor ``masl_ros.sim`` pybullet before it is used.
    """
    where = {name: module for module, names in exports.items() for name in names}

    def __getattr__(name):
        if name not in where:
            raise AttributeError(f'module {package!r} has no attribute {name!r}')
        return getattr(importlib.import_module(where[name]), name)

    return sorted(where), __getattr__
