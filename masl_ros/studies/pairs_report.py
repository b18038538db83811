"""The pairs study's report: the networks' quality, the GA runs' summary, table.csv and figure."""

import os

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
import matplotlib.image
import numpy as np

from masl_ros.learning.network import from_unit
from masl_ros.learning.quality import grid_axis
from masl_ros.search.plots import plot_learning_curves
from masl_ros.studies.files import dump_json, load_json
from masl_ros.studies.pairs_model import (fit_and_assess, GRID_STEP, MODEL_SEEDS, on_grid,
                                          pair_axes, PAIRS, QUALITY_FIELDS, read_csv, SCORING,
                                          search_space, settings, spawned_seeds, write_csv)
from masl_ros.tasks.presets import valve_body_reference_genes
from masl_ros.trial import AttemptResult, Outcome


def _spread(values) -> dict:
    values = np.asarray(values, dtype=float)
    return {'mean': float(values.mean()), 'std': float(values.std(ddof=1)),
            'min': float(values.min()), 'max': float(values.max()),
            'values': values.tolist()}


def report(args) -> dict:
    """Fit the models, compute their quality and summarise the GA runs; write table and PNG."""
    summary = {'settings': settings(args), 'pairs': {}}
    check = load_json(os.path.join(args.out, 'check.json'))
    surfaces = {}
    curves = {}
    q_by_model_seed = {}
    for i, pair in enumerate(PAIRS):
        rows = read_csv(os.path.join(args.out, f'samples_{pair}.csv'))
        random_state = int(spawned_seeds(args.seed, (1, i), 1)[0])
        model, quality = fit_and_assess(pair, rows, random_state)
        _, one_hidden = fit_and_assess(pair, rows, random_state, hidden_layer_sizes=(10,))
        q_by_model_seed[pair] = [fit_and_assess(pair, rows, int(seed))[1].quality
                                 for seed in spawned_seeds(args.seed, (4, i), MODEL_SEEDS)]
        runs = [load_json(os.path.join(args.out, f'ga_{pair}_run{k}.json'))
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
                        'mean_time_s': float(np.mean([SCORING.counted_time_s(AttemptResult(
                            Outcome[r['outcome']], float(r['time_s']))) for r in rows]))},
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
    dump_json(os.path.join(args.out, 'summary.json'), summary)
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
    score = model.predict(on_grid(genes, lo, hi)).reshape(first.shape)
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
    write_csv(path, rows, columns)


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
