"""
The model learned from every attempt: training samples, the network, its quality (Eqs. 4-11).

``dataset`` groups attempts into per-sequence samples; ``network`` is the MLP
(``PerformanceModel``); ``quality`` computes Eqs. 4-11; ``learner`` is the model node's
memory and refit policy.
"""

from masl_ros._exports import lazy_exports

__all__, __getattr__ = lazy_exports(__name__, {
    'masl_ros.learning.learner': ('Learner', 'NotTrained'),
    'masl_ros.learning.network': ('PerformanceModel',),
    'masl_ros.learning.quality': ('assess_quality', 'ModelQuality'),
})
