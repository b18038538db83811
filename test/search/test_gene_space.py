"""Gene space and GA config: Eq. (1) mutation and validation naming every problem."""

import numpy as np
import pytest

from masl_ros.search.gene_space import ConfigError, GAConfig, GeneSpace


def valid(**overrides):
    values = {'lo': [0.0, -1.0, 2.0], 'hi': [1.0, 1.0, 2.0], 'mutable': [True, True, False],
              'sigma0': [0.2, 0.5, 0.0], 'grandparent': [0.5, 0.0, 2.0],
              'n_clans': 2, 'n_children': 3, 'n_repeats': 2, 'n_generations': 2}
    values.update(overrides)
    return values


def test_mutation_stays_in_bounds_and_touches_only_mutable_elements():
    space = GeneSpace(lo=[0.0, -1.0, 2.0], hi=[1.0, 1.0, 3.0], mutable=[True, False, True])
    parent = np.array([0.9, 0.25, 2.1])
    children = space.mutate(parent, [5.0, 5.0, 5.0], 500, np.random.default_rng(0))
    assert children.shape == (500, 3)
    assert np.all(children >= space.lo) and np.all(children <= space.hi)
    np.testing.assert_array_equal(children[:, 1], 0.25)
    assert np.ptp(children[:, 0]) > 0 and np.ptp(children[:, 2]) > 0


def test_mutation_clips_to_the_bound_it_crossed():
    space = GeneSpace(lo=[0.0], hi=[1.0], mutable=[True])
    children = space.mutate([0.5], [1e9], 200, np.random.default_rng(1))
    assert set(np.unique(children)) <= {0.0, 1.0}
    assert {0.0, 1.0} <= set(np.unique(children))


def test_mutation_follows_eq1_spread():
    space = GeneSpace(lo=[-100.0], hi=[100.0], mutable=[True])
    children = space.mutate([3.0], [0.5], 20000, np.random.default_rng(2))
    assert children.mean() == pytest.approx(3.0, abs=0.02)
    assert children.std() == pytest.approx(0.5, rel=0.03)


def test_valid_config_counts_the_papers_attempts():
    config = GAConfig(**valid(n_clans=4, n_children=10, n_repeats=5, n_generations=20))
    assert config.n_attempts == 4400


def test_config_round_trips_through_a_dict():
    config = GAConfig(**valid(seed=7, lambda_f=0.9))
    again = GAConfig.from_dict(config.to_dict())
    assert again.to_dict() == config.to_dict()


def test_every_problem_is_named_at_once():
    with pytest.raises(ConfigError) as error:
        GAConfig(lo=[0.0, 1.0, 0.0], hi=[1.0, 0.5, 1.0], mutable=[True, True, True],
                 sigma0=[2.0, 0.1, 0.1], grandparent=[0.5, 0.7, 1.5], n_clans=0)
    problems = error.value.problems
    assert len(problems) == 4
    text = str(error.value)
    assert 'element 1: lo 1.0 > hi 0.5' in text
    assert 'sigma0 of mutable element 0 is 2.0, larger than its range 1.0' in text
    assert 'grandparent element 2 is 1.5, outside its bounds [0.0, 1.0]' in text
    assert 'n_clans must be an integer >= 1, got 0' in text


def test_wrong_lengths_are_named():
    with pytest.raises(ConfigError) as error:
        GAConfig(**valid(mutable=[True, False], sigma0=[0.1] * 4))
    text = str(error.value)
    assert 'mutable has 2 elements, expected 3' in text
    assert 'sigma0 has 4 elements, expected 3' in text


def test_non_finite_values_are_named():
    with pytest.raises(ConfigError, match=r'hi must be finite, non-finite at element\(s\) \[1\]'):
        GAConfig(**valid(hi=[1.0, float('inf'), 2.0]))


@pytest.mark.parametrize('name, value, message', [
    ('n_children', 0, 'n_children must be an integer >= 1'),
    ('n_repeats', 2.5, 'n_repeats must be an integer >= 1'),
    ('lambda_f', 1.2, 'lambda_f must be in (0, 1]'),
    ('lambda_s', 0.0, 'lambda_s must be a finite number > 0'),
    ('beta', -0.1, 'beta must be in [0, 1]'),
    ('seed', -1, 'seed must be an integer >= 0'),
])
def test_each_bad_number_is_named(name, value, message):
    with pytest.raises(ConfigError) as error:
        GAConfig(**valid(**{name: value}))
    assert message in str(error.value)


def test_sigma_of_an_immutable_element_is_not_checked_against_its_range():
    config = GAConfig(**valid(sigma0=[0.2, 0.5, 3.0]))
    assert config.sigma0[2] == 3.0


def test_unknown_keys_in_a_dict_are_refused():
    with pytest.raises(ConfigError, match='unknown GA parameter'):
        GAConfig.from_dict(dict(valid(), n_clan=3))


def test_ga_driver_parameters_build_the_same_config_with_the_bounds_renamed():
    values = valid(n_clans=3)
    parameters = {key: value for key, value in values.items() if key not in ('lo', 'hi')}
    parameters.update(gene_lo=values['lo'], gene_hi=values['hi'], run_id='node only',
                      assist='none')
    assert GAConfig.from_parameters(parameters).to_dict() == GAConfig(**values).to_dict()


def test_gene_space_refuses_inverted_bounds():
    with pytest.raises(ConfigError, match='lo 2.0 > hi 1.0'):
        GeneSpace(lo=[2.0], hi=[1.0], mutable=[True])
