"""
The studies of the paper and beyond, one module each, run by ``python -m masl_ros.studies``.

``held_out`` measures gene sequences on the bank of start offsets no search ever draws;
``files`` finds study parameter files; the rest are the studies and their reports.
"""

from masl_ros._exports import lazy_exports

__all__, __getattr__ = lazy_exports(__name__, {
    'masl_ros.studies.__main__': ('STUDIES',),
    'masl_ros.studies.held_out': ('held_out_seeds', 'paired_difference', 'summarize'),
})
