"""Model quality, Eqs. (4)-(11): hand-computed values and behaviour on analytic surfaces."""

import math

import numpy as np
import pytest

from masl_ros.learning import quality
from masl_ros.learning.dataset import group_repeats, TrainingSet
from masl_ros.learning.network import from_unit, PerformanceModel, to_unit

SIGMA = 0.5  # trial scatter of the analytic tasks
LO = np.array([0.0, 0.0, 0.0, 1.0])
HI = np.array([1.0, 2.0, 4.0, 1.0])  # element 3 constant
MUTABLE = [0, 1]
REFERENCE = from_unit(np.zeros(4), LO, HI)


def surface(f):
    """Make a model ``predict(genes)`` whose output is ``f(u)`` of the normalised genes ``u``."""
    return lambda genes: f(to_unit(np.asarray(genes, dtype=float), LO, HI))


def smooth(u):
    return 3.0 * np.sin(u[:, 0]) + 2.0 * u[:, 1]


def noisy_trials(f, seed, n_sequences=60, repeats=5):
    """Repeated trials of ``f`` with Gaussian scatter SIGMA, grouped per sequence."""
    rng = np.random.default_rng(seed)
    genes = from_unit(rng.uniform(-1, 1, (n_sequences, 4)), LO, HI)
    genes = np.repeat(genes, repeats, axis=0)
    performance = f(to_unit(genes, LO, HI)) + rng.normal(0.0, SIGMA, len(genes))
    return group_repeats(genes, performance)


def assess(f, samples, mutable=MUTABLE, **kwargs):
    return quality.assess_quality(surface(f), samples, LO, HI, mutable, REFERENCE, **kwargs)


# Each equation against a value worked out by hand.

def test_fit_error_is_the_rms_prediction_error():
    # errors 0, 0, -2: sqrt(4 / 3)
    assert quality.fit_error([1.0, 2.0, 3.0], [1.0, 2.0, 5.0]) == pytest.approx(math.sqrt(4 / 3))


def test_natural_variance_is_the_rms_deviation_of_sequences_with_repeats():
    # sqrt((0.3^2 + 0.4^2) / 2); the single-repeat nan is skipped
    assert quality.natural_variance([0.3, 0.4, np.nan]) == pytest.approx(math.sqrt(0.125))


def test_fitness_is_one_half_when_the_error_is_ln3_natural_variances():
    # 2 / (1 + exp(ln 3)) = 2 / 4
    assert quality.fitness(math.log(3) * 2.0, 2.0) == pytest.approx(0.5)
    assert quality.fitness(0.0, 2.0) == 1.0


def test_potential_improvement_is_the_surface_range():
    assert quality.potential_improvement([[1.0, 4.0], [-2.0, 0.5]]) == 6.0


def test_horizontal_score_is_one_half_when_the_range_is_ln3_natural_variances():
    # 1 - 2 / (1 + exp(ln 3)) = 1 / 2
    assert quality.horizontal_score(math.log(3) * 2.0, 2.0) == pytest.approx(0.5)
    assert quality.horizontal_score(0.0, 2.0) == 0.0


def test_running_average_in_one_dimension_shrinks_its_window_at_the_edges():
    # ends keep their value (window 1); inside: (1+2+3)/3, (2+3+4)/3, (3+4+10)/3
    smoothed = quality.running_average(np.array([1.0, 2.0, 3.0, 4.0, 10.0]), half_width=1)
    np.testing.assert_allclose(smoothed, [1.0, 2.0, 3.0, 17 / 3, 10.0])


def test_running_average_in_two_dimensions_is_the_box_mean():
    spike = np.zeros((3, 3))
    spike[1, 1] = 9.0
    # only the centre has a full 3x3 window: its mean is 9 / 9 = 1; all other windows
    # are 1 sample wide along an edge axis and miss the spike
    expected = np.zeros((3, 3))
    expected[1, 1] = 1.0
    np.testing.assert_allclose(quality.running_average(spike, half_width=1), expected)
    # residual 8 at one of 9 points: sqrt(64 / 9)
    assert quality.smoothness_error([spike], half_width=1) == pytest.approx(8 / 3)


