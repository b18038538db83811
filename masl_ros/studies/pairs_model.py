"""
The pairs study's pieces: the spiral's gene pairs, their samples, networks and GA runs.

One spiral stage at a fixed 5 N; a pair of the spiral's speed, radius and turns is mutable,
the third locked at the grandparent's value (paper Fig. 13-14, Table IV).
"""

import csv
import os
import tempfile

import numpy as np

from masl_ros.genes import Primitive, stage_bounds
from masl_ros.learning.dataset import group_repeats
from masl_ros.learning.network import PerformanceModel
from masl_ros.learning.quality import assess_quality, COUNT_FIELDS, EQUATION_FIELDS
from masl_ros.runs.runner import run
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.plots import best_clan_time_s
from masl_ros.search.scoring import Scoring
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore
from masl_ros.tasks.presets import (VALVE_BODY_EVOLVED, valve_body_reference_genes,
                                    VALVE_BODY_SIGMA0)

PAIRS = {'speed_vs_radius': ('speed_m_s', 'radius_m'),
         'speed_vs_turns': ('speed_m_s', 'turns'),
         'radius_vs_turns': ('radius_m', 'turns')}
# GA and sampling bounds, inside the validator's ranges (docs/genes.md); the grandparent
# (0.02 m/s, 0.006 m, 6 turns) lies inside each.
SEARCH_BOUNDS = {'speed_m_s': (0.005, 0.04), 'radius_m': (0.002, 0.012), 'turns': (1.0, 12.0)}
SCORING = Scoring(beta=1.0, t_max_s=10.0, f_max_n=50.0)
HIDDEN_LAYER_SIZES = (20, 10)
MAX_EPOCHS = 5000
GRID_STEP = 0.1
HALF_WIDTH = 1
MODEL_SEEDS = 5  # further network initialisations: how much of Q is the initialisation
SAMPLE_COLUMNS = ('sample', 'repeat', 'seed', 'first', 'second', 'outcome', 'time_s',
                  'mean_force_n', 'score')
QUALITY_FIELDS = EQUATION_FIELDS + COUNT_FIELDS + ('n_repeated_sequences', 'sampling')


def search_space():
    """Return ``(lo, hi)`` of the one-stage spiral with the study's search bounds."""
    lo, hi = stage_bounds(Primitive.SPIRAL_SEARCH)
    for name, (low, high) in SEARCH_BOUNDS.items():
        lo[VALVE_BODY_EVOLVED[name]], hi[VALVE_BODY_EVOLVED[name]] = low, high
    return lo, hi


def pair_axes(pair: str) -> list:
    """Return the gene indices of a pair, in the pair's order (x axis first)."""
    return [VALVE_BODY_EVOLVED[name] for name in PAIRS[pair]]


def pair_mask(pair: str) -> np.ndarray:
    """Return the mutable mask of a pair: only its two genes."""
    mask = np.zeros(len(valve_body_reference_genes()), dtype=bool)
    mask[pair_axes(pair)] = True
    return mask


def spawned_seeds(root: int, key: tuple, n: int) -> np.ndarray:
    """Return ``n`` uint32 seeds of the spawn ``key`` under the study's root seed."""
    return np.random.SeedSequence(root, spawn_key=key).generate_state(n)


def draw_samples(pair: str, n_samples: int, root_seed: int) -> np.ndarray:
    """Return ``n_samples`` gene vectors: the grandparent with the pair uniform in its bounds."""
    lo, hi = search_space()
    axes = pair_axes(pair)
    rng = np.random.default_rng(np.random.SeedSequence(
        root_seed, spawn_key=(0, list(PAIRS).index(pair), 0)))
    genes = np.tile(valve_body_reference_genes(), (n_samples, 1))
    genes[:, axes] = rng.uniform(lo[axes], hi[axes], size=(n_samples, len(axes)))
    return genes


def evaluate_samples(cell: Cell, pair: str, n_samples: int, n_repeats: int,
                     root_seed: int) -> list:
    """Run every sample ``n_repeats`` times, each attempt on its own start offset; return rows."""
    genes = draw_samples(pair, n_samples, root_seed)
    seeds = spawned_seeds(root_seed, (0, list(PAIRS).index(pair), 1), n_samples * n_repeats)
    axes = pair_axes(pair)
    rows = []
    for sample, vector in enumerate(genes):
        for repeat in range(n_repeats):
            seed = int(seeds[sample * n_repeats + repeat])
            result = cell.run_attempt(vector, seed)
            rows.append({'sample': sample, 'repeat': repeat, 'seed': seed,
                         'first': float(vector[axes[0]]), 'second': float(vector[axes[1]]),
                         'outcome': result.outcome.name, 'time_s': result.time_s,
                         'mean_force_n': result.mean_force_n,
                         'score': SCORING.score(result)})
    return rows


