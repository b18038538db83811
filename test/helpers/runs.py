"""Small valve-body runs for graph tests: the driver's overrides and the GAConfig they give."""

from masl_ros.search.gene_space import GAConfig
from masl_ros.store import census
from masl_ros.tasks.presets import valve_body_ga_parameters

TASK = 'valve_body'


def small_run(**sizes) -> dict:
    """Return ga_driver overrides of a reduced valve-body run (study genes, small counts)."""
    return {'n_clans': 2, 'n_children': 5, 'n_repeats': 2, 'n_generations': 5, 'seed': 1,
            'verify_repeats': 0, **sizes}


def ga_config(overrides: dict) -> GAConfig:
    """Return the GAConfig the driver builds from ``overrides`` on its default genes."""
    study = valve_body_ga_parameters()
    counts = {k: overrides[k]
              for k in ('n_clans', 'n_children', 'n_repeats', 'n_generations', 'seed')}
    return GAConfig(lo=study['lo'], hi=study['hi'], mutable=study['mutable'],
                    sigma0=study['sigma0'], grandparent=study['grandparent'], **counts)


def cells_used(path, run_id: str) -> set:
    """Return the cells that answered ``run_id``'s committed attempts, read only."""
    return {cell for run, cell in census(path) if run == run_id}