def test_running_average_of_half_width_two():
    # centre of 5: (1+2+3+4+10)/5 = 4; its neighbours only fit a window of 3
    smoothed = quality.running_average(np.array([1.0, 2.0, 3.0, 4.0, 10.0]), half_width=2)
    np.testing.assert_allclose(smoothed, [1.0, 2.0, 4.0, 17 / 3, 10.0])


def test_a_plane_passes_the_running_average_unchanged():
    u0, u1 = np.meshgrid(np.linspace(-1, 1, 7), np.linspace(-1, 1, 5), indexing='ij')
    plane = 3.0 * u0 - 2.0 * u1 + 0.5 * u0 * u1 + 1.0
    np.testing.assert_allclose(quality.running_average(plane, 2), plane, atol=1e-12)


def test_frequency_score_is_one_half_when_the_natural_variance_is_ln3_smoothness_errors():
    # 1 - 2 / (1 + exp(ln 3)) = 1 / 2
    assert quality.frequency_score(math.log(3) * 0.2, 0.2) == pytest.approx(0.5)


def test_every_component_of_a_small_one_axis_case_matches_the_hand_calculation():
    lo, hi = np.array([0.0]), np.array([4.0])
    samples = TrainingSet(genes=np.array([[1.0], [3.0]]), mean=np.array([1.5, 8.0]),
                          std=np.array([0.5, 0.5]), count=np.array([2, 2]), ddof=1)
    result = quality.assess_quality(lambda g: g[:, 0] ** 2, samples, lo, hi, [0],
                                    reference=[2.0], grid_step=0.5, half_width=1)
    # predictions 1, 9 against means 1.5, 8
    e_fit = math.sqrt((0.5 ** 2 + 1.0 ** 2) / 2)
    sigma_n = 0.5
    # surface at genes 0, 1, 2, 3, 4: 0, 1, 4, 9, 16; low-passed 0, 5/3, 14/3, 29/3, 16
    delta = 16.0
    e_s = math.sqrt(3 * (2 / 3) ** 2 / 5)
    fitness = 2 / (1 + math.exp(e_fit / sigma_n))
    horizontal = 1 - 2 / (1 + math.exp(delta / sigma_n))
    frequency = 1 - 2 / (1 + math.exp(sigma_n / e_s))
    assert result.fit_error == pytest.approx(e_fit)
    assert result.natural_variance == pytest.approx(sigma_n)
    assert result.fitness == pytest.approx(fitness)
    assert result.potential_improvement == pytest.approx(delta)
    assert result.horizontal_score == pytest.approx(horizontal)
    assert result.smoothness_error == pytest.approx(e_s)
    assert result.frequency_score == pytest.approx(frequency)
    assert result.quality == pytest.approx(fitness * horizontal * frequency)
    assert (result.n_samples, result.n_sequences, result.n_surface_points) == (4, 2, 5)
    assert result.mutable_axes == (0,)
    assert (result.grid_step, result.half_width) == (0.5, 1)


# Limits, where a ratio has a zero denominator or would overflow exp.

def test_limits_at_zero_natural_variance_or_smoothness_error():
    assert quality.fitness(0.0, 0.0) == 1.0  # no error, no scatter: perfect
    assert quality.fitness(0.1, 0.0) == 0.0  # any error on noiseless data: vetoed
    assert quality.horizontal_score(0.0, 0.0) == 0.0  # flat stays flat
    assert quality.horizontal_score(0.1, 0.0) == 1.0
    assert quality.frequency_score(0.5, 0.0) == 1.0  # no roughness: smooth
    assert quality.frequency_score(0.0, 0.0) == 1.0
    assert quality.frequency_score(0.0, 0.1) == 0.0


def test_huge_ratios_saturate_without_overflow():
    with np.errstate(all='raise'):
        assert quality.fitness(1e6, 1e-6) == 0.0
        assert quality.horizontal_score(1e6, 1e-6) == 1.0
        assert quality.frequency_score(1e-6, 1e6) == pytest.approx(5e-13)


# Behaviour on analytic surfaces.