def rows_to_genes(pair: str, rows: list) -> np.ndarray:
    """Rebuild the gene vectors of sample rows (the grandparent with the pair's two values)."""
    genes = np.tile(valve_body_reference_genes(), (len(rows), 1))
    genes[:, pair_axes(pair)] = [[r['first'], r['second']] for r in rows]
    return genes


def fit_and_assess(pair: str, rows: list, random_state: int,
                   hidden_layer_sizes=HIDDEN_LAYER_SIZES) -> tuple:
    """Train the model on the per-sequence mean scores; return it and its ModelQuality."""
    lo, hi = search_space()
    training = group_repeats(rows_to_genes(pair, rows), [r['score'] for r in rows])
    model = PerformanceModel(lo, hi, hidden_layer_sizes=hidden_layer_sizes,
                             max_epochs=MAX_EPOCHS, random_state=random_state)
    model.fit(training.genes, training.mean)
    quality = assess_quality(lambda genes: model.predict(on_grid(genes, lo, hi)), training,
                             lo, hi, pair_mask(pair), valve_body_reference_genes(),
                             GRID_STEP, HALF_WIDTH)
    return model, quality


def on_grid(genes, lo, hi):
    """
    Undo the rounding of ``from_unit`` at the grid's edges (e.g. 0.005 -> 0.0049999...).

    Only a deviation of a few ulps is taken back; anything larger is a real error and
    still reaches the model's bounds check.
    """
    genes = np.asarray(genes, dtype=float)
    tolerance = 1e-9 * (hi - lo)
    snapped = np.clip(genes, lo, hi)
    return np.where(np.abs(snapped - genes) <= tolerance, snapped, genes)


def ga_config(pair: str, args, run_seed: int) -> GAConfig:
    """Return the GA configuration of one run: only the pair mutable, sigma0 the preset's."""
    lo, hi = search_space()
    sigma0 = np.zeros_like(lo)
    for name in PAIRS[pair]:
        sigma0[VALVE_BODY_EVOLVED[name]] = VALVE_BODY_SIGMA0[name]
    return GAConfig(lo=lo, hi=hi, mutable=pair_mask(pair), sigma0=sigma0,
                    grandparent=valve_body_reference_genes(), n_clans=args.clans,
                    n_children=args.children, n_repeats=args.repeats,
                    n_generations=args.generations, beta=SCORING.beta,
                    t_max_s=SCORING.t_max_s, f_max_n=SCORING.f_max_n, seed=run_seed)


def run_ga(cell: Cell, pair: str, config: GAConfig) -> dict:
    """Run one unassisted GA in a temporary trial store; return its learning curve and clans."""
    with tempfile.TemporaryDirectory() as work, \
            TrialStore(os.path.join(work, 'trials.db')) as store:
        outcome = run(store, f'pairs-{pair}-{config.seed}', config,
                      lambda attempt: cell.run_attempt(attempt.genes, attempt.seed),
                      task='valve_body')
    history = outcome.ga.history
    return {'seed': config.seed, 'n_attempts': outcome.evaluated,
            'grandparent_time_s': float(np.mean([c.parent_mean_time_s
                                                 for c in history[0].clans])),
            'best_clan_time_s': best_clan_time_s(history).tolist(),
            'best_genes': outcome.ga.best_genes.tolist(),
            'generations': [s.to_dict() for s in history]}


def expected_time_s(cell: Cell, genes, seeds) -> dict:
    """Evaluate ``genes`` once per seed; return mean time (failure = t_max), its error, success."""
    results = [cell.run_attempt(genes, int(seed)) for seed in seeds]
    times = np.array([SCORING.counted_time_s(r) for r in results])
    return {'time_s': float(times.mean()),
            'standard_error_s': float(times.std(ddof=1) / np.sqrt(len(times))),
            'success_rate': float(np.mean([r.succeeded for r in results]))}


def read_csv(path: str) -> list:
    with open(path, newline='') as f:
        return [{k: (v if k == 'outcome' else float(v)) for k, v in row.items()}
                for row in csv.DictReader(f)]


def write_csv(path: str, rows: list, columns) -> None:
    with open(path, 'w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)


def settings(args) -> dict:
    return {'samples': args.samples, 'repeats': args.repeats, 'runs': args.runs,
            'generations': args.generations, 'clans': args.clans, 'children': args.children,
            'seed': args.seed, 'check_seeds': args.check_seeds,
            'search_bounds': SEARCH_BOUNDS, 'hidden_layer_sizes': list(HIDDEN_LAYER_SIZES),
            'max_epochs': MAX_EPOCHS, 'model_seeds': MODEL_SEEDS, 'grid_step': GRID_STEP,
            'half_width': HALF_WIDTH,
            'scoring': {'beta': SCORING.beta, 't_max_s': SCORING.t_max_s,
                        'f_max_n': SCORING.f_max_n}}
