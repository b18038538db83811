"""
The clan GA (docs/method.md section 3), ask/tell shaped for an event-driven driver.

All random draws of a generation happen when it starts (one generator per generation
and clan, derived from the run seed), and selection happens only when the generation's
complete set of results is in, so the order in which results arrive changes nothing.
"""

import numpy as np

from masl_ros import seeds
from masl_ros.search.gene_space import LCB, PAPER
from masl_ros.search.optimizers.base import (ClanSummary, GenerationSummary, MemberAttempts,
                                             Optimizer)
from masl_ros.trial import Trial, trial_id_of


class ClanGA(Optimizer):
    """
    ``n_clans`` independent clans evolved from one grandparent; feed it with ``tell``.

    ``planned`` maps trial ids to stored ``Trial``s (from ``TrialStore.load_plan``): a
    generation found there is taken as stored instead of drawn again, so a resumed run
    evaluates exactly the children it had dispatched, even with a model in the loop.
    """

    def __init__(self, config, run_id: str, strategy=None, planned=None):
        self._space = config.space
        # Each parent's earlier attempts (scores, times, successes), kept when pooling.
        self._pooled = [_NO_ATTEMPTS] * config.n_clans
        super().__init__(config, run_id, strategy, planned)

    def _start_generation(self):
        c = self.config
        self._reset_results(c.n_repeats)
        self._plan = () if self.done else tuple(
            t for clan in range(c.n_clans) for t in self._clan_trials(clan))

    def _clan_trials(self, clan):
        g = self.generation
        ids = [trial_id_of(g, clan, m) for m in range(self.config.n_children + 1)]
        if ids[0] in self._planned:
            return self._stored_trials(ids)
        parent = Trial(ids[0], g, clan, 0, self._parents[clan].copy())
        choice = self.strategy.choose(g, self._parents[clan], self._sigmas[clan],
                                      self.config.n_children, self._space,
                                      seeds.generator(self.config.seed, seeds.CLAN, g, clan))
        return [parent] + [Trial(ids[m + 1], g, clan, m + 1, genes, origin, choice.note)
                           for m, (genes, origin) in enumerate(zip(choice.children,
                                                                   choice.origins))]

    def _stored_trials(self, ids):
        missing = [i for i in ids if i not in self._planned]
        if missing:
            raise ValueError(f'the stored plan lacks trials {missing}')
        trials = [self._planned[i] for i in ids]
        clan = trials[0].clan
        if not np.array_equal(trials[0].genes, self._parents[clan]):
            raise ValueError(f'stored parent {ids[0]} differs from the parent the results '
                             f'select; the store does not belong to this config and seed')
        return trials

    def _finish_generation(self):
        c = self.config
        natural_sd = natural_score_sd(self._scores)
        clans = []
        for clan in range(c.n_clans):
            trials = self._plan[clan * (c.n_children + 1):(clan + 1) * (c.n_children + 1)]
            members = [MemberAttempts(self._scores[clan, m], self._times_s[clan, m],
                                      self._succeeded[clan, m])
                       for m in range(c.n_children + 1)]
            if c.selection != PAPER:   # the parent keeps its earlier attempts
                members[0] = self._pooled[clan].extended(members[0])
            values = [self._selection_value(m, natural_sd) for m in members]
            best_child = 1 + int(np.argmax(values[1:]))  # first of equal bests
            took_over = bool(values[best_child] > values[0])  # ties: the parent stays
            winner = best_child if took_over else 0
            sigma_used = self._sigmas[clan].copy()
            # Eq. (2): bimodal learning rate
            self._sigmas[clan] = sigma_used * (c.lambda_s if took_over else c.lambda_f)
            self._parents[clan] = trials[winner].genes
            self._pooled[clan] = members[winner]
            clans.append(ClanSummary(
                clan=clan, parent_mean_score=float(self._scores[clan, 0].mean()),
                parent_mean_time_s=float(self._times_s[clan, 0].mean()), best_member=winner,
                best_mean_score=float(members[winner].scores.mean()),
                best_mean_time_s=float(members[winner].times_s.mean()),
                best_success_rate=float(members[winner].succeeded.mean()),
                best_attempts=len(members[winner].scores),
                child_took_over=took_over, sigma_used=sigma_used,
                sigma_next=self._sigmas[clan].copy(), best_genes=trials[winner].genes.copy(),
                note=trials[-1].note))
        return GenerationSummary(self.generation, tuple(clans))

    def _selection_value(self, member, natural_sd):
        """Return what selection compares: the mean score, or its lower confidence bound."""
        mean = float(member.scores.mean())
        if self.config.selection != LCB:
            return mean
        n = len(member.scores)
        own_sd = float(member.scores.std(ddof=1)) if n > 1 else 0.0
        # A few lucky attempts can agree closely: the spread is at least the natural one.
        return mean - self.config.lcb_z * max(own_sd, natural_sd) / np.sqrt(n)


def natural_score_sd(scores) -> float:
    """
    Return the natural spread of one attempt's score in a generation (Eq. 5 in score units).

    ``scores`` has shape (clans, members, repeats): the root mean within-member variance
    (ddof 1); with one repeat, the spread of all scores (an upper bound).
    """
    scores = np.asarray(scores, dtype=float)
    if scores.shape[-1] < 2:
        return float(scores.std(ddof=1)) if scores.size > 1 else 0.0
    return float(np.sqrt(scores.var(axis=-1, ddof=1).mean()))


_NO_ATTEMPTS = MemberAttempts(np.zeros(0), np.zeros(0), np.zeros(0, dtype=bool))
