"""
The search for better genes: the algorithms, apart from the run machinery (``masl_ros.runs``).

``scoring`` is Eq. (3); ``gene_space`` the gene bounds, Eq. (1) and the validated
configuration; ``optimizers/`` the clan GA (Eqs. 1-2) and the others behind one ask/tell
interface; ``assist`` how the model chooses children; ``verification`` the test an answer
must pass against the grandparent; ``plots`` learning curves.
"""

from masl_ros._exports import lazy_exports

__all__, __getattr__ = lazy_exports(__name__, {
    'masl_ros.search.assist': ('ModelRanked', 'QualityGated', 'Unassisted'),
    'masl_ros.search.gene_space': ('ConfigError', 'GAConfig', 'GeneSpace'),
    'masl_ros.search.optimizers': ('new_optimizer', 'Optimizer'),
    'masl_ros.search.scoring': ('Scoring',),
    'masl_ros.search.verification': ('Verdict', 'Verification', 'VerifySettings'),
})
