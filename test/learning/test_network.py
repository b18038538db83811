"""The assistive model: normalisation, estimator contract, reproducibility, fit, errors."""

import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from masl_ros.learning.network import from_unit, PerformanceModel, to_unit

LO = np.array([0.0, -1.0, 5.0, 100.0])
HI = np.array([10.0, 1.0, 5.0, 300.0])  # element 2 is constant


def smooth_task(n, rng):
    """Genes inside LO/HI and a smooth performance in seconds-like units."""
    unit = rng.uniform(-1, 1, (n, LO.size))
    genes = from_unit(unit, LO, HI)
    time_s = 40.0 + 10.0 * np.sin(2.0 * unit[:, 0]) + 5.0 * unit[:, 1] ** 2 - 3.0 * unit[:, 3]
    return genes, time_s


def small_model(**kwargs):
    return PerformanceModel(LO, HI, hidden_layer_sizes=(10,), max_epochs=500, **kwargs)


def test_genes_map_to_minus_one_one_by_their_bounds():
    genes = np.array([[0.0, 0.0, 5.0, 300.0], [10.0, -1.0, 5.0, 200.0]])
    np.testing.assert_allclose(to_unit(genes, LO, HI), [[-1, 0, 0, 1], [1, -1, 0, 0]])


def test_a_constant_element_maps_to_zero_without_dividing_by_zero():
    with np.errstate(all='raise'):
        unit = to_unit(np.array([[3.0, 0.5, 5.0, 150.0]]), LO, HI)
    assert unit[0, 2] == 0.0


def test_unit_coordinates_map_back_to_genes():
    genes = np.array([[2.5, 0.25, 5.0, 120.0]])
    np.testing.assert_allclose(from_unit(to_unit(genes, LO, HI), LO, HI), genes)


def test_init_only_stores_its_arguments():
    model = small_model(random_state=3)
    assert model.get_params()['random_state'] == 3
    assert model.get_params()['hidden_layer_sizes'] == (10,)
    assert not hasattr(model, 'mlp_')
    assert clone(model).get_params()['max_epochs'] == 500


def test_fit_returns_self_and_sets_learned_attributes():
    genes, time_s = smooth_task(100, np.random.default_rng(0))
    model = small_model(random_state=0)
    assert model.fit(genes, time_s) is model
    assert model.n_features_in_ == 4
    assert model.target_center_ == pytest.approx((time_s.max() + time_s.min()) / 2)
    assert model.target_half_range_ == pytest.approx((time_s.max() - time_s.min()) / 2)
    assert 0 < model.n_iter_ <= 500
    assert model.loss_ >= 0


def test_a_fit_stopped_by_the_epoch_cap_says_so_without_a_warning():
    genes, time_s = smooth_task(100, np.random.default_rng(0))
    with warnings.catch_warnings():
        warnings.simplefilter('error')   # any warning that escapes fails the test
        capped = PerformanceModel(LO, HI, hidden_layer_sizes=(10,), max_epochs=2,
                                  random_state=0).fit(genes, time_s)
    assert capped.converged_ is False
    assert small_model(random_state=0).fit(genes, time_s).converged_ in (True, False)


def test_predicting_before_fitting_is_refused():
    with pytest.raises(NotFittedError):
        small_model().predict(np.zeros((1, 4)) + LO)


def test_same_seed_gives_same_predictions():
    genes, time_s = smooth_task(100, np.random.default_rng(1))
    first = small_model(random_state=7).fit(genes, time_s).predict(genes)
    again = small_model(random_state=7).fit(genes, time_s).predict(genes)
    other = small_model(random_state=8).fit(genes, time_s).predict(genes)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)


def test_a_generator_seeded_alike_gives_same_predictions():
    genes, time_s = smooth_task(100, np.random.default_rng(1))
    first = small_model(random_state=np.random.default_rng(5)).fit(genes, time_s)
    again = small_model(random_state=np.random.default_rng(5)).fit(genes, time_s)
    np.testing.assert_array_equal(first.predict(genes), again.predict(genes))


def test_fits_a_smooth_function_of_several_genes_well():
    rng = np.random.default_rng(2)
    genes, time_s = smooth_task(400, rng)
    held_out, held_out_time_s = smooth_task(200, rng)
    model = PerformanceModel(LO, HI, random_state=0).fit(genes, time_s)
    assert model.score(held_out, held_out_time_s) > 0.99  # R^2, in the target's units


def test_a_constant_target_is_predicted_exactly():
    genes, _ = smooth_task(50, np.random.default_rng(3))
    model = small_model(random_state=0).fit(genes, np.full(50, 0.25))
    np.testing.assert_array_equal(model.predict(genes), 0.25)


def test_sample_weight_weights_the_repeats():
    genes = np.tile(from_unit(np.zeros((1, 4)), LO, HI), (2, 1))
    model = small_model(random_state=0).fit(genes, [0.0, 1.0], sample_weight=[1.0, 3.0])
    assert model.predict(genes[:1])[0] == pytest.approx(0.75, abs=0.02)


@pytest.mark.parametrize('genes, message', [
    (np.zeros((3, 5)), '4 genes per sequence'),
    (np.array([[1.0, 0.0, 5.0, np.nan]]), 'finite'),
    (np.array([[11.0, 0.0, 5.0, 150.0]]), 'row 0 element 0 is 11.0, allowed'),
    (np.array([[1.0, 0.0, 5.5, 150.0]]), 'element 2'),
])
def test_bad_genes_are_named_in_fit_and_predict(genes, message):
    good, time_s = smooth_task(20, np.random.default_rng(4))
    with pytest.raises(ValueError, match=message):
        small_model().fit(genes, np.zeros(len(genes)))
    model = small_model(random_state=0).fit(good, time_s)
    with pytest.raises(ValueError, match=message):
        model.predict(genes)


def test_no_candidates_give_no_predictions_but_no_samples_cannot_be_fitted():
    genes, time_s = smooth_task(20, np.random.default_rng(4))
    model = small_model(random_state=0).fit(genes, time_s)
    assert model.predict(np.empty((0, 4))).shape == (0,)
    with pytest.raises(ValueError, match='at least one gene sequence'):
        small_model().fit(np.empty((0, 4)), np.empty(0))


def test_bad_targets_are_named():
    genes, time_s = smooth_task(20, np.random.default_rng(4))
    with pytest.raises(ValueError, match='one value per row'):
        small_model().fit(genes, time_s[:-1])
    time_s[3] = np.nan
    with pytest.raises(ValueError, match='y must be finite'):
        small_model().fit(genes, time_s)


def test_bounds_with_lo_above_hi_are_refused():
    with pytest.raises(ValueError, match='lo <= hi; violated at elements \\[1\\]'):
        PerformanceModel([0.0, 2.0], [1.0, 1.0]).fit([[0.5, 1.0]], [0.0])


def test_a_random_state_of_another_type_is_refused():
    genes, time_s = smooth_task(20, np.random.default_rng(4))
    with pytest.raises(TypeError, match='random_state'):
        small_model(random_state=np.random.RandomState(0)).fit(genes, time_s)


def test_grid_edges_map_back_exactly_inside_the_bounds():
    lo, hi = np.array([0.005, 0.002]), np.array([0.04, 0.012])
    genes = from_unit(np.array([[-1.0, -1.0], [1.0, 1.0]]), lo, hi)
    assert np.all(genes >= lo) and np.all(genes <= hi)
    np.testing.assert_array_equal(genes, [lo, hi])
