"""
Study of issue 5: unassisted vs model-ranked vs quality-gated GA on the valve body, over ROS.

Every run is its own graph on its own reserved ROS domain, from the installed executables:
``--cells`` controller processes, one model process (``OMP_NUM_THREADS=1``) and one GA
driver process, with a fresh trial store, so no model learns another run's data. The three
arms use the parameter files ``valve_body_reduced`` / ``_assisted`` / ``_quality_gated``
(identical budgets) and the same seeds (driver parameter ``seed``). The model runs in every
arm (in the unassisted arm it only watches), so its quality is known for all three.

Per run, ``<out>/<arm>_seed<S>.json`` holds the learning curve (expected time of the best
clan per generation), every clan's summary and selection note, the model's GetQuality
answer at the end and the last /diagnostics values; ``<out>/<arm>_seed<S>.csv`` holds every
attempt. Then every run's final best genes are re-run on ``--fresh`` unseen start offsets
(seeds 50000 on, the same for every run, in-process ``Cell``), and the model's training
data at each planning step is read from the logs. ``--report`` skips the runs and
(re)computes the re-evaluation, ``<out>/summary.json`` and the PNG from the run files.
"""

import argparse
import csv
import json
import os
import re
import sqlite3
import sys
import time

from ament_index_python.packages import get_package_share_directory
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import yaml

from masl_interfaces.srv import GetQuality
from masl_ros.assist import ModelRanked, QualityGated, Unassisted
from masl_ros.gene_space import GAConfig
from masl_ros.nodes.graph import InProcessGraph, ProcessGraph, reserved_domain, wait_until
from masl_ros.plots import best_clan_time_s, plot_learning_curves
from masl_ros.runner import resume_ga
from masl_ros.store import TrialStore

ARMS = {'unassisted': 'valve_body_reduced', 'model_ranked': 'valve_body_assisted',
        'quality_gated': 'valve_body_quality_gated'}
QUALITY_FIELDS = ('n_samples', 'n_sequences', 'fit_error', 'natural_variance', 'fitness',
                  'potential_improvement', 'horizontal_score', 'smoothness_error',
                  'frequency_score', 'quality', 'sampling', 'message')
FRESH_SEED0 = 50000  # unseen start offsets for re-evaluating the final genes (as docs/results.md)
ATTEMPT_COLUMNS = ('trial_id', 'repeat', 'generation', 'clan', 'member', 'role', 'origin',
                   'seed', 'cell_id', 'outcome_name', 'time_s', 'mean_force_n', 'score')


def run_arm(arm: str, seed: int, out: str, work_dir: str, n_cells: int, overrides: dict) -> dict:
    """Run one arm with one seed over a fresh process graph; return its record."""
    name = f'{arm}_seed{seed}'
    work = os.path.join(work_dir, name)
    os.makedirs(work, exist_ok=True)
    store_path = os.path.join(work, 'trials.db')
    if os.path.exists(store_path):
        raise FileExistsError(f'{store_path} exists: remove {work} to run {name} again')
    run_id = f'study_assist-{name}'
    params = _run_params(ARMS[arm], os.path.join(work, 'params.yaml'), {
        'seed': seed, 'run_id': run_id, 'store_path': store_path, 'exit_when_done': True,
        **overrides})
    started = time.monotonic()
    with reserved_domain() as domain_id, ProcessGraph(domain_id, log_dir=work) as graph, \
            InProcessGraph(domain_id) as probe_graph:
        graph.env['OMP_NUM_THREADS'] = '1'
        for i in range(1, n_cells + 1):
            graph.start(f'cell_{i}', 'controller', namespace=f'/cell_{i}')
        graph.start('model', 'model', params_file=params)
        probe = probe_graph.plain_node('study_assist')
        diagnostics = {}
        probe.create_subscription(DiagnosticArray, '/diagnostics',
                                  lambda msg: diagnostics.update(_values(msg)), 10)
        wait_until(lambda: len(_controllers(probe)) == n_cells, 60.0, f'{n_cells} controllers')
        driver = graph.start('ga_driver', 'ga_driver', params_file=params)
        wait_until(lambda: driver.poll() is not None, 4 * 3600.0, f'{name} to finish')
        if driver.returncode != 0:
            raise RuntimeError(f'ga_driver of {name} exited with {driver.returncode}; see '
                               f'{graph.log_path("ga_driver")}')
        wall_s = time.monotonic() - started
        quality = _quality(probe)
        model_state = dict(diagnostics)
    record = _record_of_store(store_path, run_id)
    record.update(arm=arm, seed=seed, params=ARMS[arm], overrides=overrides, wall_s=wall_s,
                  n_cells=n_cells, final_quality=quality, model_diagnostics=model_state)
    _write_attempts(store_path, run_id, os.path.join(out, name + '.csv'))
    with open(os.path.join(out, name + '.json'), 'w') as f:
        json.dump(record, f, indent=1)
    return record


