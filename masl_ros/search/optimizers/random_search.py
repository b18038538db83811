"""
Uniform random search over the gene space: the baseline any optimizer must beat.

Each generation draws ``n_clans x (K + 1)`` candidates uniformly in ``[lo, hi]`` on the
search dimensions, from one generator per generation (seed key ``(4, generation)``); the
first candidate of the run (generation 0, clan 0, member 0) is the grandparent. No model
assistance: ranking random draws by the model would make it a model-based search, not the
baseline.
"""

import numpy as np

from masl_ros import seeds
from masl_ros.search.assist import RANDOM
from masl_ros.search.gene_space import RANDOM_SEARCH
from masl_ros.search.optimizers.batch import BestSoFar


class RandomSearch(BestSoFar):
    """Random search behind the clan GA's ask/tell interface; clan answers: best so far."""

    name = RANDOM_SEARCH

    def _propose(self, use_model):
        c = self.config
        n = c.n_clans * (c.n_children + 1)
        rng = seeds.generator(c.seed, seeds.RANDOM_SEARCH, self.generation)
        values = rng.uniform(c.lo[self.dims], c.hi[self.dims], size=(n, len(self.dims)))
        genes = np.array([self.genes_of(v) for v in values])
        if self.generation == 0:
            genes[0] = c.grandparent
        return genes, (RANDOM,) * n, ('',) * n
