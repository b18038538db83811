"""
The assist study: unassisted, model-ranked and quality-gated GA runs over ROS.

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
import json
import os
import time

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np

from masl_interfaces.srv import GetQuality
from masl_ros.harness.graph import InProcessGraph, ProcessGraph, reserved_domain, wait_until
from masl_ros.learning.quality import COUNT_FIELDS, EQUATION_FIELDS
from masl_ros.store import TrialStore
from masl_ros.studies.assist_report import (arm_study, ARMS, report, run_params, study_params,
                                            validate_held_out, write_run)

QUALITY_FIELDS = COUNT_FIELDS + EQUATION_FIELDS + ('sampling', 'message')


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
    params = run_params(study_file, os.path.join(work, 'params.yaml'), {
        'seed': seed, 'run_id': run_id, 'store_path': store_path, 'exit_when_done': True,
        **arm_overrides, **overrides})
    task = study_params(study_file)['/**']['ros__parameters'].get('task', 'valve_body')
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
    return write_run(out, name, store_path, run_id, arm=arm, seed=seed, params=study_file,
                     overrides={**arm_overrides, **overrides}, task=task, wall_s=wall_s,
                     n_cells=n_cells, final_quality=quality, model_diagnostics=model_state)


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


def main(argv=None, prog=None) -> int:
    """Run the missing runs over ROS, validate them held out and print the summary."""
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.strip().splitlines()[0])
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