def test_a_model_within_the_trial_scatter_has_fitness_above_one_half():
    result = assess(smooth, noisy_trials(smooth, seed=0))
    assert result.fit_error < result.natural_variance
    assert result.fitness > 0.5


def test_a_perfect_model_has_fitness_one():
    genes = from_unit(np.random.default_rng(1).uniform(-1, 1, (30, 4)), LO, HI)
    truth = smooth(to_unit(genes, LO, HI))
    performance = np.concatenate([truth - SIGMA, truth + SIGMA])  # two repeats, mean = truth
    samples = group_repeats(np.concatenate([genes, genes]), performance)
    assert assess(smooth, samples).fitness == 1.0


def test_a_flat_surface_has_horizontal_score_zero():
    samples = noisy_trials(smooth, seed=2)
    assert assess(lambda u: np.full(len(u), 1.7), samples).horizontal_score == 0.0
    assert assess(lambda u: 1e-3 * SIGMA * u[:, 0], samples).horizontal_score < 0.01


def test_a_steep_smooth_surface_has_horizontal_and_frequency_scores_near_one():
    def steep(u):
        return 10 * SIGMA * (np.sin(u[:, 0]) + u[:, 1])
    result = assess(steep, noisy_trials(steep, seed=3))
    assert result.horizontal_score > 0.9999
    assert result.frequency_score > 0.99


def test_high_frequency_ripple_has_low_frequency_score():
    def rough(u):  # a checkerboard at the grid's own spacing on top of the smooth task
        ripple = np.cos(np.pi * u[:, 0] / 0.1) * np.cos(np.pi * u[:, 1] / 0.1)
        return smooth(u) + 3 * SIGMA * ripple
    samples = noisy_trials(smooth, seed=4)
    assert assess(rough, samples).frequency_score < 0.3
    assert assess(smooth, samples).frequency_score > 0.9


def test_quality_is_the_product_of_the_three_scores():
    result = assess(smooth, noisy_trials(smooth, seed=5))
    assert result.quality == pytest.approx(
        result.fitness * result.horizontal_score * result.frequency_score)
    assert 0 < result.quality < 1


def test_of_two_models_of_one_task_the_better_fit_scores_higher():
    samples = noisy_trials(smooth, seed=6)
    good = assess(smooth, samples)
    worse = assess(lambda u: smooth(u) + 3 * SIGMA * np.sin(3 * u[:, 0]), samples)
    assert good.fitness > worse.fitness
    assert good.quality > worse.quality


# Sampling the surface.

def test_grid_axis_runs_from_minus_one_in_steps_of_h():
    np.testing.assert_allclose(quality.grid_axis(0.5), [-1.0, -0.5, 0.0, 0.5, 1.0])
    assert quality.grid_axis(0.1).size == 21
    np.testing.assert_allclose(quality.grid_axis(0.3)[-1], 0.8)


def test_the_surface_varies_mutable_genes_and_holds_the_rest_at_the_reference():
    seen = []

    def record(genes):
        seen.append(genes.copy())
        return genes[:, 1]
    reference = np.array([0.25, 1.5, 3.0, 1.0])
    grids, sampling = quality.sample_surface(record, LO, HI, [1], reference, grid_step=0.5)
    np.testing.assert_allclose(grids[0], [0.0, 0.5, 1.0, 1.5, 2.0])
    np.testing.assert_array_equal(seen[0][:, [0, 2, 3]], np.tile([0.25, 3.0, 1.0], (5, 1)))
    assert sampling == 'full grid over 1 axes, 5 points per axis (5 points)'


def test_up_to_three_axes_form_one_full_grid():
    lo, hi = np.zeros(5), np.ones(5)
    grids, sampling = quality.sample_surface(
        lambda g: g.sum(axis=1), lo, hi, [0, 2, 4], np.full(5, 0.5))
    assert [g.shape for g in grids] == [(21, 21, 21)]
    assert sampling.startswith('full grid over 3 axes')


