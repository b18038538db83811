"""
The assist study's records: its arms, each run's record replayed from its store, its report.

Pure core, no ROS: the run files written by ``assist`` (over ROS) are validated on the
held-out bank and summarised per arm into ``summary.json`` and the PNG.
"""

import csv
import os

import numpy as np
import yaml

from masl_ros.runs.runner import resume_ga
from masl_ros.search.assist import ModelRanked, QualityGated, Unassisted
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.plots import best_clan_time_s, plot_learning_curves
from masl_ros.store import TrialStore
from masl_ros.studies.files import dump_json, load_json, params_path
from masl_ros.studies.held_out import held_out_seeds, paired_difference, run_sequences, validate
from masl_ros.trial import CHILD

ARMS = {'unassisted': 'valve_body_reduced', 'model_ranked': 'valve_body_assisted',
        'quality_gated': 'valve_body_quality_gated'}
ASSIST = {'unassisted': 'none', 'model_ranked': 'model_ranked', 'quality_gated': 'quality_gated'}
ATTEMPT_COLUMNS = ('trial_id', 'repeat', 'generation', 'clan', 'member', 'role', 'origin',
                   'seed', 'cell_id', 'outcome_name', 'time_s', 'mean_force_n', 'score')


def arm_study(arm: str, study: str = '') -> tuple:
    """
    Return ``(study file, driver overrides)`` of ``arm``.

    Without ``study`` the valve-body file of the arm (ARMS); with it, that file with
    ``assist`` set to the arm.
    """
    if arm not in ASSIST:
        raise ValueError(f'unknown arm {arm!r}; allowed: {sorted(ASSIST)}')
    return (study, {'assist': ASSIST[arm]}) if study else (ARMS[arm], {})


def run_params(study: str, path: str, driver_overrides: dict) -> str:
    """
    Write the study file with this run's driver values in its ``ga_driver:`` section.

    A copy rather than ``-p`` overrides (which work since the shared section is listed
    last): the run's exact parameters stay next to its logs.
    """
    params = study_params(study)
    params['ga_driver']['ros__parameters'].update(driver_overrides)
    params['/**']['ros__parameters']['store_path'] = driver_overrides['store_path']
    with open(path, 'w') as f:
        yaml.safe_dump(params, f, default_flow_style=None)
    return path


def study_params(study: str) -> dict:
    """Return the sections of the study file ``params/<study>.yaml``."""
    with open(params_path(study + '.yaml')) as f:
        return yaml.safe_load(f)


def _strategy(described: dict):
    """Rebuild the run's strategy from the store (only its identity; replay uses the plan)."""
    kind = described['strategy']
    if kind == 'unassisted':
        return Unassisted()
    options = {k: v for k, v in described.items() if k != 'strategy'}
    if kind == 'model_ranked':
        return ModelRanked(None, **options)
    return QualityGated(None, None, **options)


def record_of_store(store_path: str, run_id: str) -> dict:
    """Replay the committed run into its GA history: the learning curve and every clan's note."""
    with TrialStore(store_path) as store:
        stored = store.run_config(run_id)
        ga, replayed = resume_ga(store, run_id, GAConfig.from_dict(stored['ga']),
                                 _strategy(stored['assist']), store.run_task(run_id))
        origins = {str(generation): counts for generation, counts
                   in store.origins(run_id, CHILD).items()}
    if not ga.done:
        raise RuntimeError(f'{run_id}: only {replayed} attempts committed, run not complete')
    config = GAConfig.from_dict(stored['ga'])
    per_generation = config.n_attempts // config.n_generations
    return {'run_id': run_id, 'n_attempts': replayed, 'attempts_per_generation': per_generation,
            'best_clan_time_s': best_clan_time_s(ga.history).tolist(),
            'best_clan_score': [s.best_clan.best_mean_score for s in ga.history],
            'best_clan_success': [s.best_clan.best_success_rate for s in ga.history],
            'grandparent_time_s': float(np.mean([c.parent_mean_time_s
                                                 for c in ga.history[0].clans])),
            'best_genes': ga.best_genes.tolist(), 'children_by_origin': origins,
            'generations': [s.to_dict() for s in ga.history]}


def write_attempts(store_path: str, run_id: str, path: str) -> None:
    """Write every attempt of ``run_id`` to the CSV ``path``, in plan order (ATTEMPT_COLUMNS)."""
    with TrialStore(store_path) as store:
        rows = store.attempt_table(run_id, ATTEMPT_COLUMNS)
    with open(path, 'w', newline='') as f:
        writer = csv.writer(f)
        writer.writerow(ATTEMPT_COLUMNS)
        writer.writerows(rows)


def write_run(out: str, name: str, store_path: str, run_id: str, **facts) -> dict:
    """
    Write a finished run's files: ``<out>/<name>.json`` and ``<out>/<name>.csv``.

    The JSON is the record replayed from the store (``record_of_store``) with ``facts``
    (arm, seed, the model's final quality, ...) after it; the CSV holds every attempt.
    Returns the record.
    """
    record = record_of_store(store_path, run_id)
    record.update(facts)
    write_attempts(store_path, run_id, os.path.join(out, name + '.csv'))
    dump_json(os.path.join(out, name + '.json'), record)
    return record


