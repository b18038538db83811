"""masl_ros: model-assisted stochastic learning for robotic assembly (Marvel & Newman, 2011)."""

from masl_ros._exports import lazy_exports

__all__, __getattr__ = lazy_exports(__name__, {
    'masl_ros.runs.runner': ('Driver', 'run'),
    'masl_ros.search.gene_space': ('GAConfig',),
    'masl_ros.search.verification': ('VerifySettings',),
    'masl_ros.sim.cell': ('Cell',),
    'masl_ros.store': ('TrialStore',),
    'masl_ros.trial': ('AttemptResult', 'Outcome'),
})
