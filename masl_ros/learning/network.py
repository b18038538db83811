"""The assistive model: an MLP mapping a full gene vector to one performance value."""

import numbers
import warnings

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.exceptions import ConvergenceWarning
from sklearn.neural_network import MLPRegressor
from sklearn.utils.validation import check_is_fitted


def check_bounds(lo, hi):
    """Return the gene bounds as float arrays, or raise naming what is wrong."""
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    if lo.ndim != 1 or lo.shape != hi.shape or lo.size == 0:
        raise ValueError(
            f'lo and hi must be non-empty 1-D arrays of one length, got shapes '
            f'{lo.shape} and {hi.shape}')
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError('gene bounds lo and hi must be finite')
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        raise ValueError(f'gene bounds need lo <= hi; violated at elements {bad.tolist()}')
    return lo, hi


def check_genes(genes, lo, hi, name='genes'):
    """Return ``genes`` as a 2-D float array inside ``[lo, hi]``, or raise naming the problem."""
    genes = np.asarray(genes, dtype=float)
    if genes.ndim == 1:
        genes = genes[np.newaxis, :]
    if genes.ndim != 2 or genes.shape[1] != lo.size:
        raise ValueError(
            f'{name} must have {lo.size} genes per sequence (shape (n, {lo.size})), '
            f'got shape {genes.shape}')
    if not np.all(np.isfinite(genes)):
        rows = np.flatnonzero(~np.all(np.isfinite(genes), axis=1))
        raise ValueError(f'{name} must be finite; nan or inf in rows {rows[:10].tolist()}')
    outside = (genes < lo) | (genes > hi)
    if np.any(outside):
        row, col = np.argwhere(outside)[0]
        raise ValueError(
            f'{name} must lie inside the gene bounds; row {row} element {col} is '
            f'{float(genes[row, col])}, allowed [{float(lo[col])}, {float(hi[col])}]')
    return genes


def to_unit(genes, lo, hi):
    """Map genes to [-1, 1] by each element's bounds; constant elements (lo == hi) map to 0."""
    center = (lo + hi) / 2
    half_range = (hi - lo) / 2
    scale = np.divide(1.0, half_range, out=np.zeros_like(half_range), where=half_range > 0)
    return (genes - center) * scale


def from_unit(unit, lo, hi):
    """
    Map [-1, 1] coordinates back to genes (the inverse of :func:`to_unit`).

    Held inside ``[lo, hi]``: at +-1 rounding would otherwise land a hair outside.
    """
    return np.clip((lo + hi) / 2 + np.asarray(unit) * (hi - lo) / 2, lo, hi)


def _seed(random_state):
    """Turn ``None`` / int / ``numpy.random.Generator`` into a seed MLPRegressor accepts."""
    if random_state is None or isinstance(random_state, numbers.Integral):
        return random_state
    if isinstance(random_state, np.random.Generator):
        return int(random_state.integers(2 ** 31 - 1))
    raise TypeError(
        f'random_state must be None, an int or a numpy.random.Generator, '
        f'got {type(random_state).__name__}')


class PerformanceModel(RegressorMixin, BaseEstimator):
    """
    Feed-forward network from a gene vector (all stages) to performance (method.md §4).

    Inputs are normalised to [-1, 1] by the gene bounds ``lo``/``hi``, the
    target to [-1, 1] by its training range; predictions are mapped back to
    the target's units. The target is whatever the caller trains on (the GA
    score, seconds, ...), typically per-sequence means from
    :func:`masl_ros.learning.dataset.group_repeats`.

    ``max_epochs`` is the paper's 5000 training epochs; for the default
    ``lbfgs`` solver it caps full-batch iterations, for ``adam``/``sgd`` it
    caps epochs. ``tol`` is the convergence tolerance (for lbfgs, on the
    projected gradient), so a fit usually stops well before the cap.
    ``random_state`` is None, an int, or a ``numpy.random.Generator`` (one
    seed is drawn from it per fit).

    ``fit`` replaces the learned attributes one by one: to keep serving
    predictions while retraining, fit a ``sklearn.base.clone`` and swap it in.
    """

    def __init__(self, lo, hi, hidden_layer_sizes=(20,), max_epochs=5000, solver='lbfgs',
                 activation='tanh', alpha=1e-4, tol=1e-4, random_state=None):
        self.lo = lo
        self.hi = hi
        self.hidden_layer_sizes = hidden_layer_sizes
        self.max_epochs = max_epochs
        self.solver = solver
        self.activation = activation
        self.alpha = alpha
        self.tol = tol
        self.random_state = random_state

    def fit(self, X, y, sample_weight=None):
        """Train on gene sequences ``X`` (n, n_genes) and their performance ``y`` (n,)."""
        lo, hi = check_bounds(self.lo, self.hi)
        X = check_genes(X, lo, hi, name='X')
        if X.shape[0] == 0:
            raise ValueError('fit needs at least one gene sequence; X has no rows')
        y = np.asarray(y, dtype=float)
        if y.shape != (X.shape[0],):
            raise ValueError(f'y must have shape ({X.shape[0]},), one value per row of X, '
                             f'got {y.shape}')
        if not np.all(np.isfinite(y)):
            raise ValueError('y must be finite; found nan or inf')
        if sample_weight is not None:
            sample_weight = np.asarray(sample_weight, dtype=float)
            if sample_weight.shape != y.shape or not np.all(sample_weight >= 0):
                raise ValueError(f'sample_weight must be {y.shape} non-negative values')

        self.lo_, self.hi_ = lo, hi
        self.target_center_ = (y.max() + y.min()) / 2
        self.target_half_range_ = (y.max() - y.min()) / 2
        target = self._scale_target(y)
        self.mlp_ = MLPRegressor(
            hidden_layer_sizes=self.hidden_layer_sizes, activation=self.activation,
            solver=self.solver, alpha=self.alpha, max_iter=self.max_epochs, tol=self.tol,
            random_state=_seed(self.random_state))
        # A fit that stops at the epoch cap is an answer, not an error: say so in
        # converged_ rather than in a ConvergenceWarning on stderr per fit.
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter('always', ConvergenceWarning)
            self.mlp_.fit(to_unit(X, lo, hi), target, sample_weight=sample_weight)
        self.converged_ = True
        for warning in caught:
            if issubclass(warning.category, ConvergenceWarning):
                self.converged_ = False
            else:
                warnings.warn_explicit(warning.message, warning.category, warning.filename,
                                       warning.lineno)
        self.n_features_in_ = lo.size
        self.n_iter_ = self.mlp_.n_iter_
        self.loss_ = self.mlp_.loss_
        return self

    def predict(self, X):
        """Predict performance, in the training target's units, for gene sequences ``X``."""
        check_is_fitted(self, 'mlp_')
        X = check_genes(X, self.lo_, self.hi_, name='X')
        if X.shape[0] == 0:
            return np.empty(0)
        unit = self.mlp_.predict(to_unit(X, self.lo_, self.hi_))
        return self.target_center_ + self.target_half_range_ * unit

    def _scale_target(self, y):
        if self.target_half_range_ == 0:  # constant target: learn 0, predict the constant
            return np.zeros_like(y)
        return (y - self.target_center_) / self.target_half_range_
