"""
Optuna's TPESampler behind the clan GA's ask/tell interface, with no Optuna storage.

One in-memory study (direction maximize, the Eq. (3) mean score of a candidate's R
attempts) over the search dimensions, each a ``FloatDistribution(lo, hi)``; the sampler is
``TPESampler(seed=...)`` with Optuna 5.0's defaults (multivariate, constant liar,
10 startup trials), seeded from the run seed with key ``(5,)``. The grandparent is
enqueued, so it is the first trial. A generation asks ``n_clans x (K + 1)`` trials before
any is told (a batch, as from parallel workers; the constant liar keeps them apart), and
tells them in trial order once all results are in. The trial store is the one source of
truth: a resumed run builds a fresh study and replays the stored results generation by
generation in key order, which makes the identical asks (docs/search.md).

No model assistance: TPE is sequential and ranks its own candidates (its l(x)/g(x) over
``n_ei_candidates``); an outside model has no batch to rank.
"""

import optuna
from optuna.distributions import FloatDistribution

from masl_ros import seeds
from masl_ros.search.assist import RANDOM
from masl_ros.search.gene_space import TPE
from masl_ros.search.optimizers.batch import BestSoFar


def _param(gene: int) -> str:
    return f'gene_{gene}'


class TPESearch(BestSoFar):
    """TPE over the gene space; clan ``c`` is slot ``c`` of each batch, answer: best so far."""

    name = TPE

    def _prepare(self, config):
        super()._prepare(config)
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        sampler = optuna.samplers.TPESampler(seed=seeds.seed32(config.seed, seeds.TPE))
        self.study = optuna.create_study(direction='maximize', sampler=sampler)
        self._distributions = {_param(i): FloatDistribution(float(config.lo[i]),
                                                            float(config.hi[i]))
                               for i in self.dims}
        self.study.enqueue_trial({_param(i): float(config.grandparent[i]) for i in self.dims})
        self._asked = []

    def _propose(self, use_model):
        c = self.config
        n = c.n_clans * (c.n_children + 1)
        self._asked = [self.study.ask(self._distributions) for _ in range(n)]
        genes = [self.genes_of([t.params[_param(i)] for i in self.dims]) for t in self._asked]
        return genes, (RANDOM,) * n, ('',) * n

    def _learn_values(self, means):
        values = [value for clan in means for value in clan]
        for trial, value in zip(self._asked, values):
            self.study.tell(trial, value)