def _run_params(study: str, path: str, driver_overrides: dict) -> str:
    """
    Write the study file with this run's driver values in its ``ga_driver:`` section.

    Not ``-p`` overrides: rcl lets a file's node-named section win over ``-p key:=value``
    (which is a ``/**`` value), so ``-p seed:=S`` would be ignored for keys in that section.
    """
    params = _study_params(study)
    params['ga_driver']['ros__parameters'].update(driver_overrides)
    params['/**']['ros__parameters']['store_path'] = driver_overrides['store_path']
    with open(path, 'w') as f:
        yaml.safe_dump(params, f, default_flow_style=None)
    return path


def _study_params(study: str) -> dict:
    with open(os.path.join(get_package_share_directory('masl_ros'), 'params',
                           study + '.yaml')) as f:
        return yaml.safe_load(f)


def _controllers(node) -> list:
    return [ns for name, ns in node.get_node_names_and_namespaces() if name == 'controller']


def _values(msg: DiagnosticArray) -> dict:
    return {kv.key: kv.value for status in msg.status for kv in status.values}


def _quality(probe) -> dict:
    client = probe.create_client(GetQuality, '/model/get_quality')
    if not client.wait_for_service(timeout_sec=10.0):
        return {'success': False, 'message': 'the model node did not answer'}
    future = client.call_async(GetQuality.Request())
    wait_until(future.done, 120.0, 'the model quality')
    answer = future.result()
    return {'success': answer.success, 'trained': answer.trained,
            **{k: getattr(answer, k) for k in QUALITY_FIELDS}}


def _strategy(described: dict):
    """Rebuild the run's strategy from the store (only its identity; replay uses the plan)."""
    kind = described['strategy']
    if kind == 'unassisted':
        return Unassisted()
    options = {k: v for k, v in described.items() if k != 'strategy'}
    if kind == 'model_ranked':
        return ModelRanked(None, **options)
    return QualityGated(None, None, **options)


def _record_of_store(store_path: str, run_id: str) -> dict:
    """Replay the committed run into its GA history: the learning curve and every clan's note."""
    with TrialStore(store_path) as store:
        stored = store.run_config(run_id)
        ga, replayed = resume_ga(store, run_id, GAConfig.from_dict(stored['ga']),
                                 _strategy(stored['assist']), 'valve_body')
        origins = _origin_counts(store_path, run_id)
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


def _origin_counts(store_path: str, run_id: str) -> dict:
    """Count each generation's children by origin (model / random) from the stored plan."""
    with sqlite3.connect(store_path) as db:
        rows = db.execute('SELECT generation, origin, COUNT(*) FROM trials WHERE run_id = ? '
                          'AND role = ? GROUP BY generation, origin', (run_id, 'child')).fetchall()
    counts = {}
    for generation, origin, n in rows:
        counts.setdefault(str(generation), {})[origin] = n
    return counts


def _write_attempts(store_path: str, run_id: str, path: str) -> None:
    with sqlite3.connect(store_path) as db:
        rows = db.execute(f'SELECT {", ".join(ATTEMPT_COLUMNS)} FROM attempts WHERE run_id = ? '
                          'ORDER BY generation, clan, member, repeat', (run_id,)).fetchall()
    with open(path, 'w', newline='') as f:
        writer = csv.writer(f)
        writer.writerow(ATTEMPT_COLUMNS)
        writer.writerows(rows)


def fits_at_planning(log_dir: str) -> list:
    """
    From a run's logs: for each generation planned, the sequences the model had been fitted on.

    A generation is planned when the previous one completes (the driver's ``generation g/N``
    line); the model that ranks it is the last fit completed before then (``fitted on``).
    """
    fits, completed = [], []
    with open(os.path.join(log_dir, 'model.log')) as f:
        for line in f:
            found = re.search(r'\[(\d+\.\d+)\] \[model\]: fitted on (\d+) sequences', line)
            if found:
                fits.append((float(found[1]), int(found[2])))
    with open(os.path.join(log_dir, 'ga_driver.log')) as f:
        for line in f:
            found = re.search(r'\[(\d+\.\d+)\] \[ga_driver\]: generation (\d+)/', line)
            if found:
                completed.append((float(found[1]), int(found[2])))
    return [{'generation_planned': done, 'fitted_sequences':
             max([n for t, n in fits if t < at], default=0)} for at, done in completed]


def fresh_evaluation(genes, seeds, t_max_s: float = 10.0, cell=None) -> dict:
    """Run ``genes`` on unseen start offsets ``seeds``; failure counts as ``t_max_s``."""
    times_s, outcomes = [], []
    for seed in seeds:
        result = cell.run_attempt(np.asarray(genes), int(seed))
        times_s.append(result.time_s if result.succeeded else t_max_s)
        outcomes.append(result.outcome.name)
    return {'seeds': [int(s) for s in seeds], 'time_s_mean': float(np.mean(times_s)),
            'time_s_sem': float(np.std(times_s, ddof=1) / np.sqrt(len(times_s))),
            'success_rate': float(np.mean([o == 'SUCCESS' for o in outcomes])),
            'outcomes': outcomes}


