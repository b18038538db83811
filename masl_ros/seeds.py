"""
Every random stream of a run, named by its spawn key, so no two streams share a seed.

A stream is ``numpy.random.SeedSequence(root, spawn_key=(STREAM, ...))`` with the run's seed
(or a bank's root) as root; the key's first element names the stream, the rest index it.
A new stream takes the next free number here, never one in use.
"""

import numpy as np

CLAN = 0              # (0, generation, clan): the clan GA's draws of a clan-generation
ATTEMPT = 1           # (1, generation, clan, member, repeat): an attempt's start offsets
HELD_OUT = 2          # (2, i): the held-out bank, drawn by no search and no verification
VERIFY = 3            # (3, generation, repeat): verification offsets, common to candidates
RANDOM_SEARCH = 4     # (4, generation): random search's candidates
TPE = 5               # (5,): Optuna's TPE sampler
CMA = 6               # (6, clan): one CMA-ES per clan
# The pairs study draws under a root of its own (its --seed, not a run's), with keys of
# its own (masl_ros.studies.pairs_model).


def sequence(root: int, *key) -> np.random.SeedSequence:
    """Return the seed sequence of stream ``key`` under ``root``."""
    return np.random.SeedSequence(root, spawn_key=key)


def generator(root: int, *key) -> np.random.Generator:
    """Return a generator drawing stream ``key`` under ``root``."""
    return np.random.default_rng(sequence(root, *key))


def seed32(root: int, *key) -> int:
    """Return one uint32 seed of stream ``key`` under ``root`` (a start offset, a sampler)."""
    return int(sequence(root, *key).generate_state(1)[0])
