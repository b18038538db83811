"""
The optimizers beside the clan GA: a batch of candidates per generation, drawn at once.

The attempt bookkeeping (``attempts``, ``pending_attempts``, ``tell``, ``replay``) is the
shared ``base.Optimizer``'s; a batch optimizer supplies ``_propose`` (every candidate of a
generation, drawn when it starts) and ``_learn`` (its update, when the generation's results
are all in), so a resume that replays the stored results in key order rebuilds the
sampler's state exactly (docs/search.md).
"""

import numpy as np

from masl_ros.search.assist import MODEL, Unassisted
from masl_ros.search.optimizers.base import (ClanSummary, GenerationSummary, MemberAttempts,
                                             Optimizer)
from masl_ros.trial import Trial, trial_id_of


class BatchOptimizer(Optimizer):
    """
    Base of the non-GA optimizers; the same ask/tell interface as ``ga.ClanGA``.

    The search dimensions are the mutable genes with ``sigma0 > 0`` (a gene the GA never
    mutates is never searched); the others keep the grandparent's value.
    """

    name = ''
    assisted = False   # whether model assistance (``assist``) applies

    def __init__(self, config, run_id: str, strategy=None, planned=None):
        strategy = strategy if strategy is not None else Unassisted()
        if not self.assisted and strategy.describe() != Unassisted().describe():
            raise ValueError(f'model assistance does not apply to optimizer {self.name!r} '
                             f'(docs/search.md); use assist none')
        self.dims = np.flatnonzero(config.mutable & (config.sigma0 > 0.0))
        self._prepare(config)
        super().__init__(config, run_id, strategy, planned)

    def _prepare(self, config):
        """Set up the sampler before the first generation is drawn."""

    def _propose(self, use_model: bool) -> tuple:
        """
        Return ``(genes, origins, notes)`` of every candidate of the generation, in trial order.

        ``genes`` has shape ``(n_clans * (K + 1), n_genes)``; ``use_model`` False means the
        generation's plan is stored (a resume): draw alike but do not ask the model.
        """
        raise NotImplementedError

    def _learn(self, members) -> list:
        """Update from ``members[clan][member]`` (``MemberAttempts``); return ClanSummaries."""
        raise NotImplementedError

    def genes_of(self, values) -> np.ndarray:
        """Return the grandparent with the search dimensions set to ``values``, in bounds."""
        genes = self.config.grandparent.copy()
        genes[self.dims] = values
        return np.clip(genes, self.config.lo, self.config.hi)

    def _start_generation(self):
        c = self.config
        self._reset_results(c.n_repeats)
        if self.done:
            self._plan = ()
            return
        g = self.generation
        ids = [trial_id_of(g, clan, m) for clan in range(c.n_clans)
               for m in range(c.n_children + 1)]
        stored = ids[0] in self._planned
        genes, origins, notes = self._propose(use_model=not stored)
        drawn = tuple(Trial(i, g, *divmod(k, c.n_children + 1), genes[k], origins[k], notes[k])
                      for k, i in enumerate(ids))
        self._plan = self._stored_trials(ids, drawn) if stored else drawn

    def _stored_trials(self, ids, drawn):
        """Return the stored plan; where no model chose, it must be what was drawn now."""
        missing = [i for i in ids if i not in self._planned]
        if missing:
            raise ValueError(f'the stored plan lacks trials {missing}')
        trials = tuple(self._planned[i] for i in ids)
        for stored, now in zip(trials, drawn):
            if MODEL not in (stored.origin, now.origin) and \
                    not np.array_equal(stored.genes, now.genes):
                raise ValueError(f'stored trial {stored.trial_id} differs from the one '
                                 f'{self.name} draws; the store does not belong to this '
                                 f'config and seed')
        return trials

    def _finish_generation(self):
        c = self.config
        members = [[MemberAttempts(self._scores[clan, m], self._times_s[clan, m],
                                   self._succeeded[clan, m])
                    for m in range(c.n_children + 1)] for clan in range(c.n_clans)]
        return GenerationSummary(self.generation, tuple(self._learn(members)))

    def _clan_trials(self, clan):
        return self._plan[clan * (self.config.n_children + 1):
                          (clan + 1) * (self.config.n_children + 1)]


class BestSoFar(BatchOptimizer):
    """
    A search whose clan answer is its best-mean candidate so far (random search, TPE).

    Clan ``c`` is the slot ``c`` of each generation's batch; its best starts as the
    grandparent (clan 0's member 0 in generation 0, judged on its R attempts there) and is
    replaced by a candidate of the clan with a higher mean score. In the ClanSummary the
    'parent' is the best before this generation, ``child_took_over`` says it was replaced.
    """

    def _prepare(self, config):
        self._best = [None] * config.n_clans   # (genes, MemberAttempts) of each clan

    def _learn(self, members):
        if self.generation == 0:
            grandparent = (self._clan_trials(0)[0].genes, members[0][0])
            self._best = [grandparent] * self.config.n_clans
        self._learn_values([[float(m.scores.mean()) for m in clan] for clan in members])
        clans = []
        for clan, attempts in enumerate(members):
            before_genes, before = self._best[clan]
            means = [float(m.scores.mean()) for m in attempts]
            member = int(np.argmax(means))   # first of equal bests
            took_over = bool(means[member] > float(before.scores.mean()))
            if took_over:
                self._best[clan] = (self._clan_trials(clan)[member].genes, attempts[member])
            genes, best = self._best[clan]
            self._parents[clan] = genes
            sigma = self.config.sigma0.copy()
            clans.append(ClanSummary(
                clan=clan, parent_mean_score=float(before.scores.mean()),
                parent_mean_time_s=float(before.times_s.mean()),
                best_member=member if took_over else 0,
                best_mean_score=float(best.scores.mean()),
                best_mean_time_s=float(best.times_s.mean()),
                best_success_rate=float(best.succeeded.mean()), best_attempts=len(best.scores),
                child_took_over=took_over, sigma_used=sigma, sigma_next=sigma,
                best_genes=np.array(genes, dtype=float),
                note=f'{self.name}: best-mean candidate of clan {clan} so far'))
        return clans

    def _learn_values(self, means):
        """Tell the sampler every candidate's mean score, ``means[clan][member]``."""
