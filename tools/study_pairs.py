"""
Valve body pairs study (paper Fig. 13-14, Table IV) on the simulated cell, pure core, no ROS.

One spiral stage at a fixed 5 N; for each pair of the spiral's speed, radius and turns (the
third locked at the grandparent's value): (a) uniform random samples over the pair's search
bounds, each run ``--repeats`` times on one in-process ``Cell``; (b) a network trained on
the per-sequence mean Eq. (3) score; (c) its quality F, H, Phi, Q (Eqs. 4-11), computed
before any GA run; (d) ``--runs`` unassisted GA runs with only the pair mutable, and the
best clan's expected time from the grandparent to the last generation. Finally the
grandparent and every run's winner are re-evaluated on common unseen start offsets.

Everything is written under ``--out`` (per-pair samples CSV, per-run GA JSON, summary.json,
table.csv) and the figure to ``--png``. Finished pieces found in ``--out`` are reused, so
an interrupted study resumes; ``--report`` only rebuilds the summary and the figure.
"""

import argparse
import csv
import json
import os
import sys
import tempfile
import time

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
import matplotlib.image
import numpy as np

from masl_ros.genes import Primitive, stage_bounds
from masl_ros.learning.dataset import group_repeats
from masl_ros.learning.network import from_unit, PerformanceModel
from masl_ros.learning.quality import assess_quality, grid_axis
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.plots import best_clan_time_s, plot_learning_curves
from masl_ros.search.runner import run
from masl_ros.search.scoring import Scoring
from masl_ros.search.store import TrialStore
from masl_ros.sim.cell import Cell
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
QUALITY_FIELDS = ('fit_error', 'natural_variance', 'fitness', 'potential_improvement',
                  'horizontal_score', 'smoothness_error', 'frequency_score', 'quality',
                  'n_samples', 'n_sequences', 'n_repeated_sequences', 'sampling')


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


def _seeds(root: int, key: tuple, n: int) -> np.ndarray:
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
    seeds = _seeds(root_seed, (0, list(PAIRS).index(pair), 1), n_samples * n_repeats)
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
    quality = assess_quality(lambda genes: model.predict(_on_grid(genes, lo, hi)), training,
                             lo, hi, pair_mask(pair), valve_body_reference_genes(),
                             GRID_STEP, HALF_WIDTH)
    return model, quality


def _on_grid(genes, lo, hi):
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
    """Return the GA configuration of one run: only the pair mutable, sigma0 of studies.py."""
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
    times = np.array([r.time_s if r.succeeded else SCORING.t_max_s for r in results])
    return {'time_s': float(times.mean()),
            'standard_error_s': float(times.std(ddof=1) / np.sqrt(len(times))),
            'success_rate': float(np.mean([r.succeeded for r in results]))}


def _read_csv(path: str) -> list:
    with open(path, newline='') as f:
        return [{k: (v if k == 'outcome' else float(v)) for k, v in row.items()}
                for row in csv.DictReader(f)]


