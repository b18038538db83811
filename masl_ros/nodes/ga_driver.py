"""The GA driver (PC side): evolves gene sequences, sends attempts to cells, logs every result."""

import time

import numpy as np
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from masl_interfaces.msg import GenerationSummary, GeneSequence, TrialResult
from masl_ros.nodes.convert import attempt_of, sequence_msg, summary_msg
from masl_ros.nodes.entry import REPEAT_LOG_PERIOD_S, run
from masl_ros.nodes.ga_driver_parameters import AUTO, PARAMETERS
from masl_ros.nodes.model_client import ModelClient
from masl_ros.nodes.parameters import (absolute_path, declare_parameters, ParameterError,
                                       store_path_error)
from masl_ros.nodes.topics import (BEST_GENES, GENE_SEQUENCE, GENERATION_SUMMARY, in_namespace,
                                   LATCHED, RESULTS_QOS, RESULTS_TOPIC, TRIAL_QOS)
from masl_ros.runs.dispatch import ResultStatus
from masl_ros.runs.runner import Driver
from masl_ros.search.assist import ModelRanked, QualityGated, Unassisted
from masl_ros.search.gene_space import ConfigError, GAConfig
from masl_ros.search.optimizers import assist_applies
from masl_ros.search.plots import save_learning_curve
from masl_ros.search.verification import VerifySettings
from masl_ros.store import LeaseHeld, LeaseKeeper, RunConfigMismatch, StoreError, TrialStore
from masl_ros.trial import AttemptKey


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
            self.lease.close()
            self.store.close()
            raise
        self._cell_topics = {}
        self._started = time.monotonic()
        self._summaries = self.create_publisher(GenerationSummary, GENERATION_SUMMARY, LATCHED)
        self._best = self.create_publisher(Float64MultiArray, BEST_GENES, LATCHED)
        self.create_subscription(TrialResult, RESULTS_TOPIC, self._on_result, RESULTS_QOS)
        self.create_timer(p['dispatch_period_s'], lambda: self._dispatch(look_for_cells=True))
        self.create_timer(10.0, self._log_progress)
        self.lease.start()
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
        self.exit_code = 0
        self.lease = LeaseKeeper(self.store, self.config['run_id'],
                                 self.config['lease_timeout_s'], self._on_lease_lost,
                                 self.get_logger().warning)
        self.holder = self.lease.holder
        try:
            return self.lease.acquire()
        except (LeaseHeld, StoreError) as error:
            self.store.close()
            raise ParameterError(f'{error}; this driver does not start') from error

    def _on_lease_lost(self, message: str) -> None:
        self.exit_code = 2
        self.get_logger().error(message)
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
        if self.lease.lost:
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
        if msg.run_id != self.config['run_id'] or self.lease.lost:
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
        self.lease.close()
        self.model.close()
        self.store.close()
        return super().destroy_node()


def main(args=None):
    return run(GaDriver, args)


if __name__ == '__main__':
    raise SystemExit(main())
