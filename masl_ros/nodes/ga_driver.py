"""The GA driver (PC side): evolves gene sequences, sends attempts to cells, logs every result."""

import threading
import time

import numpy as np
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from masl_interfaces.msg import GenerationSummary, GeneSequence, TrialResult
from masl_ros.nodes.convert import attempt_of, sequence_msg, summary_msg
from masl_ros.nodes.entry import REPEAT_LOG_PERIOD_S, run
from masl_ros.nodes.model_client import ModelClient
from masl_ros.nodes.parameters import (absolute_path, declare_parameters, ParameterError,
                                       ParamSpec, store_path_error)
from masl_ros.nodes.shared_parameters import DEFAULT_STUDY, GENE_SPACE, SCORING
from masl_ros.nodes.topics import (BEST_GENES, GENE_SEQUENCE, GENERATION_SUMMARY, in_namespace,
                                   LATCHED, RESULTS_QOS, RESULTS_TOPIC, TRIAL_QOS)
from masl_ros.search.assist import ModelRanked, QualityGated, Unassisted
from masl_ros.search.dispatch import ResultStatus
from masl_ros.search.gene_space import CLAN_GA, ConfigError, GAConfig, OPTIMIZERS, SELECTIONS
from masl_ros.search.lease import this_process
from masl_ros.search.optimizers import assist_applies
from masl_ros.search.plots import save_learning_curve
from masl_ros.search.runner import Driver
from masl_ros.search.store import LeaseHeld, RunConfigMismatch, StoreError, TrialStore
from masl_ros.search.verification import VerifySettings
from masl_ros.tasks import task_names
from masl_ros.trial import AttemptKey

AUTO = 'auto'

