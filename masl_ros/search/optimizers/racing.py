"""
Racing selection (``GAConfig.selection = 'racing'``): adaptive repeats inside a clan.

Each clan-generation has the paper's budget, ``(K + 1) x R`` attempts. Every member first
gets ``ceil(R / 2)`` attempts; after each round a member whose upper bound (mean +
``lcb_z`` SE) lies below the leader's lower bound (mean - ``lcb_z`` SE) stops, and the
next round gives one more attempt to each member still racing, best means first, until
the budget is spent or one member is left (Maron & Moore's Hoeffding races; F-Race). The
parent races on its pooled attempts. The winner is the racing member with the best lower
bound (the parent on ties): the mean of a leader is itself biased up by the race.
Decisions happen only when a clan's round is complete, so the order in which results
arrive changes nothing.
"""

import math

import numpy as np

from masl_ros.search.optimizers.base import ClanSummary, GenerationSummary, MemberAttempts
from masl_ros.search.optimizers.clan_ga import ClanGA
from masl_ros.trial import Attempt, attempt_seed, parse_trial_id


class RacingGA(ClanGA):
    """The clan GA with racing selection; the same ask/tell interface as ``ClanGA``."""

    def new_attempts(self) -> list:
        """Return the attempts opened since the last call (a round that just started)."""
        fresh, self._fresh = self._fresh, []
        return fresh

    def attempts(self) -> list:
        """Return the opened attempts of the current generation, by clan, member, repeat."""
        return [self._attempt(c, m, r) for c, m, r in zip(*np.nonzero(self._opened))]

    def pending_attempts(self) -> list:
        """Return the opened attempts of the current generation that have no result yet."""
        return [self._attempt(c, m, r)
                for c, m, r in zip(*np.nonzero(self._opened & ~self._told))]

    def tell(self, key, result):
        """Record one result; return the GenerationSummary it completed, else None."""
        clan, member, repeat = self._index(key)
        if self._told[clan, member, repeat]:
            raise ValueError(f'attempt {tuple(key)} was already told')
        self._scores[clan, member, repeat] = self.scoring.score(result)
        self._times_s[clan, member, repeat] = self.scoring.counted_time_s(result)
        self._succeeded[clan, member, repeat] = result.succeeded
        self._told[clan, member, repeat] = True
        if (self._opened[clan] & ~self._told[clan]).any():
            return None
        self._next_round(clan)
        if (self._opened & ~self._told).any():
            return None
        return self._complete_generation()

    def replay(self, stored) -> int:
        """Tell stored attempts round by round (by repeat within a clan); return the count."""
        records = sorted(stored, key=lambda s: (lambda g, c, m: (g, c, s.key.repeat, m))(
            *parse_trial_id(s.key.trial_id)))
        for record in records:
            self.tell(record.key, record.result)
        self._fresh = []
        return len(records)

    @property
    def _budget(self) -> int:
        return (self.config.n_children + 1) * self.config.n_repeats

    def _attempt(self, clan, member, repeat):
        trial = self._plan[clan * (self.config.n_children + 1) + member]
        common = self.config.common_offsets
        return Attempt(self.run_id, trial, int(repeat), attempt_seed(
            self.config.seed, trial.generation, trial.clan, 0 if common else trial.member,
            int(repeat)))

    def _index(self, key):
        clan, member, repeat = self._index_of(key, self._budget)
        if not self._opened[clan, member, repeat]:
            raise ValueError(f'attempt {tuple(key)} is not open: its member is out of the '
                             f'race or its round has not started')
        return clan, member, repeat

    def _start_generation(self):
        c = self.config
        self._reset_results(self._budget)
        self._opened = np.zeros_like(self._told)
        self._racing = np.ones(self._told.shape[:2], dtype=bool)
        self._fresh = []
        self._plan = () if self.done else tuple(
            t for clan in range(c.n_clans) for t in self._clan_trials(clan))
        if not self.done:
            self._opened[:, :, :math.ceil(c.n_repeats / 2)] = True
            self._fresh = self.pending_attempts()

    def _members(self, clan):
        """Return each member's told attempts; the parent's follow its pooled ones."""
        told = self._told[clan]
        members = [MemberAttempts(self._scores[clan, m, told[m]],
                                  self._times_s[clan, m, told[m]],
                                  self._succeeded[clan, m, told[m]])
                   for m in range(len(told))]
        members[0] = self._pooled[clan].extended(members[0])
        return members

    def _bounds(self, clan):
        """Return (mean, lower, upper) of every member from its attempts so far."""
        members = self._members(clan)
        variances = [m.scores.var(ddof=1) for m in members if len(m.scores) > 1]
        natural_sd = float(np.sqrt(np.mean(variances))) if variances else 0.0
        z = self.config.lcb_z
        means = np.array([m.scores.mean() for m in members])
        se = np.array([max(float(m.scores.std(ddof=1)) if len(m.scores) > 1 else 0.0,
                           natural_sd) / math.sqrt(len(m.scores)) for m in members])
        return means, means - z * se, means + z * se

    def _next_round(self, clan):
        """Drop the members clearly behind, then open one more attempt for the rest."""
        means, lower, upper = self._bounds(clan)
        racing = self._racing[clan]
        racing &= upper >= lower[racing].max()
        left = self._budget - int(self._opened[clan].sum())
        contenders = [m for m in np.argsort(-means, kind='stable') if racing[m]]
        if len(contenders) < 2 or left <= 0:
            return
        for member in contenders[:left]:
            repeat = int(self._opened[clan, member].sum())
            if repeat >= self._budget:
                continue
            self._opened[clan, member, repeat] = True
            self._fresh.append(self._attempt(clan, member, repeat))

    def _finish_generation(self):
        c = self.config
        clans = []
        for clan in range(c.n_clans):
            trials = self._plan[clan * (c.n_children + 1):(clan + 1) * (c.n_children + 1)]
            members = self._members(clan)
            _, lower, _ = self._bounds(clan)
            racing = self._racing[clan]
            best_child = 1 + int(np.argmax(np.where(racing[1:], lower[1:], -np.inf)))
            took_over = bool(racing[best_child] and (not racing[0]
                                                     or lower[best_child] > lower[0]))
            winner = best_child if took_over else 0
            sigma_used = self._sigmas[clan].copy()
            # Eq. (2): bimodal learning rate
            self._sigmas[clan] = sigma_used * (c.lambda_s if took_over else c.lambda_f)
            self._parents[clan] = trials[winner].genes
            self._pooled[clan] = members[winner]
            parent_now = self._told[clan, 0]
            clans.append(ClanSummary(
                clan=clan, parent_mean_score=float(self._scores[clan, 0, parent_now].mean()),
                parent_mean_time_s=float(self._times_s[clan, 0, parent_now].mean()),
                best_member=winner, best_mean_score=float(members[winner].scores.mean()),
                best_mean_time_s=float(members[winner].times_s.mean()),
                best_success_rate=float(members[winner].succeeded.mean()),
                best_attempts=len(members[winner].scores), child_took_over=took_over,
                sigma_used=sigma_used, sigma_next=self._sigmas[clan].copy(),
                best_genes=trials[winner].genes.copy(), note=trials[-1].note))
        return GenerationSummary(self.generation, tuple(clans))
