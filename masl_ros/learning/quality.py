"""
How good the assistive model is: fitness, horizontal, frequency score and Q (method.md §5).

All metrics are in the units of the performance the model predicts. The
sigmoid forms of Eqs. (6), (8) and (10) are evaluated through the identity
``2 / (1 + exp(x)) = 1 - tanh(x / 2)``, which cannot overflow. See
``docs/quality.md`` for the sampling scheme and the limits at zero.
"""

from dataclasses import dataclass
import itertools
import math
import numbers

import numpy as np

from masl_ros.learning.dataset import TrainingSet
from masl_ros.learning.network import check_bounds, check_genes, from_unit

DEFAULT_GRID_STEP = 0.1
DEFAULT_HALF_WIDTH = 1
DEFAULT_MAX_GRID_POINTS = 10_000  # 21**3 = 9261: a full grid up to 3 axes at h = 0.1


class SurfaceTooLarge(ValueError):
    """The requested quality surface has more points than the caller allows."""


@dataclass(frozen=True)
class ModelQuality:
    """Every component of the quality metric, with how the surface was sampled."""

    fit_error: float          # e_fit, Eq. (4)
    natural_variance: float   # sigma_n, Eq. (5)
    fitness: float            # F, Eq. (6)
    potential_improvement: float  # delta, Eq. (7)
    horizontal_score: float   # H, Eq. (8)
    smoothness_error: float   # e_s, Eq. (9)
    frequency_score: float    # Phi, Eq. (10)
    quality: float            # Q, Eq. (11)
    n_samples: int            # logged attempts behind the training set
    n_sequences: int          # distinct training sequences behind e_fit
    n_repeated_sequences: int  # of those, the ones with a deviation, behind sigma_n
    n_surface_points: int     # model evaluations on the surface
    mutable_axes: tuple
    grid_step: float
    half_width: int
    sampling: str


# The components of Eqs. (4)-(11) in equation order, and the counts behind them.
EQUATION_FIELDS = ('fit_error', 'natural_variance', 'fitness', 'potential_improvement',
                   'horizontal_score', 'smoothness_error', 'frequency_score', 'quality')
COUNT_FIELDS = ('n_samples', 'n_sequences')


def fit_error(predicted, mean):
    """Eq. (4): RMS of the model's predictions minus the sequences' mean performance."""
    predicted, mean = np.asarray(predicted, dtype=float), np.asarray(mean, dtype=float)
    if predicted.shape != mean.shape or predicted.ndim != 1 or predicted.size == 0:
        raise ValueError(f'predicted and mean must be equal-length non-empty 1-D arrays, '
                         f'got shapes {predicted.shape} and {mean.shape}')
    return float(np.sqrt(np.mean((predicted - mean) ** 2)))


def natural_variance(std):
    """Eq. (5): RMS of the repeats' standard deviations, skipping ``nan`` (single repeats)."""
    std = np.asarray(std, dtype=float)
    known = std[~np.isnan(std)]
    if known.size == 0:
        raise ValueError('natural variance needs at least one sequence with a standard '
                         'deviation (enough repeats); all are nan')
    if np.any(known < 0) or not np.all(np.isfinite(known)):
        raise ValueError('standard deviations must be finite and >= 0')
    return float(np.sqrt(np.mean(known ** 2)))


def _ratio(numerator, denominator, zero_over_zero):
    if denominator > 0:
        return numerator / denominator
    return math.inf if numerator > 0 else zero_over_zero


def fitness(e_fit, sigma_n):
    """Eq. (6): ``F = 2 / (1 + exp(e_fit / sigma_n))``; 1 = perfect fit, 0/0 counts as perfect."""
    return 1.0 - math.tanh(_ratio(e_fit, sigma_n, 0.0) / 2)


def potential_improvement(surface):
    """Eq. (7): ``delta = max - min`` of the model's outputs over the sampled surface."""
    surface = np.asarray(surface, dtype=float)
    return float(surface.max() - surface.min())


def horizontal_score(delta, sigma_n):
    """Eq. (8): ``H = 1 - 2 / (1 + exp(delta / sigma_n))``; 0 = flat, 0/0 counts as flat."""
    return math.tanh(_ratio(delta, sigma_n, 0.0) / 2)