PARAMETERS = (
    ParamSpec('run_id', 'valve_body', 'Run name; restarting with the same id resumes the run.'),
    ParamSpec('store_path', 'masl_trials.db', 'SQLite trial store (created if missing; never '
              'empty, never a file of another program); a relative path is taken from the '
              'working directory and logged absolute.'),
    ParamSpec('task', 'valve_body', 'Task the cells must run (checked by each cell).',
              choices=task_names()),
    ParamSpec('cells', [AUTO], 'Cell namespaces to use, or [auto]: every controller found.'),
    *GENE_SPACE,
    ParamSpec('sigma0', DEFAULT_STUDY['sigma0'].tolist(), 'Initial mutation spread, Eq. (1).'),
    ParamSpec('grandparent', DEFAULT_STUDY['grandparent'].tolist(),
              'Sequence that seeds the clans.'),
    ParamSpec('n_clans', 4, 'Independent clans.', minimum=1, maximum=1000),
    ParamSpec('n_children', 10, 'Children K per clan per generation.', minimum=1, maximum=10000),
    ParamSpec('n_repeats', 5, 'Attempts R per gene sequence.', minimum=1, maximum=1000),
    ParamSpec('n_generations', 20, 'Generations to run.', minimum=1, maximum=100000),
    ParamSpec('lambda_s', 1.0, 'Sigma rate when a child takes over, Eq. (2).', 0.0, 10.0),
    ParamSpec('lambda_f', 0.85, 'Sigma rate when the parent stays, Eq. (2).', 0.0, 10.0),
    *SCORING,
    ParamSpec('seed', 0, 'Seed of every random draw of the run.', minimum=0, maximum=2**31 - 1),
    ParamSpec('optimizer', CLAN_GA, 'What proposes the candidates, over the same genes, '
              'repeats, budget and verification: the clan GA, uniform random search, '
              "Optuna's TPE, or CMA-ES from the grandparent (docs/search.md). Model "
              'assistance applies to clan_ga and cmaes.', choices=OPTIMIZERS),
    ParamSpec('common_offsets', False, 'All members of a clan-generation get the same offsets.'),
    ParamSpec('selection', 'paper', "How a clan's winner is chosen: this generation's means "
              "(paper), a parent's pooled attempts (pooled), or pooled lower bounds (lcb).",
              choices=SELECTIONS),
    ParamSpec('lcb_z', 1.0, 'lcb: standard errors below the mean a member is ranked at.',
              0.0, 10.0),
    ParamSpec('verify_repeats', 20, 'Attempts per candidate at each verification point on '
              'fresh common offsets (0: no verification; the answer is the GA best).',
              minimum=0, maximum=10000),
    ParamSpec('verify_every', 0, 'Verify also after every this many generations (0: only '
              'after the last).', minimum=0, maximum=100000),
    ParamSpec('verify_alpha', 0.05, 'One-sided paired test level an answer must beat the '
              'grandparent at (Bonferroni over the candidates).', 1e-6, 0.5),
    ParamSpec('verify_keep_answer', False, 'Verify the last recommended answer again at each '
              'point, so it is replaced only by a candidate verified better than the '
              'grandparent.'),
    ParamSpec('verify_rank', 'verified', 'Rank the verified candidates by their verified '
              'means, or by the model (a denoiser; still verified).',
              choices=('verified', 'model')),
    ParamSpec('attempt_timeout_s', 60.0, 'Send an attempt again after this long without '
              'a result, wall s.', 0.1, 86400.0),
    ParamSpec('attempts_per_cell', 2, 'Attempts a cell holds at once: the one it runs and the '
              'ones sent ahead to wait behind it, so it starts the next without a round trip '
              'to this driver (1: one at a time). One a cell has no room for (its '
              'max_queued_attempts) is handed back unrun and sent again.',
              minimum=1, maximum=100),
    ParamSpec('dispatch_period_s', 0.1, 'How often the driver looks for cells that joined or '
              'left and for attempts without a result in time, s. A result, and a cell '
              'starting to listen, are answered at once.', 0.001, 10.0),
    ParamSpec('assist', 'none', 'Child selection from generation warmup_generations on.',
              choices=('none', 'model_ranked', 'quality_gated')),
    ParamSpec('warmup_generations', 3, 'Unassisted generations first.', minimum=0,
              maximum=100000),
    ParamSpec('candidate_pool', 1000, 'Candidates per clan ranked by the model.', minimum=1,
              maximum=1000000),
    ParamSpec('min_random', 0, 'quality_gated: children always left to chance.', minimum=0,
              maximum=10000),
    ParamSpec('model_node', '/model', 'Node whose predict and get_quality services rank.'),
    ParamSpec('model_timeout_s', 10.0, 'Give up on the model after this long, s.', 0.01, 600.0),
    ParamSpec('learning_curve_png', '', 'Write the learning curve here when done ("" = no).'),
    ParamSpec('exit_when_done', False, 'Shut the node down when the run is complete.'),
    ParamSpec('lease_timeout_s', 30.0, "The driver holds its run's lease in the store with a "
              'heartbeat every third of this; a lease without a beat for this long (or whose '
              'process on this machine has ended) is taken over by the next driver, s.',
              0.5, 3600.0),
)


