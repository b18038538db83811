"""The studies of the paper and beyond, one module each, run by ``python -m masl_ros.studies``."""
