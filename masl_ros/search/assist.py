"""
Pluggable child-selection strategies: unassisted, model-ranked and quality-gated.

A strategy is asked at the start of each generation, once per clan, for that clan's
``K`` children. Its randomness comes from the generator the GA passes in. A model that
is unreachable or untrained (``predict_scores`` raises, returns None or a bad array)
never stops the run: the strategy falls back to random Eq. (1) children for that clan
and generation and says why in ``ChildChoice.note``.
"""

import abc
from dataclasses import dataclass
import math

import numpy as np

from masl_ros.checks import check_count

RANDOM = 'random'
MODEL = 'model'


@dataclass(frozen=True, eq=False)
class ChildChoice:
    """The children of one clan for one generation, where each came from, and why."""

    children: np.ndarray
    origins: tuple
    note: str = ''


def _random(parent, sigma, n_children, space, rng, note=''):
    children = space.mutate(parent, sigma, n_children, rng)
    return ChildChoice(children, (RANDOM,) * n_children, note)


def _predict(predict_scores, candidates):
    """Return ``(scores, '')`` or ``(None, why the model could not rank)``."""
    try:
        scores = predict_scores(candidates)
    except Exception as exc:  # any model failure means: search without it
        return None, f'model unavailable ({type(exc).__name__}: {exc}); unassisted children'
    if scores is None:
        return None, 'model returned no prediction (untrained?); unassisted children'
    scores = np.asarray(scores, dtype=float)
    if scores.shape != (len(candidates),) or not np.all(np.isfinite(scores)):
        return None, (f'model returned {scores.shape} scores (non-finite or wrong shape) for '
                      f'{len(candidates)} candidates; unassisted children')
    return scores, ''


def _top(candidates, scores, n):
    order = np.argsort(-scores, kind='stable')  # highest predicted score first
    return candidates[order[:n]]


class ChildStrategy(abc.ABC):
    """How a clan's children are chosen; the first ``warmup_generations`` are unassisted."""

    def __init__(self, warmup_generations: int = 3):
        check_count('warmup_generations', warmup_generations, 0)
        self.warmup_generations = warmup_generations

    def choose(self, generation: int, parent: np.ndarray, sigma: np.ndarray,
               n_children: int, space, rng: np.random.Generator) -> ChildChoice:
        """Return ``n_children`` children of ``parent`` for ``generation``."""
        if generation < self.warmup_generations:
            return _random(parent, sigma, n_children, space, rng)
        return self._choose_assisted(parent, sigma, n_children, space, rng)

    @abc.abstractmethod
    def _choose_assisted(self, parent, sigma, n_children, space, rng) -> ChildChoice:
        """Choose children after the warm-up."""

    def pool_size(self, generation: int) -> int:
        """
        Return how many extra candidates an optimizer draws for the model in ``generation``.

        For optimizers that draw candidates themselves (``masl_ros.search.optimizers``): it
        depends on the generation only, never on the model, so a resumed run draws alike.
        """
        return 0

    def choose_from(self, generation: int, fresh: np.ndarray, pool: np.ndarray,
                    use_model: bool = True) -> ChildChoice:
        """
        Return ``len(fresh)`` children from an optimizer's own draws.

        ``fresh`` are its ``K`` unassisted candidates, ``pool`` its ``pool_size`` extra
        ones for the model to rank. ``use_model`` False (a generation whose plan is stored)
        returns ``fresh`` without asking the model.
        """
        return ChildChoice(np.asarray(fresh, dtype=float), (RANDOM,) * len(fresh))

    @abc.abstractmethod
    def describe(self) -> dict:
        """JSON-able identity of the strategy (stored with the run's config)."""


class Unassisted(ChildStrategy):
    """The paper's unassisted GA: ``K`` random Eq. (1) children."""

    def __init__(self):
        super().__init__(warmup_generations=0)

    def _choose_assisted(self, parent, sigma, n_children, space, rng):
        return _random(parent, sigma, n_children, space, rng)

    def describe(self):
        return {'strategy': 'unassisted'}


class _ModelStrategy(ChildStrategy):
    """A strategy that ranks ``candidate_pool`` candidates through ``predict_scores``."""

    def __init__(self, predict_scores, candidate_pool: int, warmup_generations: int):
        super().__init__(warmup_generations)
        check_count('candidate_pool', candidate_pool, 1)
        self.predict_scores = predict_scores
        self.candidate_pool = candidate_pool

    def pool_size(self, generation):
        return self.candidate_pool if generation >= self.warmup_generations else 0