def test_four_axes_are_sampled_as_all_two_dimensional_slices_through_the_reference():
    lo, hi = np.zeros(5), np.ones(5)
    samples = TrainingSet(genes=np.full((1, 5), 0.5), mean=np.array([0.0]),
                          std=np.array([1.0]), count=np.array([5]), ddof=1)
    result = quality.assess_quality(lambda g: g[:, :4].sum(axis=1) - 2.0, samples, lo, hi,
                                    [0, 1, 2, 3], np.full(5, 0.5))
    assert result.n_surface_points == 6 * 21 * 21
    assert result.sampling.startswith('all 6 2-D slices')
    # each slice moves two genes over [0, 1] from the reference 0.5: range 2 over the union
    assert result.potential_improvement == pytest.approx(2.0)
    assert result.smoothness_error == pytest.approx(0.0, abs=1e-12)  # a plane in every slice


def test_a_mutable_mask_selects_the_same_axes_as_indices():
    samples = noisy_trials(smooth, seed=7)
    by_mask = assess(smooth, samples, mutable=np.array([True, True, False, False]))
    assert by_mask == assess(smooth, samples, mutable=[1, 0])


@pytest.mark.parametrize('mutable, message', [
    ([], 'at least one mutable axis'),
    (np.zeros(4, dtype=bool), 'all False'),
    (np.ones(3, dtype=bool), '4 elements'),
    ([0, 4], 'in \\[0, 4\\)'),
    ([1, 1], 'distinct'),
    ([0.5], 'boolean mask or integer'),
])
def test_bad_mutable_axes_are_named(mutable, message):
    with pytest.raises(ValueError, match=message):
        quality.sample_surface(surface(smooth), LO, HI, mutable, REFERENCE)


def test_bad_sampling_settings_are_named():
    with pytest.raises(ValueError, match='grid_step'):
        quality.grid_axis(0.0)
    with pytest.raises(ValueError, match='half_width'):
        quality.running_average(np.zeros(5), half_width=0)
    with pytest.raises(ValueError, match='reference must have 4 genes'):
        quality.sample_surface(surface(smooth), LO, HI, [0], REFERENCE[:3])


def test_natural_variance_without_any_repeated_sequence_is_refused():
    with pytest.raises(ValueError, match='at least one sequence'):
        quality.natural_variance([np.nan, np.nan])


@pytest.mark.filterwarnings('ignore::sklearn.exceptions.ConvergenceWarning')
def test_a_trained_network_scores_higher_than_one_stopped_after_two_epochs():
    samples = noisy_trials(smooth, seed=8)

    def network(max_epochs):
        model = PerformanceModel(LO, HI, hidden_layer_sizes=(10,), max_epochs=max_epochs,
                                 random_state=0)
        return model.fit(samples.genes, samples.mean)
    trained = quality.assess_quality(network(5000).predict, samples, LO, HI, MUTABLE, REFERENCE)
    stopped = quality.assess_quality(network(2).predict, samples, LO, HI, MUTABLE, REFERENCE)
    assert trained.fitness > 0.5
    assert trained.quality > stopped.quality


def test_the_size_of_a_surface_is_known_before_anything_is_evaluated():
    assert quality.surface_points(1, grid_step=0.5) == 5
    assert quality.surface_points(2, grid_step=0.1) == 21 ** 2
    assert quality.surface_points(4, grid_step=0.1) == 6 * 21 ** 2  # six 2-D slices
    assert quality.surface_points(2, grid_step=0.0001) == 20001 ** 2


def test_a_surface_beyond_the_limit_is_refused_before_the_model_is_called():
    calls = []

    def predict(genes):
        calls.append(len(genes))
        return np.zeros(len(genes))

    with pytest.raises(quality.SurfaceTooLarge) as error:
        quality.sample_surface(predict, LO, HI, [0, 1], REFERENCE, grid_step=0.0001,
                               max_surface_points=1_000_000)
    assert '400040001 points' in str(error.value) and '1000000' in str(error.value)
    assert calls == []
    grids, _ = quality.sample_surface(predict, LO, HI, [0, 1], REFERENCE, grid_step=0.5,
                                      max_surface_points=25)
    assert grids[0].shape == (5, 5)
