"""
The optimizers that can drive a run, all behind one ask/tell interface (``base.Optimizer``).

``new_optimizer(config, run_id, strategy, planned)`` returns the one ``config.optimizer``
names: the clan GA (``clan_ga``, or its racing variant ``racing``), random search, Optuna's
TPE or CMA-ES (``batch`` and a module each; docs/search.md, "Other optimizers").
"""

from masl_ros.search.gene_space import CLAN_GA, CMAES, OPTIMIZERS, RACING, RANDOM_SEARCH, TPE
from masl_ros.search.optimizers.base import (ClanSummary, GenerationSummary, MemberAttempts,
                                             Optimizer)
from masl_ros.search.optimizers.batch import BatchOptimizer, BestSoFar
from masl_ros.search.optimizers.clan_ga import ClanGA, natural_score_sd
from masl_ros.search.optimizers.cma_es import CMAESearch
from masl_ros.search.optimizers.racing import RacingGA
from masl_ros.search.optimizers.random_search import RandomSearch
from masl_ros.search.optimizers.tpe import TPESearch

__all__ = ['assist_applies', 'BatchOptimizer', 'BestSoFar', 'ClanGA', 'ClanSummary',
           'CMAESearch', 'GenerationSummary', 'MemberAttempts', 'natural_score_sd',
           'new_optimizer', 'Optimizer', 'OPTIMIZERS', 'RacingGA', 'RandomSearch', 'TPESearch']

_CLASSES = {RANDOM_SEARCH: RandomSearch, TPE: TPESearch, CMAES: CMAESearch}


def assist_applies(optimizer: str) -> bool:
    """Tell whether model assistance (model_ranked, quality_gated) works with ``optimizer``."""
    return optimizer == CLAN_GA or _CLASSES[optimizer].assisted


def new_optimizer(config, run_id: str, strategy=None, planned=None) -> Optimizer:
    """Return the optimizer of ``config``, fresh (resume: ``replay`` the stored attempts)."""
    if config.optimizer == CLAN_GA:
        optimizer_class = RacingGA if config.selection == RACING else ClanGA
    else:
        optimizer_class = _CLASSES[config.optimizer]
    return optimizer_class(config, run_id, strategy, planned=planned)
