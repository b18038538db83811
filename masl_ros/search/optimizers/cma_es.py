"""
CMA-ES behind the clan GA's ask/tell interface: one ``cmaes.CMA`` per clan.

We use the ``cmaes`` library's ``CMA`` directly rather than Optuna's CmaEsSampler: it is
ask/tell by itself, takes the grandparent as its mean ``x0`` and bounds as given, and
has no study, storage or independent-sampler first trial in between (CmaEsSampler's first
trial comes from its independent sampler unless ``x0`` is given). Each clan is an
independent CMA-ES started at the grandparent, in coordinates scaled by ``sigma0`` (so its
initial step size 1 is ``sigma0`` per gene), population ``K = n_children``, bounds
``[lo, hi]`` (the library resamples, then clips), seeded from the run seed with key
``(6, clan)``. A clan-generation evaluates its current distribution mean (member 0; the
grandparent in generation 0) and ``K`` samples (members 1..K), each R times: the clan
GA's (K + 1) R attempts. The mean is not told to CMA; the samples are told their mean
Eq. (3) scores when the generation is complete, and the clan's answer (its ClanSummary's
``best_genes``) is the updated distribution mean. Its ``best_mean_*`` numbers are those of
the mean evaluated in this generation (the updated one is not evaluated until the next
generation or verification): CMA-ES's own answer is its mean, not its luckiest sample.

Model assistance (``model_ranked``, ``quality_gated``): after the warm-up each clan also
asks ``candidate_pool`` extra samples of its distribution and the model's top ones take
the children's places (``assist.ChildStrategy.choose_from``); CMA is told the candidates
actually run. The draws do not depend on the model, so a resumed run draws alike.
"""

import cmaes
import numpy as np

from masl_ros import seeds
from masl_ros.search.gene_space import CMAES
from masl_ros.search.optimizers.base import ClanSummary
from masl_ros.search.optimizers.batch import BatchOptimizer

MEAN = 'mean'


class CMAESearch(BatchOptimizer):
    """``n_clans`` independent CMA-ES from the grandparent; clan answer: the mean."""

    name = CMAES
    assisted = True

    def _prepare(self, config):
        self._scale = config.sigma0[self.dims]
        lo, hi = config.lo[self.dims] / self._scale, config.hi[self.dims] / self._scale
        # A population under 4 has one parent (mu_eff 1): the library divides by its
        # rank-mu rate 0 on the way to a finite minimum; the inf it passes is harmless.
        with np.errstate(divide='ignore'):
            self.es = [cmaes.CMA(mean=config.grandparent[self.dims] / self._scale, sigma=1.0,
                                 bounds=np.column_stack([lo, hi]),
                                 seed=seeds.seed32(config.seed, seeds.CMA, clan),
                                 population_size=config.n_children)
                       for clan in range(config.n_clans)]

    def mean_genes(self, clan: int) -> np.ndarray:
        """Return clan ``clan``'s distribution mean as genes (in bounds)."""
        return self.genes_of(self.es[clan].mean * self._scale)

    def spread(self, clan: int) -> np.ndarray:
        """Return the per-gene standard deviation of clan ``clan``'s distribution (genes)."""
        es = self.es[clan]
        sd = np.zeros(self.config.space.n_genes)
        # cmaes keeps sigma and C private; sigma * sqrt(diag C) is the per-axis spread.
        sd[self.dims] = es._sigma * np.sqrt(np.diag(es._C)) * self._scale
        return sd

    def _propose(self, use_model):
        c = self.config
        pool_size = self.strategy.pool_size(self.generation)
        genes, origins, notes = [], [], []
        for clan, es in enumerate(self.es):
            mean = c.grandparent.copy() if self.generation == 0 else self.mean_genes(clan)
            fresh = np.array([self.genes_of(es.ask() * self._scale)
                              for _ in range(c.n_children)])
            pool = np.array([self.genes_of(es.ask() * self._scale) for _ in range(pool_size)])
            choice = self.strategy.choose_from(self.generation, fresh, pool, use_model)
            genes += [mean] + list(choice.children)
            origins += [MEAN] + list(choice.origins)
            notes += [choice.note] * (c.n_children + 1)
        return np.array(genes), origins, notes

    def _learn(self, members):
        clans = []
        for clan, (es, attempts) in enumerate(zip(self.es, members)):
            trials = self._clan_trials(clan)
            sigma_used = self.spread(clan)
            es.tell([(trial.genes[self.dims] / self._scale, -float(m.scores.mean()))
                     for trial, m in zip(trials[1:], attempts[1:])])
            mean = attempts[0]
            self._parents[clan] = self.mean_genes(clan)
            self._sigmas[clan] = self.spread(clan)
            clans.append(_clan_summary(clan, mean, sigma_used, self._sigmas[clan],
                                       self._parents[clan], trials[-1].note))
        return clans


def _clan_summary(clan, mean, sigma_used, sigma_next, genes, note):
    return ClanSummary(
        clan=clan, parent_mean_score=float(mean.scores.mean()),
        parent_mean_time_s=float(mean.times_s.mean()), best_member=0,
        best_mean_score=float(mean.scores.mean()), best_mean_time_s=float(mean.times_s.mean()),
        best_success_rate=float(mean.succeeded.mean()), best_attempts=len(mean.scores),
        child_took_over=False, sigma_used=sigma_used, sigma_next=sigma_next.copy(),
        best_genes=genes.copy(), note=note or 'cmaes: best_genes is the updated mean')
