"""
The optimizers that can drive a run, all behind the clan GA's ask/tell interface.

``new_optimizer(config, run_id, strategy, planned)`` returns the one ``config.optimizer``
names: the clan GA (``masl_ros.search.ga``, or its racing variant), random search, Optuna's TPE
or CMA-ES (docs/search.md, "Other optimizers").
"""

from masl_ros.search.ga import ClanGA
from masl_ros.search.gene_space import CLAN_GA, CMAES, OPTIMIZERS, RACING, RANDOM_SEARCH, TPE
from masl_ros.search.optimizers.base import BatchOptimizer
from masl_ros.search.optimizers.cma_es import CMAESearch
from masl_ros.search.optimizers.random_search import RandomSearch
from masl_ros.search.optimizers.tpe import TPESearch
from masl_ros.search.racing import RacingGA

__all__ = ['assist_applies', 'BatchOptimizer', 'CMAESearch', 'new_optimizer', 'OPTIMIZERS',
           'RandomSearch', 'TPESearch']

_CLASSES = {RANDOM_SEARCH: RandomSearch, TPE: TPESearch, CMAES: CMAESearch}


def assist_applies(optimizer: str) -> bool:
    """Tell whether model assistance (model_ranked, quality_gated) works with ``optimizer``."""
    return optimizer == CLAN_GA or _CLASSES[optimizer].assisted


def new_optimizer(config, run_id: str, strategy=None, planned=None) -> ClanGA:
    """Return the optimizer of ``config``, fresh (resume: ``replay`` the stored attempts)."""
    if config.optimizer == CLAN_GA:
        ga_class = RacingGA if config.selection == RACING else ClanGA
    else:
        ga_class = _CLASSES[config.optimizer]
    return ga_class(config, run_id, strategy, planned=planned)
