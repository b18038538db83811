"""Turn logged attempts into model training samples, one per distinct gene sequence."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TrainingSet:
    """
    Per-sequence statistics of the repeated attempts (method.md §4-5).

    Row ``i`` describes one distinct gene sequence ``genes[i]``: ``mean[i]``
    is the mean performance over its ``count[i]`` repeats (``y_bar_i``) and
    ``std[i]`` their standard deviation (``s_i``), ``nan`` where the sequence
    has too few repeats for the chosen ``ddof``. Rows are in the order in
    which each sequence was first logged.
    """

    genes: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    count: np.ndarray
    ddof: int

    @property
    def n_sequences(self) -> int:
        """How many distinct gene sequences were logged."""
        return len(self.mean)

    @property
    def n_attempts(self) -> int:
        """How many attempts the statistics summarise."""
        return int(self.count.sum())


def group_repeats(genes, performance, ddof=1) -> TrainingSet:
    """
    Group attempts by identical gene sequence into means, deviations and counts.

    ``genes`` is ``(n_attempts, n_genes)``, ``performance`` ``(n_attempts,)``
    in whatever units the model is to predict (e.g. the GA score of Eq. 3,
    0 for failed attempts). Sequences are identical when every element is
    equal as a float (repeats of one sequence are sent as the same vector).

    ``ddof=1`` (default) gives the sample standard deviation, whose square is
    the unbiased estimate of the trial variance that Eq. (5) averages; a
    sequence tried once then has ``std = nan`` (no scatter information), and
    the natural variance skips it. ``ddof=0`` gives the population deviation
    (0 for a single repeat, which biases the natural variance low).
    """
    genes = np.asarray(genes, dtype=float)
    performance = np.asarray(performance, dtype=float)
    if genes.ndim != 2 or genes.shape[0] == 0:
        raise ValueError(
            f'genes must be a non-empty 2-D array (n_attempts, n_genes), got shape {genes.shape}')
    if performance.shape != (genes.shape[0],):
        raise ValueError(
            f'performance must have shape ({genes.shape[0]},), one value per attempt, '
            f'got {performance.shape}')
    if not np.all(np.isfinite(genes)):
        raise ValueError('genes must be finite; found nan or inf')
    if not np.all(np.isfinite(performance)):
        raise ValueError(
            'performance must be finite; found nan or inf (give failed attempts a score)')
    if ddof not in (0, 1):
        raise ValueError(f'ddof must be 0 or 1, got {ddof!r}')

    _, first, inverse, count = np.unique(
        genes, axis=0, return_index=True, return_inverse=True, return_counts=True)
    order = np.argsort(first)  # rows in first-logged order
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    group = rank[inverse.ravel()]
    count = count[order]

    mean = np.bincount(group, weights=performance) / count
    squares = np.bincount(group, weights=(performance - mean[group]) ** 2)
    with np.errstate(invalid='ignore', divide='ignore'):
        variance = np.where(count > ddof, squares / (count - ddof), np.nan)
    return TrainingSet(
        genes=genes[first[order]], mean=mean, std=np.sqrt(variance), count=count, ddof=ddof)