def _write_csv(path: str, rows: list, columns) -> None:
    with open(path, 'w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)


def _load_json(path: str):
    with open(path) as f:
        return json.load(f)


def _dump_json(path: str, value) -> None:
    with open(path, 'w') as f:
        json.dump(value, f, indent=1)


def _settings(args) -> dict:
    return {'samples': args.samples, 'repeats': args.repeats, 'runs': args.runs,
            'generations': args.generations, 'clans': args.clans, 'children': args.children,
            'seed': args.seed, 'check_seeds': args.check_seeds,
            'search_bounds': SEARCH_BOUNDS, 'hidden_layer_sizes': list(HIDDEN_LAYER_SIZES),
            'max_epochs': MAX_EPOCHS, 'model_seeds': MODEL_SEEDS, 'grid_step': GRID_STEP,
            'half_width': HALF_WIDTH,
            'scoring': {'beta': SCORING.beta, 't_max_s': SCORING.t_max_s,
                        'f_max_n': SCORING.f_max_n}}


def _check_settings(out: str, settings: dict) -> None:
    """Refuse to mix results of other settings into ``out``."""
    path = os.path.join(out, 'settings.json')
    if os.path.exists(path):
        stored = _load_json(path)
        if stored != json.loads(json.dumps(settings)):
            changed = sorted(k for k in settings if stored.get(k) != settings[k])
            raise SystemExit(f'{out} holds results of other settings (differ in {changed}); '
                             f'use another --out or remove it')
    _dump_json(path, settings)


def _log(message: str, started: float) -> None:
    print(f'[{time.monotonic() - started:7.0f} s] {message}', flush=True)


def simulate(args) -> None:
    """Run every missing piece of the study, saving each as soon as it is done."""
    started = time.monotonic()
    cell = Cell('valve_body')
    run_seeds = [int(s) for s in _seeds(args.seed, (2,), args.runs)]
    for pair in PAIRS:
        path = os.path.join(args.out, f'samples_{pair}.csv')
        if not os.path.exists(path):
            rows = evaluate_samples(cell, pair, args.samples, args.repeats, args.seed)
            _write_csv(path, rows, SAMPLE_COLUMNS)
            _log(f'{pair}: {len(rows)} sample attempts', started)
    for pair in PAIRS:
        for k, run_seed in enumerate(run_seeds):
            path = os.path.join(args.out, f'ga_{pair}_run{k}.json')
            if os.path.exists(path):
                continue
            record = run_ga(cell, pair, ga_config(pair, args, run_seed))
            _dump_json(path, record)
            _log(f'{pair} run {k}: grandparent {record["grandparent_time_s"]:.3f} s -> best '
                 f'clan {np.round(record["best_clan_time_s"], 3).tolist()}', started)
    path = os.path.join(args.out, 'check.json')
    if not os.path.exists(path):
        seeds = _seeds(args.seed, (3,), args.check_seeds)
        check = {'seeds': [int(s) for s in seeds],
                 'grandparent': expected_time_s(cell, valve_body_reference_genes(), seeds),
                 'winners': {pair: [expected_time_s(cell, _load_json(os.path.join(
                     args.out, f'ga_{pair}_run{k}.json'))['best_genes'], seeds)
                     for k in range(args.runs)] for pair in PAIRS}}
        _dump_json(path, check)
        _log('re-evaluated the grandparent and the winners on common unseen seeds', started)
    cell.close()


def _spread(values) -> dict:
    values = np.asarray(values, dtype=float)
    return {'mean': float(values.mean()), 'std': float(values.std(ddof=1)),
            'min': float(values.min()), 'max': float(values.max()),
            'values': values.tolist()}


def report(args) -> dict:
    """Fit the models, compute their quality and summarise the GA runs; write table and PNG."""
    summary = {'settings': _settings(args), 'pairs': {}}
    check = _load_json(os.path.join(args.out, 'check.json'))
    surfaces = {}
    curves = {}
    q_by_model_seed = {}
    for i, pair in enumerate(PAIRS):
        rows = _read_csv(os.path.join(args.out, f'samples_{pair}.csv'))
        random_state = int(_seeds(args.seed, (1, i), 1)[0])
        model, quality = fit_and_assess(pair, rows, random_state)
        _, one_hidden = fit_and_assess(pair, rows, random_state, hidden_layer_sizes=(10,))
        q_by_model_seed[pair] = [fit_and_assess(pair, rows, int(seed))[1].quality
                                 for seed in _seeds(args.seed, (4, i), MODEL_SEEDS)]
        runs = [_load_json(os.path.join(args.out, f'ga_{pair}_run{k}.json'))
                for k in range(args.runs)]
        curves[pair] = np.array([r['best_clan_time_s'] for r in runs])
        before = [r['grandparent_time_s'] for r in runs]
        after = [r['best_clan_time_s'][-1] for r in runs]
        winners = check['winners'][pair]
        summary['pairs'][pair] = {
            'genes': PAIRS[pair],
            'samples': {'attempts': len(rows),
                        'success_rate': float(np.mean([r['outcome'] == 'SUCCESS'
                                                       for r in rows])),
                        'mean_time_s': float(np.mean([r['time_s'] if r['outcome'] == 'SUCCESS'
                                                      else SCORING.t_max_s for r in rows]))},
            'quality_score_units': {k: _plain(getattr(quality, k)) for k in QUALITY_FIELDS},
            'quality_one_hidden_layer_10': {k: _plain(getattr(one_hidden, k))
                                            for k in QUALITY_FIELDS},
            'model_iterations': int(model.n_iter_),
            'q_over_model_seeds': _spread(q_by_model_seed[pair]),
            'grandparent_time_s': _spread(before), 'final_best_clan_time_s': _spread(after),
            'improvement_s': _spread(np.subtract(before, after)),
            'winners_check_time_s': _spread([w['time_s'] for w in winners]),
            'winners_check_success': _spread([w['success_rate'] for w in winners]),
            'winners_better_than_grandparent_on_check': int(sum(
                w['time_s'] < check['grandparent']['time_s'] for w in winners)),
            'best_genes': [[g[a] for a in pair_axes(pair)] for g in
                           (r['best_genes'] for r in runs)]}
        surfaces[pair] = (_surface_s(model, pair), rows)
    summary['grandparent_check'] = check['grandparent']
    summary['ranking_by_q'] = sorted(PAIRS, key=lambda p: -summary['pairs'][p][
        'quality_score_units']['quality'])
    firsts = [max(PAIRS, key=lambda p: q_by_model_seed[p][j]) for j in range(MODEL_SEEDS)]
    summary['first_by_q_over_model_seeds'] = {p: firsts.count(p) for p in PAIRS}
    _dump_json(os.path.join(args.out, 'summary.json'), summary)
    _write_table(os.path.join(args.out, 'table.csv'), summary)
    _figure(args, surfaces, curves, summary)
    return summary


def _plain(value):
    return float(value) if isinstance(value, (float, np.floating)) else value


def _surface_s(model, pair: str) -> np.ndarray:
    """Return the model's expected time t_max (1 - S) on the quality grid, [first, second]."""
    lo, hi = search_space()
    axes = pair_axes(pair)
    unit = grid_axis(GRID_STEP)
    first, second = np.meshgrid(from_unit(unit, lo[axes[0]], hi[axes[0]]),
                                from_unit(unit, lo[axes[1]], hi[axes[1]]), indexing='ij')
    genes = np.tile(valve_body_reference_genes(), (first.size, 1))
    genes[:, axes[0]], genes[:, axes[1]] = first.ravel(), second.ravel()
    score = model.predict(_on_grid(genes, lo, hi)).reshape(first.shape)
    return SCORING.t_max_s * (1.0 - score)


def _write_table(path: str, summary: dict) -> None:
    """Write the Table-IV-like rows (quality in score units; times in simulated s)."""
    columns = ('pair', 'e_fit', 'sigma_n', 'F', 'delta', 'H', 'e_s', 'Phi', 'Q',
               'grandparent_time_s_mean', 'final_time_s_mean', 'final_time_s_std',
               'final_time_s_min', 'final_time_s_max', 'check_winner_time_s_mean',
               'check_grandparent_time_s')
    rows = []
    for pair, p in summary['pairs'].items():
        q = p['quality_score_units']
        rows.append(dict(zip(columns, (
            pair, q['fit_error'], q['natural_variance'], q['fitness'],
            q['potential_improvement'], q['horizontal_score'], q['smoothness_error'],
            q['frequency_score'], q['quality'], p['grandparent_time_s']['mean'],
            p['final_best_clan_time_s']['mean'], p['final_best_clan_time_s']['std'],
            p['final_best_clan_time_s']['min'], p['final_best_clan_time_s']['max'],
            p['winners_check_time_s']['mean'], summary['grandparent_check']['time_s']))))
    _write_csv(path, rows, columns)


def _figure(args, surfaces: dict, curves: dict, summary: dict) -> None:
    """Draw per pair the model surface (expected time) and the GA learning curves."""
    figure = Figure(figsize=(15, 9), dpi=100)
    FigureCanvasAgg(figure)
    grandparent = valve_body_reference_genes()
    lo, hi = search_space()
    for column, pair in enumerate(PAIRS):
        surface_s, rows = surfaces[pair]
        axes = pair_axes(pair)
        heat = figure.add_subplot(2, 3, column + 1)
        image = heat.imshow(surface_s.T, origin='lower', aspect='auto', cmap='viridis',
                            extent=(lo[axes[0]], hi[axes[0]], lo[axes[1]], hi[axes[1]]),
                            vmin=0.0, vmax=SCORING.t_max_s)
        figure.colorbar(image, ax=heat, extend='both',
                        label=f'model: t_max(1 - S) (s), colours clipped; range '
                              f'[{surface_s.min():.0f}, {surface_s.max():.0f}] s')
        heat.scatter([r['first'] for r in rows[::args.repeats]],
                     [r['second'] for r in rows[::args.repeats]], s=4, c='white', alpha=0.5,
                     label='samples')
        heat.plot(grandparent[axes[0]], grandparent[axes[1]], 'r*', markersize=12,
                  label='grandparent')
        q = summary['pairs'][pair]['quality_score_units']
        heat.set_title(f'{pair}: F={q["fitness"]:.2f} H={q["horizontal_score"]:.2f} '
                       f'Phi={q["frequency_score"]:.2f} Q={q["quality"]:.3f}', fontsize=10)
        heat.set_xlabel(PAIRS[pair][0])
        heat.set_ylabel(PAIRS[pair][1])
        heat.legend(loc='upper right', fontsize=7)
        curve_png = os.path.join(args.out, f'curves_{pair}.png')
        plot_learning_curves({'best clan': curves[pair]}, curve_png,
                             summary['pairs'][pair]['grandparent_time_s']['mean'],
                             f'{pair}: {len(curves[pair])} GA runs (mean, min-max band)',
                             reference_label='grandparent (gen 0 parents)')
        panel = figure.add_subplot(2, 3, column + 4)
        panel.imshow(matplotlib.image.imread(curve_png))
        panel.set_axis_off()
    figure.suptitle(f'Valve body pairs (simulated): {args.samples} samples x {args.repeats} '
                    f'repeats per pair; GA {args.clans} clans x {args.children} children x '
                    f'{args.repeats} repeats x {args.generations} generations')
    figure.tight_layout()
    figure.savefig(args.png)


def main(argv=None) -> int:
    """Parse the arguments, run what is missing and print the headline numbers."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--samples', type=int, default=200, help='random samples per pair')
    parser.add_argument('--repeats', type=int, default=3,
                        help='attempts per sample and per GA member (R)')
    parser.add_argument('--runs', type=int, default=5, help='GA runs per pair')
    parser.add_argument('--generations', type=int, default=8)
    parser.add_argument('--clans', type=int, default=4)
    parser.add_argument('--children', type=int, default=10)
    parser.add_argument('--seed', type=int, default=13, help='root of every seed')
    parser.add_argument('--check-seeds', type=int, default=30,
                        help='unseen start offsets to re-evaluate grandparent and winners on')
    parser.add_argument('--out', default='docs/study_pairs')
    parser.add_argument('--png', default='docs/study_pairs.png')
    parser.add_argument('--report', action='store_true', help='only summarise existing runs')
    args = parser.parse_args(argv)
    for name in ('samples', 'repeats', 'runs', 'generations', 'clans', 'children'):
        if getattr(args, name) < 1:
            parser.error(f'--{name} must be >= 1, got {getattr(args, name)}')
    if args.repeats < 2:
        parser.error('--repeats must be >= 2: the natural variance needs repeated attempts')
    os.makedirs(args.out, exist_ok=True)
    _check_settings(args.out, _settings(args))
    if not args.report:
        simulate(args)
    summary = report(args)
    print(json.dumps({p: {'Q': s['quality_score_units']['quality'],
                          'before_s': s['grandparent_time_s']['mean'],
                          'after_s': s['final_best_clan_time_s']['mean'],
                          'check_winners_s': s['winners_check_time_s']['mean']}
                      for p, s in summary['pairs'].items()}, indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