def reevaluate(out: str, work_dir: str, n_fresh: int) -> None:
    """Add the model lag and a fresh evaluation of the final best genes to every run file."""
    from masl_ros.sim.cell import Cell
    seeds = range(FRESH_SEED0, FRESH_SEED0 + n_fresh)
    cell = Cell('valve_body', offset_range_m=0.003, clearance_m=0.001)  # controller defaults
    try:
        for file in sorted(os.listdir(out)):
            if not (file.endswith('.json') and '_seed' in file):
                continue
            path = os.path.join(out, file)
            with open(path) as f:
                record = json.load(f)
            logs = os.path.join(work_dir, file[:-len('.json')])
            if 'fits_at_planning' not in record and os.path.isdir(logs):
                record['fits_at_planning'] = fits_at_planning(logs)
            if record.get('fresh_evaluation', {}).get('seeds') != list(seeds):
                record['fresh_evaluation'] = fresh_evaluation(record['best_genes'], seeds,
                                                              cell=cell)
            with open(path, 'w') as f:
                json.dump(record, f, indent=1)
            print(f'{file}: fresh {record["fresh_evaluation"]["time_s_mean"]:.2f} s', flush=True)
        path = os.path.join(out, 'grandparent_fresh.json')
        grandparent = _study_params(ARMS['unassisted'])['ga_driver']['ros__parameters'][
            'grandparent']
        with open(path, 'w') as f:
            json.dump({'genes': grandparent,
                       **fresh_evaluation(grandparent, seeds, cell=cell)}, f, indent=1)
    finally:
        cell.close()


def attempts_to_reach(curve_s, target_s: float, per_generation: int):
    """Return the attempts spent when the best clan first reaches ``target_s``, or None."""
    reached = np.flatnonzero(np.asarray(curve_s) <= target_s + 1e-12)
    return int((reached[0] + 1) * per_generation) if len(reached) else None


def report(out: str, png: str) -> dict:
    """Summarise every run file in ``out`` per arm; write summary.json and the PNG."""
    records = {}
    for arm in ARMS:
        for file in sorted(os.listdir(out)):
            if file.startswith(arm + '_seed') and file.endswith('.json'):
                with open(os.path.join(out, file)) as f:
                    record = json.load(f)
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
            'fresh_time_s': [runs[s].get('fresh_evaluation', {}).get('time_s_mean')
                             for s in seeds],
            'fresh_success': [runs[s].get('fresh_evaluation', {}).get('success_rate')
                              for s in seeds],
            'fitted_sequences_at_planning': [
                [p['fitted_sequences'] for p in runs[s].get('fits_at_planning', [])]
                for s in seeds],
            'model_children_per_generation': [
                [runs[s]['children_by_origin'].get(str(g), {}).get('model', 0)
                 for g in range(len(runs[s]['best_clan_time_s']))] for s in seeds],
        }
    grandparent_s = float(np.mean([r['grandparent_time_s'] for runs in records.values()
                                   for r in runs.values()]))
    plot_learning_curves(curves, png, grandparent_s,
                         f'valve body, {len(seeds)} seeds per arm (mean, min-max band)',
                         reference_label='grandparent')
    with open(os.path.join(out, 'summary.json'), 'w') as f:
        json.dump(summary, f, indent=1)
    return summary


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--seeds', type=int, nargs='+', default=[1, 2, 3, 4, 5])
    parser.add_argument('--arms', nargs='+', default=list(ARMS), choices=list(ARMS))
    parser.add_argument('--cells', type=int, default=2, help='controller processes per run')
    parser.add_argument('--generations', type=int, default=0,
                        help='override n_generations for every arm (0 = as in the files)')
    parser.add_argument('--out', default='docs/study_assist')
    parser.add_argument('--png', default='docs/study_assist.png')
    parser.add_argument('--work', default='/tmp/study_assist_work',
                        help='stores and process logs of every run (not committed)')
    parser.add_argument('--report', action='store_true', help='only summarise existing runs')
    parser.add_argument('--fresh', type=int, default=40,
                        help='re-run each final best gene sequence on this many unseen seeds')
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    overrides = {'n_generations': args.generations} if args.generations else {}
    if not args.report:
        for seed in args.seeds:  # seeds outermost: a partial study still compares the arms
            for arm in args.arms:
                if os.path.exists(os.path.join(args.out, f'{arm}_seed{seed}.json')):
                    print(f'{arm} seed {seed}: done already', flush=True)
                    continue
                record = run_arm(arm, seed, args.out, args.work, args.cells, overrides)
                q = record['final_quality']
                print(f'{arm} seed {seed}: {record["n_attempts"]} attempts in '
                      f'{record["wall_s"]:.0f} s wall; best clan time per generation '
                      f'{np.round(record["best_clan_time_s"], 3).tolist()}; model '
                      f'F={q.get("fitness", float("nan")):.3f} '
                      f'H={q.get("horizontal_score", float("nan")):.3f} '
                      f'Phi={q.get("frequency_score", float("nan")):.3f} '
                      f'Q={q.get("quality", float("nan")):.3f} '
                      f'on {q.get("n_sequences")} sequences', flush=True)
    if args.fresh:
        reevaluate(args.out, args.work, args.fresh)
    print(json.dumps(report(args.out, args.png), indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