def validate_held_out(out: str, work_dir: str, n_seeds: int, root: int) -> None:
    """
    Validate every run's final parents and the grandparent on the held-out bank ``root``.

    Each run is replayed read-only from its store in ``work_dir`` (``masl_ros.studies.held_out``);
    the grandparent, the same in every run, is validated once into
    ``<out>/grandparent_held_out.json``; each run file gets ``held_out`` (every clan's final
    parent, the GA's best clan, and paired differences to the grandparent). The cell runs
    the runs' stored task with its default options, as the controllers do.
    """
    from masl_ros.sim.cell import Cell
    seeds = held_out_seeds(n_seeds, root)
    bank = {'n_seeds': n_seeds, 'root': root, 'seeds': seeds.tolist()}
    files = sorted(f for f in os.listdir(out) if f.endswith('.json') and '_seed' in f)
    tasks = set()
    for file in files:
        run_id = load_json(os.path.join(out, file))['run_id']
        with TrialStore(os.path.join(work_dir, file[:-len('.json')], 'trials.db')) as store:
            tasks.add(store.run_task(run_id))
    if len(tasks) != 1:
        raise RuntimeError(f'the runs in {out} were stored for tasks {sorted(tasks)}; '
                           f'validate one task at a time')
    cell = Cell(tasks.pop())
    try:
        grandparent = None
        for file in files:
            path = os.path.join(out, file)
            record = load_json(path)
            with TrialStore(os.path.join(work_dir, file[:-len('.json')], 'trials.db')) as store:
                sequences = run_sequences(store, record['run_id'])
            if not np.array_equal(sequences.genes[1 + sequences.best_clan], record['best_genes']):
                raise RuntimeError(f'{file}: the replayed best clan parent is not best_genes')
            if grandparent is None:
                grandparent = validate(cell, sequences.genes[:1], seeds,
                                       sequences.config.scoring)[0]
            parents = validate(cell, sequences.genes[1:], seeds, sequences.config.scoring)
            record['held_out'] = dict(
                bank, best_clan=sequences.best_clan,
                parents=[dict(v.to_dict(), ga_time_s=t, minus_grandparent_s=list(
                    paired_difference(v, grandparent)))
                    for v, t in zip(parents, sequences.ga_time_s[1:])])
            dump_json(path, record)
            best = parents[sequences.best_clan]
            print(f'{file}: held-out {best.expected_time_s:.2f} s, '
                  f'{best.success_rate:.0%} success', flush=True)
        dump_json(os.path.join(out, 'grandparent_held_out.json'),
                  dict(bank, **grandparent.to_dict()))
    finally:
        cell.close()


def attempts_to_reach(curve_s, target_s: float, per_generation: int):
    """Return the attempts spent when the best clan first reaches ``target_s``, or None."""
    reached = np.flatnonzero(np.asarray(curve_s) <= target_s + 1e-12)
    return int((reached[0] + 1) * per_generation) if len(reached) else None


def _held_out_best(record: dict) -> dict:
    """Return the held-out numbers of the run's final best genes (the GA's best clan)."""
    if 'held_out' not in record:
        return {}
    best = record['held_out']['parents'][record['held_out']['best_clan']]
    return {k: best[k] for k in ('expected_time_s', 'time_se_s', 'success_rate',
                                 'minus_grandparent_s', 'mean_force_n', 'outcome_counts')}


def report(out: str, png: str, title: str = 'valve body') -> dict:
    """Summarise every run file in ``out`` per arm; write summary.json and the PNG."""
    records = {}
    for arm in ARMS:
        for file in sorted(os.listdir(out)):
            if file.startswith(arm + '_seed') and file.endswith('.json'):
                record = load_json(os.path.join(out, file))
                records.setdefault(arm, {})[record['seed']] = record
    seeds = sorted(set.intersection(*(set(r) for r in records.values())))
    summary = {'seeds': seeds, 'arms': {}}
    targets = {s: records['unassisted'][s]['best_clan_time_s'][-1] if 'unassisted' in records
               else float('-inf') for s in seeds}  # without it nothing counts as reached
    curves = {}
    for arm, runs in records.items():
        times = np.array([runs[s]['best_clan_time_s'] for s in seeds])
        curves[arm] = times
        reach = [attempts_to_reach(runs[s]['best_clan_time_s'], targets[s],
                                   runs[s]['attempts_per_generation']) for s in seeds]
        reached = [n for n in reach if n is not None]
        qualities = [runs[s]['final_quality'] for s in seeds]
        summary['arms'][arm] = {
            'best_clan_time_s_mean': times.mean(axis=0).tolist(),
            'best_clan_time_s_std': times.std(axis=0, ddof=1).tolist() if len(seeds) > 1 else [],
            'best_clan_time_s_min': times.min(axis=0).tolist(),
            'best_clan_time_s_max': times.max(axis=0).tolist(),
            'final_time_s': dict(zip(map(str, seeds), times[:, -1].tolist())),
            'attempts_to_unassisted_final': dict(zip(map(str, seeds), reach)),
            'reached': f'{len(reached)}/{len(seeds)}',
            'attempts_to_unassisted_final_mean_of_reached':
                float(np.mean(reached)) if reached else None,
            'final_quality': {k: [q.get(k) for q in qualities]
                              for k in ('fitness', 'horizontal_score', 'frequency_score',
                                        'quality', 'n_sequences')},
            'wall_s': [runs[s]['wall_s'] for s in seeds],
            'held_out_best': [_held_out_best(runs[s]) for s in seeds],
            'held_out_parents_time_s': [
                [p['expected_time_s'] for p in runs[s].get('held_out', {}).get('parents', [])]
                for s in seeds],
            'model_children_per_generation': [
                [runs[s]['children_by_origin'].get(str(g), {}).get('model', 0)
                 for g in range(len(runs[s]['best_clan_time_s']))] for s in seeds],
        }
    grandparent_s = float(np.mean([r['grandparent_time_s'] for runs in records.values()
                                   for r in runs.values()]))
    plot_learning_curves(curves, png, grandparent_s,
                         f'{title}, {len(seeds)} seeds per arm (mean, min-max band)',
                         reference_label='grandparent')
    dump_json(os.path.join(out, 'summary.json'), summary)
    return summary
