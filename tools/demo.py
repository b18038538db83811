"""
Run a short valve-body GA over the real graph and print what happened.

Starts, as separate processes from the installed executables: ``--cells`` simulated
controllers (robot side), the model node and the GA driver (PC side), on a reserved
ROS domain with loopback-only discovery. Prints each generation as the driver
publishes it, the verified answer (``--verify-repeats`` fresh common offsets per
candidate), then the model's quality, and exits 0 when the run completed.
"""

import argparse
import os
import sys
import tempfile
import time

from ament_index_python.packages import get_package_share_directory

from masl_interfaces.msg import GenerationSummary
from masl_interfaces.srv import GetQuality
from masl_ros.harness.graph import InProcessGraph, ProcessGraph, reserved_domain, wait_until
from masl_ros.nodes.topics import LATCHED
from masl_ros.store import TrialStore


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--study', default='valve_body_reduced',
                        help='parameter file in share/masl_ros/params (without .yaml)')
    parser.add_argument('--cells', type=int, default=2, help='controller processes')
    parser.add_argument('--clans', type=int, default=2)
    parser.add_argument('--children', type=int, default=5)
    parser.add_argument('--repeats', type=int, default=2)
    parser.add_argument('--generations', type=int, default=6)
    parser.add_argument('--assist', default='model_ranked',
                        choices=('none', 'model_ranked', 'quality_gated'))
    parser.add_argument('--verify-repeats', type=int, default=10,
                        help='attempts per candidate when verifying the answer (0: off)')
    parser.add_argument('--out', default='', help='folder for the store, logs and the curve')
    args = parser.parse_args(argv)

    out = args.out or tempfile.mkdtemp(prefix='masl_demo_')
    os.makedirs(out, exist_ok=True)
    params = os.path.join(get_package_share_directory('masl_ros'), 'params', args.study + '.yaml')
    store = os.path.join(out, 'trials.db')
    run = {'store_path': store, 'run_id': f'demo-{int(time.time())}'}
    total = args.clans * (args.children + 1) * args.repeats * args.generations
    print(f'masl_ros demo: {args.cells} cells, {args.clans} clans x {args.children} children x '
          f'{args.repeats} repeats x {args.generations} generations = {total} attempts, '
          f'assist={args.assist}; output in {out}', flush=True)
    started = time.monotonic()
    with reserved_domain() as domain_id, ProcessGraph(domain_id, log_dir=out) as graph, \
            InProcessGraph(domain_id) as probe_graph:
        for i in range(1, args.cells + 1):
            graph.start(f'cell_{i}', 'controller', namespace=f'cell_{i}')
        graph.start('model', 'model', params_file=params,
                    parameters={'store_path': store, 'min_sequences': 5})
        probe = probe_graph.plain_node('demo')
        summaries = []
        probe.create_subscription(GenerationSummary, '/generation_summary',
                                  lambda msg: _print_generation(msg, started, summaries),
                                  LATCHED)
        driver = graph.start('ga_driver', 'ga_driver', params_file=params, parameters={
            **run, 'n_clans': args.clans, 'n_children': args.children,
            'n_repeats': args.repeats, 'n_generations': args.generations,
            'assist': args.assist, 'warmup_generations': min(3, args.generations - 1),
            'verify_repeats': args.verify_repeats,
            'exit_when_done': True,
            'learning_curve_png': os.path.join(out, 'learning_curve.png')})
        wait_until(lambda: driver.poll() is not None, 3600.0, 'the GA driver to finish')
        if driver.returncode != 0:
            print(f'ga_driver exited with {driver.returncode}; see '
                  f'{graph.log_path("ga_driver")}', file=sys.stderr)
            return 1
        wait_until(lambda: len(summaries) == args.generations, 10.0, 'the last summary')
        _print_answer(store, run['run_id'])
        _print_quality(probe)
    elapsed = time.monotonic() - started
    print(f'{total} attempts in {elapsed:.1f} s wall ({total / elapsed:.1f} attempts/s); '
          f'store {store}; learning curve {os.path.join(out, "learning_curve.png")}')
    return 0


def _print_generation(msg: GenerationSummary, started: float, summaries: list) -> None:
    summaries.append(msg)
    best = max(msg.clans, key=lambda clan: clan.parent_mean_score)
    took_over = sum(clan.child_took_over for clan in msg.clans)
    print(f'[{time.monotonic() - started:6.1f} s] generation {msg.generation} '
          f'({msg.generation + 1} of {msg.generations}): best clan {best.clan} expected time '
          f'{best.parent_mean_time_s:.3f} s (score {best.parent_mean_score:.3f}, success '
          f'{best.parent_success_rate:.0%}); {took_over}/{len(msg.clans)} clans changed parent; '
          f'{best.selection or "unassisted"}', flush=True)


def _print_answer(store_path: str, run_id: str) -> None:
    with TrialStore(store_path) as store:
        verdicts = store.verdicts(run_id)
        total = store.count(run_id)
    if not verdicts:
        print(f'answer: the GA best (verification off); {total} attempts in all')
        return
    verdict = verdicts[-1]
    answer = verdict['candidates'][verdict['answer']]
    print(f"answer: {answer['label']}, verified {answer['expected_time_s']:.3f} s "
          f"({answer['success_rate']:.0%} success) on fresh offsets; {verdict['reason']}; "
          f'{total} attempts in all, verification included')


def _print_quality(probe) -> None:
    client = probe.create_client(GetQuality, '/model/get_quality')
    if not client.wait_for_service(timeout_sec=10.0):
        print('model quality: the model node did not answer')
        return
    future = client.call_async(GetQuality.Request())
    wait_until(future.done, 60.0, 'the model quality')
    q = future.result()
    if not q.success:
        print(f'model quality: {q.message}')
        return
    print(f'model quality on {q.n_sequences} sequences ({q.n_samples} attempts): '
          f'F={q.fitness:.3f} H={q.horizontal_score:.3f} Phi={q.frequency_score:.3f} '
          f'Q={q.quality:.3f} (e_fit={q.fit_error:.4f}, sigma_n={q.natural_variance:.4f}, '
          f'delta={q.potential_improvement:.4f}, e_s={q.smoothness_error:.4f}; {q.sampling})')


if __name__ == '__main__':
    raise SystemExit(main())