def running_average(grid, half_width=DEFAULT_HALF_WIDTH):
    """
    Low-pass an N-D grid of samples by a separable running average.

    Along each axis in turn, sample ``j`` of ``n`` becomes the mean of the
    samples ``j - w .. j + w`` with ``w = min(half_width, j, n - 1 - j)``: the
    window shrinks symmetrically at the edges, so it never leaves the grid and
    a plane (indeed any function linear along each axis) passes unchanged.
    """
    if not isinstance(half_width, numbers.Integral) or half_width < 1:
        raise ValueError(f'half_width must be an int >= 1 samples, got {half_width!r}')
    smoothed = np.asarray(grid, dtype=float)
    for axis in range(smoothed.ndim):
        n = smoothed.shape[axis]
        j = np.arange(n)
        w = np.minimum(half_width, np.minimum(j, n - 1 - j))
        cumulative = np.cumsum(smoothed, axis=axis)
        cumulative = np.concatenate(
            [np.zeros_like(np.take(cumulative, [0], axis=axis)), cumulative], axis=axis)
        window_sum = (np.take(cumulative, j + w + 1, axis=axis)
                      - np.take(cumulative, j - w, axis=axis))
        shape = [1] * smoothed.ndim
        shape[axis] = n
        smoothed = window_sum / (2 * w + 1).reshape(shape)
    return smoothed


def smoothness_error(grids, half_width=DEFAULT_HALF_WIDTH):
    """Eq. (9): RMS of surface minus its running average, over all points of all ``grids``."""
    residuals = [np.ravel(g - running_average(g, half_width)) for g in map(np.asarray, grids)]
    return float(np.sqrt(np.mean(np.concatenate(residuals) ** 2)))


def frequency_score(sigma_n, e_s):
    """Eq. (10): ``Phi = 1 - 2 / (1 + exp(sigma_n / e_s))``; 1 = smooth, e_s = 0 gives 1."""
    return math.tanh(_ratio(sigma_n, e_s, math.inf) / 2)


def grid_axis(grid_step=DEFAULT_GRID_STEP):
    """Return the normalised grid ``-1, -1 + h, ...`` up to 1 (inclusive when h divides 2)."""
    if not (0 < grid_step <= 2):
        raise ValueError(f'grid_step must be in (0, 2] normalised units, got {grid_step!r}')
    n = int(math.floor(2 / grid_step + 1e-9)) + 1
    return -1 + grid_step * np.arange(n)


def surface_slices(n_axes, n_points, max_grid_points=DEFAULT_MAX_GRID_POINTS):
    """Which axes each grid spans: one full grid if it fits the budget, else all 2-D slices."""
    if n_axes < 1:
        raise ValueError('the surface needs at least one mutable axis')
    if n_points ** n_axes <= max_grid_points or n_axes <= 2:
        return [tuple(range(n_axes))]
    return list(itertools.combinations(range(n_axes), 2))


def surface_points(n_axes, grid_step=DEFAULT_GRID_STEP,
                   max_grid_points=DEFAULT_MAX_GRID_POINTS) -> int:
    """Count the model evaluations a surface over ``n_axes`` axes at ``grid_step`` takes."""
    if not (0 < grid_step <= 2):
        raise ValueError(f'grid_step must be in (0, 2] normalised units, got {grid_step!r}')
    n = int(math.floor(2 / grid_step + 1e-9)) + 1
    slices = surface_slices(n_axes, n, max_grid_points)
    return sum(n ** len(spanned) for spanned in slices)


def _check_size(n_axes, grid_step, max_grid_points, max_surface_points):
    if max_surface_points is None:
        return
    points = surface_points(n_axes, grid_step, max_grid_points)
    if points > max_surface_points:
        raise SurfaceTooLarge(
            f'a quality surface over {n_axes} axes at grid_step {grid_step!r} has {points} '
            f'points, more than the limit of {max_surface_points}; use a coarser grid_step')


def sample_surface(predict, lo, hi, mutable, reference, grid_step=DEFAULT_GRID_STEP,
                   max_grid_points=DEFAULT_MAX_GRID_POINTS, max_surface_points=None):
    """
    Evaluate the model on grids over the mutable axes, other genes held at ``reference``.

    Returns ``(grids, sampling)``: a list of arrays, one per slice, each with
    one dimension per axis it spans, and a sentence describing the design.
    Raises SurfaceTooLarge, before evaluating anything, when the surface would have more
    than ``max_surface_points`` points (None: no limit).
    """
    lo, hi = check_bounds(lo, hi)
    axes = _mutable_axes(mutable, lo.size)
    reference = check_genes(reference, lo, hi, name='reference')
    if reference.shape[0] != 1:
        raise ValueError(f'reference must be one gene sequence, got {reference.shape[0]}')
    coordinates = grid_axis(grid_step)
    _check_size(len(axes), grid_step, max_grid_points, max_surface_points)
    slices = surface_slices(len(axes), coordinates.size, max_grid_points)
    grids = []
    for spanned in slices:
        genes_axes = axes[list(spanned)]
        mesh = np.meshgrid(*[coordinates] * len(spanned), indexing='ij')
        unit = np.stack([m.ravel() for m in mesh], axis=1)
        genes = np.repeat(reference, unit.shape[0], axis=0)
        genes[:, genes_axes] = from_unit(unit, lo[genes_axes], hi[genes_axes])
        values = np.asarray(predict(genes), dtype=float).reshape(mesh[0].shape)
        grids.append(values)
    n = coordinates.size
    if len(slices) == 1:
        sampling = (f'full grid over {len(axes)} axes, {n} points per axis '
                    f'({n ** len(axes)} points)')
    else:
        sampling = (f'all {len(slices)} 2-D slices through the reference over {len(axes)} '
                    f'axes, {n}x{n} points each ({len(slices) * n * n} points)')
    return grids, sampling