class GaDriver(Node):
    """Feeds the optimizer (default: the clan GA) with results as they arrive, committed first."""

    def __init__(self, **kwargs):
        super().__init__('ga_driver', **kwargs)
        self.config = p = declare_parameters(self, PARAMETERS)
        try:
            self.ga_config = GAConfig.from_parameters(p)
        except ConfigError as error:
            raise ParameterError(f'inconsistent GA parameters for {self.get_name()}:\n'
                                 f'  {error}') from error
        if p['assist'] != 'none' and not assist_applies(p['optimizer']):
            raise ParameterError(f'assist {p["assist"]!r} does not apply to optimizer '
                                 f'{p["optimizer"]!r} (docs/search.md); use assist none, or '
                                 f'optimizer clan_ga or cmaes')
        self.model = ModelClient(self, p['model_node'], p['model_timeout_s'], p['run_id'],
                                 lambda: self.store.count(p['run_id']),
                                 wait_for_model=p['assist'] != 'none')
        try:
            self.store = TrialStore(absolute_path(p['store_path']),
                                    on_busy=self.get_logger().warning)
        except StoreError as error:
            raise store_path_error(error) from error
        previous = self._take_lease()
        try:   # from here on the lease is released if the driver does not start
            if previous is not None:
                self.get_logger().warning(f'took over the lease of run {p["run_id"]!r} from '
                                          f'{previous.describe()} (no heartbeat for '
                                          f'lease_timeout_s, or its process has ended)')
            self._build_driver()
        except BaseException:
            self.store.release_lease(p['run_id'], self.holder)
            self.store.close()
            raise
        self._cell_topics = {}
        self._started = time.monotonic()
        self._summaries = self.create_publisher(GenerationSummary, GENERATION_SUMMARY, LATCHED)
        self._best = self.create_publisher(Float64MultiArray, BEST_GENES, LATCHED)
        self.create_subscription(TrialResult, RESULTS_TOPIC, self._on_result, RESULTS_QOS)
        self.create_timer(p['dispatch_period_s'], lambda: self._dispatch(look_for_cells=True))
        self.create_timer(10.0, self._log_progress)
        # Its own thread: a beat must not wait behind a dispatch that waits on the model.
        self._stop_beating = threading.Event()
        self._beater = threading.Thread(target=self._beat_loop, name='lease heartbeat',
                                        daemon=True)
        self._beater.start()
        self.get_logger().info(
            f'run {p["run_id"]!r}: {self.driver.n_attempts} attempts planned, '
            f'{self.driver.replayed} resumed, store {self.store.path}, '
            f'generation {self.ga.generation} (generations count from 0), lease held by '
            f'{self.holder.describe()}')
        self._publish_best()
        self._log_selection()
        if not self.driver.done:
            self._discover_cells()   # the cells' topics now: each is served once it matches

    def _take_lease(self):
        """Hold the run's lease in the store (return whom it took it over from), or refuse."""
        p = self.config
        self.holder = this_process()
        self.exit_code = 0
        self._lease_lost = False
        try:
            previous = self.store.acquire_lease(p['run_id'], self.holder, p['lease_timeout_s'])
        except (LeaseHeld, StoreError) as error:
            self.store.close()
            raise ParameterError(f'{error}; this driver does not start') from error
        return previous

    def _beat_loop(self) -> None:
        while not self._stop_beating.wait(self.config['lease_timeout_s'] / 3.0):
            self._beat()

    def _beat(self) -> None:
        if self._lease_lost:
            return
        try:
            held = self.store.beat(self.config['run_id'], self.holder)
        except StoreError as error:
            self.get_logger().warning(f'lease heartbeat not written: {error}')
            return
        if not held:
            self._lease_lost = True
            self.exit_code = 2
            self.get_logger().error(
                f'{self.holder.describe()} lost its lease of run {self.config["run_id"]!r}: '
                f'another driver took it over (no heartbeat here for lease_timeout_s '
                f'{self.config["lease_timeout_s"]:g} s); stopping without another write')
            self.context.try_shutdown()

    def _build_driver(self) -> None:
        p = self.config
        self.ga = None   # the Driver plans the first generation while it is built
        if p['assist'] != 'none' and not self.model.wait_for_services(p['model_timeout_s']):
            self.get_logger().warning(f'{p["model_node"]} is not on the graph after '
                                      f'{p["model_timeout_s"]} s; planning without it')
        try:
            self.driver = Driver(self.store, p['run_id'], self.ga_config, self._strategy(),
                                 p['task'], timeout_s=p['attempt_timeout_s'],
                                 verify=self._verify_settings(),
                                 predict_scores=self.model.predict_scores,
                                 rank_by_model=p['verify_rank'] == 'model',
                                 cell_depth=p['attempts_per_cell'])
        except RunConfigMismatch as error:
            raise ParameterError(str(error)) from error
        self.ga = self.driver.ga

    def _strategy(self):
        p = self.config
        if p['assist'] == 'model_ranked':
            return ModelRanked(self.model.predict_scores, p['candidate_pool'],
                               p['warmup_generations'])
        if p['assist'] == 'quality_gated':
            return QualityGated(self.model.predict_scores,
                                lambda: self.model.quality(self._quality_reference()),
                                p['candidate_pool'], p['warmup_generations'], p['min_random'])
        return Unassisted()

    def _quality_reference(self):
        """Return the GA's best genes, the grandparent while the GA is being built."""
        return self.ga_config.grandparent if self.ga is None else self.ga.best_genes

    def _verify_settings(self):
        p = self.config
        if p['verify_repeats'] == 0:
            return None
        try:
            return VerifySettings(p['verify_repeats'], p['verify_every'], p['verify_alpha'],
                                  p['verify_keep_answer'])
        except ValueError as error:
            raise ParameterError(f'{error} (verify_repeats 0 switches verification off)') \
                from error

    def _log_selection(self) -> None:
        if self.driver.done:
            self._finish()
            return
        for trial in self.ga.plan:
            if trial.note and trial.member == 1:
                self.get_logger().info(f'generation {trial.generation} clan {trial.clan}: '
                                       f'{trial.note}')

    def _discover_cells(self) -> None:
        cells = self.config['cells']
        if cells == [AUTO]:
            cells = [ns for name, ns in self.get_node_names_and_namespaces()
                     if name == 'controller']
        for namespace in cells:
            cell_id = namespace.strip('/')
            if cell_id not in self._cell_topics:
                topic = in_namespace(cell_id, GENE_SEQUENCE)
                # A cell that starts listening is given work at once, not at the next period.
                self._cell_topics[cell_id] = self.create_publisher(
                    GeneSequence, topic, TRIAL_QOS, event_callbacks=PublisherEventCallbacks(
                        matched=lambda _: self._dispatch(look_for_cells=True)))
        known = self.driver.dispatcher.cells
        for cell_id, topic in self._cell_topics.items():
            listening = topic.get_subscription_count() > 0
            if listening and cell_id not in known:
                self.driver.dispatcher.add_cell(cell_id)
                self.get_logger().info(f'cell {cell_id!r} joined')
            elif not listening and cell_id in known:
                # Its attempt in flight, if any, goes to the next free cell at once.
                self.driver.dispatcher.remove_cell(cell_id)
                self.get_logger().warning(f'cell {cell_id!r} left the graph')

    def _dispatch(self, look_for_cells: bool = False) -> None:
        """Send what is due; first look for cells that joined or left (timer, topic matched)."""
        if self._lease_lost:
            return
        if self.driver.held:
            self._handle(self.driver.commit_pending())
        if self.driver.done:
            return
        if look_for_cells:
            self._discover_cells()
        for send in self.driver.poll(time.monotonic()):
            if send.n_sends > 1:
                self.get_logger().warning(f'{tuple(send.attempt.key)}: {send.reason}; sending '
                                          f'again (send {send.n_sends}) to {send.cell_id}')
            self._cell_topics[send.cell_id].publish(sequence_msg(
                send.attempt, self.config['task'], send.cell_id,
                self.get_clock().now().to_msg()))

    def _on_result(self, msg: TrialResult) -> None:
        if msg.run_id != self.config['run_id'] or self._lease_lost:
            return
        key = AttemptKey(msg.run_id, msg.trial_id, msg.repeat_index)
        try:
            handled = self.driver.on_result(key, msg.cell_id, attempt_of(msg), genes=msg.genes,
                                            seed=msg.seed, task=msg.task,
                                            now_s=time.monotonic())
        except ValueError as error:
            self.get_logger().warning(f'dropped malformed result {tuple(key)}: {error}')
            return
        if handled.status is ResultStatus.REFUSED:
            # Anyone on the domain can publish here: rate-limited, the count tells the rest.
            self.get_logger().warning(
                f'refused result from {msg.cell_id!r} '
                f'({self.driver.dispatcher.counts[ResultStatus.REFUSED]} refused so far): '
                f'{handled.refused}', throttle_duration_sec=REPEAT_LOG_PERIOD_S)
            return
        if handled.status is ResultStatus.BUSY:
            self.get_logger().warning(
                f'{tuple(key)} handed back unrun: {handled.refused}; cell {msg.cell_id!r} is '
                'sent no more than it holds for a while (its queue is full)',
                throttle_duration_sec=REPEAT_LOG_PERIOD_S)
        elif not handled.status.counts:
            self.get_logger().info(f'dropped {handled.status.value} result {tuple(key)} '
                                   f'from {msg.cell_id!r}',
                                   throttle_duration_sec=REPEAT_LOG_PERIOD_S)
        else:
            self._handle(handled)
        self._dispatch()  # the cell that answered is free now

    def _handle(self, handled) -> None:
        if handled.held:
            self.get_logger().error(f'{handled.held} result(s) held in memory until the '
                                    f'store takes them: {handled.store_error}')
        if handled.summary is not None:
            self._on_generation(handled.summary)
        elif handled.verdict is not None:
            self._on_verdict(handled.verdict)

    def _on_generation(self, summary) -> None:
        best = summary.best_clan
        self.get_logger().info(
            f'generation {summary.generation} ({summary.generation + 1} of '
            f'{self.ga_config.n_generations}) done: best clan '
            f'{best.clan} score {best.best_mean_score:.3f}, time {best.best_mean_time_s:.2f} s, '
            f'success {best.best_success_rate:.0%}')
        self._summaries.publish(summary_msg(
            self.config['run_id'], summary, self.ga_config.n_generations,
            self.store.count(self.config['run_id']), self.driver.n_attempts,
            self.get_clock().now().to_msg()))
        self._publish_best()
        self._log_selection()

    def _on_verdict(self, verdict) -> None:
        self.get_logger().info(
            f'verification after generation {verdict.generation} ({verdict.generation + 1} '
            f'of {self.ga_config.n_generations}): {verdict.reason}')
        self._publish_best()
        if self.driver.done:
            self._finish()

    def _publish_best(self) -> None:
        """Latch the run's answer: the last verdict's (verification on), else the GA best."""
        self._best.publish(Float64MultiArray(data=self.driver.answer.tolist()))

    def _log_progress(self) -> None:
        done = self.store.count(self.config['run_id'])
        total = self.driver.n_attempts
        rate = (done - self.driver.replayed) / max(time.monotonic() - self._started, 1e-9)
        eta = f'{(total - done) / rate:.0f} s' if rate > 0 else 'unknown'
        self.get_logger().info(f'{done}/{total} attempts, {rate:.2f} attempts/s, '
                               f'{len(self.driver.dispatcher.cells)} cells, ETA {eta}')

    def _finish(self) -> None:
        verdict = self.driver.verdict
        why = f' ({verdict.reason})' if verdict is not None else ' (the GA best, not verified)'
        self.get_logger().info(f'run {self.config["run_id"]!r} complete: answer '
                               f'{np.round(self.driver.answer, 4).tolist()}{why}')
        if self.config['learning_curve_png'] and self.ga.history:
            save_learning_curve(self.ga.history, self.config['learning_curve_png'],
                                verdicts=[v.verdict for _, v in
                                          sorted(self.driver.verifications.items())])
        if self.config['exit_when_done']:
            # From a timer, not here: on a run finished already this runs in the
            # constructor, and a context shut down before spinning fails the executor.
            self._exit_timer = self.create_timer(0.0, self._exit)

    def _exit(self) -> None:
        self._exit_timer.cancel()
        self.context.try_shutdown()

    def destroy_node(self):
        """Release the run's lease, close the store (all is committed), leave the graph."""
        self._stop_beating.set()
        self._beater.join()
        self.model.close()
        if not self._lease_lost:
            try:
                self.store.release_lease(self.config['run_id'], self.holder)
            except StoreError as error:   # it goes stale after lease_timeout_s instead
                self.get_logger().warning(f'lease not released: {error}')
        self.store.close()
        return super().destroy_node()


def main(args=None):
    return run(GaDriver, args)


if __name__ == '__main__':
    raise SystemExit(main())