class ModelRanked(_ModelStrategy):
    """
    The paper's assisted GA: ``candidate_pool`` Eq. (1) children, keep the top ``K``.

    ``predict_scores(candidates: ndarray[n, L]) -> ndarray[n]`` returns predicted Eq. (3)
    scores (higher is better).
    """

    def __init__(self, predict_scores, candidate_pool: int = 1000,
                 warmup_generations: int = 3):
        super().__init__(predict_scores, candidate_pool, warmup_generations)

    def _choose_assisted(self, parent, sigma, n_children, space, rng):
        if self.candidate_pool < n_children:
            raise ValueError(f'candidate_pool ({self.candidate_pool}) must be >= the number '
                             f'of children K ({n_children})')
        candidates = space.mutate(parent, sigma, self.candidate_pool, rng)
        scores, why = _predict(self.predict_scores, candidates)
        if scores is None:
            return _random(parent, sigma, n_children, space, rng, why)
        return ChildChoice(_top(candidates, scores, n_children), (MODEL,) * n_children,
                           f'top {n_children} of {self.candidate_pool} candidates ranked by '
                           f'the model')

    def choose_from(self, generation, fresh, pool, use_model=True):
        n_children = len(fresh)
        if not use_model or len(pool) == 0:
            return super().choose_from(generation, fresh, pool)
        if len(pool) < n_children:
            raise ValueError(f'candidate_pool ({len(pool)}) must be >= the number of '
                             f'children K ({n_children})')
        scores, why = _predict(self.predict_scores, pool)
        if scores is None:
            return ChildChoice(fresh, (RANDOM,) * n_children, why)
        return ChildChoice(_top(pool, scores, n_children), (MODEL,) * n_children,
                           f'top {n_children} of {len(pool)} candidates ranked by the model')

    def describe(self):
        return {'strategy': 'model_ranked', 'candidate_pool': self.candidate_pool,
                'warmup_generations': self.warmup_generations}


class QualityGated(_ModelStrategy):
    """
    Beyond the paper: the model gets a share of the ``K`` slots that grows with its Q.

    Share function: ``n_model = min(K - min_random, floor(Q * K + 1/2))`` with
    ``Q = quality()`` clipped to [0, 1]; so Q = 0 is the unassisted GA, Q = 1 the paper's
    assisted GA (less ``min_random`` exploration slots). The ``n_model`` slots are the top
    of ``candidate_pool`` ranked Eq. (1) children, the other ``K - n_model`` are fresh
    random Eq. (1) children. ``quality() -> float | None`` gives the model's current Q;
    None or an exception means the quality is unknown: all children are random.
    """

    def __init__(self, predict_scores, quality, candidate_pool: int = 1000,
                 warmup_generations: int = 3, min_random: int = 0):
        super().__init__(predict_scores, candidate_pool, warmup_generations)
        check_count('min_random', min_random, 0)
        self.quality = quality
        self.min_random = min_random

    def model_slots(self, quality: float, n_children: int) -> int:
        """Return the share function: how many of ``n_children`` slots the model gets at Q."""
        q = min(max(float(quality), 0.0), 1.0)
        return max(0, min(n_children - self.min_random, math.floor(q * n_children + 0.5)))

    def _read_quality(self):
        """Return ``(Q, why)``: Q None (or not finite) when it is unknown, and why."""
        try:
            return self.quality(), 'model quality unknown'
        except Exception as exc:  # unknown quality: trust the model with nothing
            return None, f'model quality unavailable ({type(exc).__name__}: {exc})'

    def _choose_assisted(self, parent, sigma, n_children, space, rng):
        quality, why = self._read_quality()
        if quality is None or not math.isfinite(quality):
            return _random(parent, sigma, n_children, space, rng, why + '; unassisted children')
        n_model = min(self.model_slots(quality, n_children), self.candidate_pool)
        note = f'Q={quality:.3f}: {n_model} of {n_children} children ranked by the model'
        if n_model == 0:
            return _random(parent, sigma, n_children, space, rng, note)
        candidates = space.mutate(parent, sigma, self.candidate_pool, rng)
        scores, why = _predict(self.predict_scores, candidates)
        if scores is None:
            return _random(parent, sigma, n_children, space, rng, why)
        ranked = _top(candidates, scores, n_model)
        fresh = space.mutate(parent, sigma, n_children - n_model, rng)
        return ChildChoice(np.vstack([ranked, fresh]),
                           (MODEL,) * n_model + (RANDOM,) * (n_children - n_model), note)

    def choose_from(self, generation, fresh, pool, use_model=True):
        n_children = len(fresh)
        if not use_model or len(pool) == 0:
            return super().choose_from(generation, fresh, pool)
        quality, why = self._read_quality()
        if quality is None or not math.isfinite(quality):
            return ChildChoice(fresh, (RANDOM,) * n_children, why + '; unassisted children')
        n_model = min(self.model_slots(quality, n_children), len(pool))
        note = f'Q={quality:.3f}: {n_model} of {n_children} children ranked by the model'
        if n_model == 0:
            return ChildChoice(fresh, (RANDOM,) * n_children, note)
        scores, why = _predict(self.predict_scores, pool)
        if scores is None:
            return ChildChoice(fresh, (RANDOM,) * n_children, why)
        # The model's picks take the first slots; the others keep their own draws (so a
        # resumed run, which draws alike without the model, finds them where they were).
        return ChildChoice(np.vstack([_top(pool, scores, n_model), fresh[n_model:]]),
                           (MODEL,) * n_model + (RANDOM,) * (n_children - n_model), note)

    def describe(self):
        return {'strategy': 'quality_gated', 'candidate_pool': self.candidate_pool,
                'warmup_generations': self.warmup_generations, 'min_random': self.min_random}