def assess_quality(predict, samples: TrainingSet, lo, hi, mutable, reference,
                   grid_step=DEFAULT_GRID_STEP, half_width=DEFAULT_HALF_WIDTH,
                   max_grid_points=DEFAULT_MAX_GRID_POINTS,
                   max_surface_points=None) -> ModelQuality:
    """
    Compute Eqs. (4)-(11) for a model ``predict(genes) -> performance``.

    ``samples`` are the training sequences with their per-sequence mean and
    standard deviation (from :func:`masl_ros.learning.dataset.group_repeats`);
    ``mutable`` is a boolean mask or index list of the gene elements the
    surface spans; ``reference`` (e.g. the current best parent) supplies
    every other gene. A surface of more than ``max_surface_points`` points raises
    SurfaceTooLarge before the model is evaluated at all.
    """
    lo, hi = check_bounds(lo, hi)
    _check_size(len(_mutable_axes(mutable, lo.size)), grid_step, max_grid_points,
                max_surface_points)
    X = check_genes(samples.genes, lo, hi, name='samples.genes')
    if not (np.shape(samples.std) == np.shape(samples.mean) == (X.shape[0],)):
        raise ValueError(f'samples.mean and samples.std need one value per sequence '
                         f'({X.shape[0]}), got shapes {np.shape(samples.mean)} and '
                         f'{np.shape(samples.std)}')
    e_fit = fit_error(np.asarray(predict(X), dtype=float), samples.mean)  # Eq. (4)
    sigma_n = natural_variance(samples.std)  # Eq. (5)
    grids, sampling = sample_surface(predict, lo, hi, mutable, reference, grid_step,
                                     max_grid_points, max_surface_points)
    delta = potential_improvement(np.concatenate([g.ravel() for g in grids]))  # Eq. (7)
    e_s = smoothness_error(grids, half_width)  # Eq. (9)
    f, h, phi = (fitness(e_fit, sigma_n), horizontal_score(delta, sigma_n),  # (6), (8)
                 frequency_score(sigma_n, e_s))  # Eq. (10)
    return ModelQuality(
        fit_error=e_fit, natural_variance=sigma_n, fitness=f, potential_improvement=delta,
        horizontal_score=h, smoothness_error=e_s, frequency_score=phi,
        quality=f * h * phi,  # Eq. (11)
        n_samples=samples.n_attempts, n_sequences=X.shape[0],
        n_repeated_sequences=int(np.sum(~np.isnan(samples.std))),
        n_surface_points=sum(g.size for g in grids),
        mutable_axes=tuple(int(a) for a in _mutable_axes(mutable, lo.size)),
        grid_step=float(grid_step), half_width=half_width, sampling=sampling)


def _mutable_axes(mutable, n_genes):
    mutable = np.asarray(mutable)
    if mutable.size == 0:
        raise ValueError('the surface needs at least one mutable axis; none given')
    if mutable.dtype == bool:
        if mutable.shape != (n_genes,):
            raise ValueError(f'a boolean mutable mask must have {n_genes} elements, '
                             f'got shape {mutable.shape}')
        axes = np.flatnonzero(mutable)
    elif np.issubdtype(mutable.dtype, np.integer):
        axes = mutable.ravel()
        if axes.size != np.unique(axes).size or np.any((axes < 0) | (axes >= n_genes)):
            raise ValueError(f'mutable indices must be distinct and in [0, {n_genes}), '
                             f'got {mutable.tolist()}')
        axes = np.sort(axes)
    else:
        raise ValueError(f'mutable must be a boolean mask or integer indices, got {mutable!r}')
    if axes.size == 0:
        raise ValueError('the surface needs at least one mutable axis; the mask is all False')
    return axes
