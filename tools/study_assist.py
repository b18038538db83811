"""
Study of issue 5: unassisted vs model-ranked vs quality-gated GA on the valve body, over ROS.

``--study <name>`` runs another study file ``params/<name>.yaml`` instead (e.g.
``pentagon_puzzle_2param``): every arm uses that one file with the driver's ``assist`` set
to the arm (``unassisted`` = ``none``), and the controllers run the file's ``/**`` task.

Every run is its own graph on its own reserved ROS domain, from the installed executables:
``--cells`` controller processes, one model process (``OMP_NUM_THREADS=1``) and one GA
driver process, with a fresh trial store, so no model learns another run's data. The three
arms use the parameter files ``valve_body_reduced`` / ``_assisted`` / ``_quality_gated``
(identical budgets) and the same seeds (driver parameter ``seed``). The model runs in every
arm (in the unassisted arm it only watches), so its quality is known for all three.

Assisted arms ask the model with the driver's committed attempt count (``run_id``,
``min_attempts``), so generation g is ranked on exactly generations 0..g-1 and a run is
reproducible; the final GetQuality is asked the same way (all 1056 attempts).

Per run, ``<out>/<arm>_seed<S>.json`` holds the learning curve (expected time of the best
clan per generation), every clan's summary and selection note, the model's GetQuality
answer at the end and the last /diagnostics values; ``<out>/<arm>_seed<S>.csv`` holds every
attempt. Then every run's final parents (the GA's best clan's is its final best genes) and
the grandparent are validated on the held-out bank ``held_out_seeds(--held-out, --root)``
(``masl_ros.studies.held_out``, one in-process ``Cell``). ``--report`` skips the runs and
(re)computes the validation, ``<out>/summary.json`` and the PNG from the run files.
"""

import argparse
import csv
import json
import os
import sqlite3
import sys
import time

from ament_index_python.packages import get_package_share_directory
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import yaml

from masl_interfaces.srv import GetQuality
from masl_ros.nodes.graph import InProcessGraph, ProcessGraph, reserved_domain, wait_until
from masl_ros.search.assist import ModelRanked, QualityGated, Unassisted
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.plots import best_clan_time_s, plot_learning_curves
from masl_ros.search.runner import resume_ga
from masl_ros.search.store import TrialStore
from masl_ros.studies.held_out import held_out_seeds, paired_difference, run_sequences, validate

ARMS = {'unassisted': 'valve_body_reduced', 'model_ranked': 'valve_body_assisted',
        'quality_gated': 'valve_body_quality_gated'}
ASSIST = {'unassisted': 'none', 'model_ranked': 'model_ranked', 'quality_gated': 'quality_gated'}
QUALITY_FIELDS = ('n_samples', 'n_sequences', 'fit_error', 'natural_variance', 'fitness',
                  'potential_improvement', 'horizontal_score', 'smoothness_error',
                  'frequency_score', 'quality', 'sampling', 'message')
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


def run_arm(arm: str, seed: int, out: str, work_dir: str, n_cells: int, overrides: dict,
            study: str = '') -> dict:
    """Run one arm with one seed over a fresh process graph; return its record."""
    name = f'{arm}_seed{seed}'
    work = os.path.join(work_dir, name)
    os.makedirs(work, exist_ok=True)
    store_path = os.path.join(work, 'trials.db')
    if os.path.exists(store_path):
        raise FileExistsError(f'{store_path} exists: remove {work} to run {name} again')
    run_id = f'study_assist-{name}'
    study_file, arm_overrides = arm_study(arm, study)
    params = _run_params(study_file, os.path.join(work, 'params.yaml'), {
        'seed': seed, 'run_id': run_id, 'store_path': store_path, 'exit_when_done': True,
        **arm_overrides, **overrides})
    task = _study_params(study_file)['/**']['ros__parameters'].get('task', 'valve_body')
    started = time.monotonic()
    with reserved_domain() as domain_id, ProcessGraph(domain_id, log_dir=work) as graph, \
            InProcessGraph(domain_id) as probe_graph:
        graph.env['OMP_NUM_THREADS'] = '1'
        for i in range(1, n_cells + 1):
            graph.start(f'cell_{i}', 'controller', namespace=f'/cell_{i}',
                        parameters={'task': task})
        graph.start('model', 'model', params_file=params)
        probe = probe_graph.plain_node('study_assist')
        diagnostics = {}
        probe.create_subscription(DiagnosticArray, '/diagnostics',
                                  lambda msg: diagnostics.update(_values(msg)), 10)
        wait_until(lambda: len(_controllers(probe)) == n_cells, 60.0, f'{n_cells} controllers')
        # The model learns only from /trial_results: a result published before it has
        # discovered the cells is lost to it, and an assisted driver then falls back to
        # random children for the whole run (seen once under load). Start the driver only
        # once the model is subscribed and serving.
        wait_until(lambda: _model_ready(probe), 60.0, 'the model subscribed and serving')
        time.sleep(2.0)  # discovery between the model and each cell, not observable here
        driver = graph.start('ga_driver', 'ga_driver', params_file=params)
        wait_until(lambda: driver.poll() is not None, 4 * 3600.0, f'{name} to finish')
        if driver.returncode != 0:
            raise RuntimeError(f'ga_driver of {name} exited with {driver.returncode}; see '
                               f'{graph.log_path("ga_driver")}')
        wall_s = time.monotonic() - started
        with TrialStore(store_path) as store:
            committed = store.count(run_id)
        quality = _quality(probe, run_id, committed)
        model_state = dict(diagnostics)
    record = _record_of_store(store_path, run_id)
    record.update(arm=arm, seed=seed, params=study_file, overrides={**arm_overrides, **overrides},
                  task=task, wall_s=wall_s,
                  n_cells=n_cells, final_quality=quality, model_diagnostics=model_state)
    _write_attempts(store_path, run_id, os.path.join(out, name + '.csv'))
    with open(os.path.join(out, name + '.json'), 'w') as f:
        json.dump(record, f, indent=1)
    return record


def _run_params(study: str, path: str, driver_overrides: dict) -> str:
    """
    Write the study file with this run's driver values in its ``ga_driver:`` section.

    A copy rather than ``-p`` overrides (which work since the shared section is listed
    last): the run's exact parameters stay next to its logs.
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


def _model_ready(node) -> bool:
    subscribed = any(info.node_name == 'model'
                     for info in node.get_subscriptions_info_by_topic('/trial_results'))
    services = dict(node.get_service_names_and_types())
    return subscribed and '/model/predict' in services and '/model/get_quality' in services


def _values(msg: DiagnosticArray) -> dict:
    return {kv.key: kv.value for status in msg.status for kv in status.values}


def _quality(probe, run_id: str, committed: int) -> dict:
    """Ask the model's quality on exactly the run's ``committed`` attempts (reproducible)."""
    client = probe.create_client(GetQuality, '/model/get_quality')
    if not client.wait_for_service(timeout_sec=10.0):
        return {'success': False, 'message': 'the model node did not answer'}
    future = client.call_async(GetQuality.Request(run_id=run_id, min_attempts=committed))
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
                                 _strategy(stored['assist']), store.run_task(run_id))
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
        with open(os.path.join(out, file)) as f:
            run_id = json.load(f)['run_id']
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
            with open(path) as f:
                record = json.load(f)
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
            with open(path, 'w') as f:
                json.dump(record, f, indent=1)
            best = parents[sequences.best_clan]
            print(f'{file}: held-out {best.expected_time_s:.2f} s, '
                  f'{best.success_rate:.0%} success', flush=True)
        with open(os.path.join(out, 'grandparent_held_out.json'), 'w') as f:
            json.dump(dict(bank, **grandparent.to_dict()), f, indent=1)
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
    with open(os.path.join(out, 'summary.json'), 'w') as f:
        json.dump(summary, f, indent=1)
    return summary


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--seeds', type=int, nargs='+', default=[1, 2, 3, 4, 5])
    parser.add_argument('--study', default='',
                        help='study file params/<study>.yaml for every arm (default: the '
                             'valve-body file of each arm)')
    parser.add_argument('--arms', nargs='+', default=list(ARMS), choices=list(ARMS))
    parser.add_argument('--cells', type=int, default=2, help='controller processes per run')
    parser.add_argument('--generations', type=int, default=0,
                        help='override n_generations for every arm (0 = as in the files)')
    parser.add_argument('--out', default='docs/study_assist')
    parser.add_argument('--png', default='docs/study_assist.png')
    parser.add_argument('--work', default='/tmp/study_assist_work',
                        help='stores and process logs of every run (not committed)')
    parser.add_argument('--report', action='store_true', help='only summarise existing runs')
    parser.add_argument('--held-out', type=int, default=40,
                        help='validate the final parents on this many held-out seeds (0: no)')
    parser.add_argument('--root', type=int, default=0, help='held-out bank (default 0)')
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    overrides = {'n_generations': args.generations} if args.generations else {}
    if not args.report:
        for seed in args.seeds:  # seeds outermost: a partial study still compares the arms
            for arm in args.arms:
                if os.path.exists(os.path.join(args.out, f'{arm}_seed{seed}.json')):
                    print(f'{arm} seed {seed}: done already', flush=True)
                    continue
                record = run_arm(arm, seed, args.out, args.work, args.cells, overrides,
                                 args.study)
                q = record['final_quality']
                print(f'{arm} seed {seed}: {record["n_attempts"]} attempts in '
                      f'{record["wall_s"]:.0f} s wall; best clan time per generation '
                      f'{np.round(record["best_clan_time_s"], 3).tolist()}; model '
                      f'F={q.get("fitness", float("nan")):.3f} '
                      f'H={q.get("horizontal_score", float("nan")):.3f} '
                      f'Phi={q.get("frequency_score", float("nan")):.3f} '
                      f'Q={q.get("quality", float("nan")):.3f} '
                      f'on {q.get("n_sequences")} sequences', flush=True)
    if args.held_out:
        validate_held_out(args.out, args.work, args.held_out, args.root)
    title = args.study.replace('_', ' ') if args.study else 'valve body'
    print(json.dumps(report(args.out, args.png, title), indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
