"""The model node (PC side): learns every attempt, serves predictions and its own quality."""

import threading

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
import numpy as np
from rclpy.node import Node

from masl_interfaces.msg import TrialResult
from masl_interfaces.srv import GetQuality, Predict
from masl_ros.learning.learner import Learner, NotTrained, predicted_scores, REFIT_POLICIES
from masl_ros.learning.network import PerformanceModel
from masl_ros.learning.quality import SurfaceTooLarge
from masl_ros.nodes.convert import attempt_of, quality_response
from masl_ros.nodes.entry import REPEAT_LOG_PERIOD_S, run
from masl_ros.nodes.parameters import (absolute_path, declare_parameters, ParameterError,
                                       ParamSpec, store_path_error)
from masl_ros.nodes.shared_parameters import GENE_SPACE, SCORING
from masl_ros.nodes.spinning import SideNode
from masl_ros.nodes.topics import (DIAGNOSTICS, GET_QUALITY, in_namespace, PREDICT, RESULTS_QOS,
                                   RESULTS_TOPIC)
from masl_ros.search.gene_space import ConfigError, GeneSpace
from masl_ros.search.scoring import Scoring
from masl_ros.store import StoreError, TrialStore
from masl_ros.tasks import task_names
from masl_ros.trial import AttemptKey, parse_trial_id

PARAMETERS = (
    ParamSpec('task', 'valve_body', 'Learn only results of this task ("" = of every task).',
              choices=('',) + tuple(task_names())),
    ParamSpec('store_path', '', 'Trial store to learn from at start, and to catch up from '
              'when a request names attempts not heard on the topic ("" = none); a relative '
              'path is taken from the working directory and logged absolute.'),
    *GENE_SPACE,
    *SCORING,
    ParamSpec('hidden_layer_sizes', [20], 'Neurons per hidden layer.', minimum=1, maximum=1000),
    ParamSpec('max_epochs', 5000, 'Training epochs (lbfgs: iterations) at most.', 1, 1000000),
    ParamSpec('solver', 'lbfgs', 'MLPRegressor solver.', choices=('lbfgs', 'adam', 'sgd')),
    ParamSpec('seed', 0, 'Seed of the network initialisation.', minimum=0, maximum=2**31 - 1),
    ParamSpec('refit_policy', 'every_n_sequences', 'When to retrain.', choices=REFIT_POLICIES),
    ParamSpec('refit_every', 10, 'every_n_sequences: new sequences between fits.', 1, 100000),
    ParamSpec('min_sequences', 5, 'Distinct sequences needed before the first fit.', 1, 100000),
    ParamSpec('grid_step', 0.1, 'Quality surface grid step h in [-1, 1] units.', 0.01, 1.0),
    ParamSpec('max_predict_candidates', 100_000, 'Largest Predict batch, candidates; a larger '
              'request is refused.', 1, 10_000_000),
    ParamSpec('max_quality_points', 1_000_000, 'Largest quality surface, model evaluations; '
              'a GetQuality whose grid_step asks for more is refused.', 1, 100_000_000),
    ParamSpec('filter_half_width', 1, 'Quality low-pass half-width k, samples.', 1, 100),
    ParamSpec('sync_timeout_s', 5.0, 'How long a request naming min_attempts waits for '
              'attempts still on their way, s.', 0.0, 600.0),
    ParamSpec('diagnostics_period_s', 1.0, 'Period of the /diagnostics status, s.', 0.1, 3600.0),
)


class Model(Node):
    """Learns from ``/trial_results`` (and the store at start); fits in a background thread."""

    def __init__(self, **kwargs):
        super().__init__('model', **kwargs)
        self.config = p = declare_parameters(self, PARAMETERS)
        try:
            GeneSpace(p['gene_lo'], p['gene_hi'], p['mutable'])
        except ConfigError as error:
            raise ParameterError(f'inconsistent gene space for {self.get_name()} (parameters '
                                 f'gene_lo, gene_hi, mutable):\n  {error}') from error
        try:
            self.learner = Learner(
                p['gene_lo'], p['gene_hi'], p['mutable'],
                Scoring(p['beta'], p['t_max_s'], p['f_max_n']), self._make_model,
                p['refit_policy'], p['refit_every'], p['min_sequences'])
            self._make_model(self.learner.lo, self.learner.hi).get_params()
        except ValueError as error:
            raise ParameterError(f'invalid model parameters: {error}') from error
        self._fit_wanted = threading.Event()
        self._stopping = threading.Event()
        self._last_error = ''
        self.store_path = absolute_path(p['store_path'])
        if self.store_path:
            try:
                self._learn_store(self.store_path)
            except StoreError as error:
                raise store_path_error(error) from error
        self.create_subscription(TrialResult, RESULTS_TOPIC, self._on_result, RESULTS_QOS)
        # A request may wait for results still to come on the topic: the services are on a
        # node and executor thread of their own (nodes/spinning.py), named as this node's.
        self._side = SideNode(self, 'services')
        name = self.get_fully_qualified_name()
        self._side.node.create_service(Predict, in_namespace(name, PREDICT), self._on_predict)
        self._side.node.create_service(GetQuality, in_namespace(name, GET_QUALITY),
                                       self._on_quality)
        self._diagnostics = self.create_publisher(DiagnosticArray, DIAGNOSTICS, 10)
        self.create_timer(p['diagnostics_period_s'], self._publish_diagnostics)
        self._trainer = threading.Thread(target=self._train_loop, name='trainer', daemon=True)
        self._trainer.start()
        self._request_fit()

    def _make_model(self, lo, hi) -> PerformanceModel:
        p = self.config
        return PerformanceModel(lo, hi, hidden_layer_sizes=tuple(p['hidden_layer_sizes']),
                                max_epochs=p['max_epochs'], solver=p['solver'],
                                random_state=p['seed'])

    def _learn_store(self, path: str, run_id: str = None) -> None:
        with TrialStore(path, on_busy=self.get_logger().warning) as store:
            logged = store.dataset(run_id=run_id, task=self.config['task'] or None)
        before = self.learner.n_attempts
        for i in range(len(logged.score)):
            key = AttemptKey(logged.run_id[i], logged.trial_id[i], int(logged.repeat[i]))
            self._add(key, logged.genes[i], logged.result(i))
        self.get_logger().info(f'learned {self.learner.n_attempts - before} attempts from '
                               f'{path}: {self.learner.n_attempts} attempts on '
                               f'{self.learner.n_sequences} sequences in all')

    def _catch_up(self, request) -> None:
        """Read the run's attempts this node missed on the topic from the store, if it has one."""
        if (self.store_path and request.min_attempts
                and self.learner.attempts_of(request.run_id) < request.min_attempts):
            self._learn_store(self.store_path, request.run_id)

    def _on_result(self, msg: TrialResult) -> None:
        if self.config['task'] and msg.task != self.config['task']:
            return
        try:
            result = attempt_of(msg)
        except ValueError as error:
            self.get_logger().warning(f'dropped malformed result {msg.trial_id}: {error}')
            return
        self._add(AttemptKey(msg.run_id, msg.trial_id, msg.repeat_index), msg.genes, result)
        self._request_fit()

    def _add(self, key, genes, result) -> None:
        try:
            generation = parse_trial_id(key.trial_id)[0]
        except ValueError:
            generation = -1  # an attempt run by hand, not by the GA
        try:
            self.learner.add(key, genes, result, generation)
        except ValueError as error:
            self.get_logger().warning(f'not learning attempt {tuple(key)}: {error}')

    def _request_fit(self) -> None:
        if self.learner.due():
            self._fit_wanted.set()

    def _train_loop(self) -> None:
        while not self._stopping.is_set():
            if not self._fit_wanted.wait(timeout=0.2):
                continue
            self._fit_wanted.clear()
            if not self.learner.due():  # results that came in during the last fit
                continue
            try:
                fit = self.learner.refit()
            except Exception as error:  # keep serving the last good fit
                self._last_error = f'{type(error).__name__}: {error}'
                self.get_logger().error(f'fit failed: {self._last_error}')
                continue
            self._last_error = ''
            self.get_logger().info(f'fitted on {fit.data.n_sequences} sequences '
                                   f'({fit.data.n_attempts} attempts) in {fit.fit_time_s:.2f} s')
            self._request_fit()

    def _answer(self, serve, request, response):
        """Serve a request; no error takes the node down: it is the answer's message."""
        response.trained = self.learner.fit is not None
        try:
            return serve(request, response)
        except (NotTrained, ValueError) as error:
            response.message = str(error)
        except Exception as error:  # noqa: B902 (MemoryError, StoreError, ...): answer it
            response.message = f'{type(error).__name__}: {error}'
            self.get_logger().error(f'request failed: {response.message}')
        response.success = False
        return response

    def _on_predict(self, request, response):
        return self._answer(self._predict, request, response)

    def _on_quality(self, request, response):
        return self._answer(self._quality, request, response)

    def _predict(self, request, response):
        n = request.gene_length
        if not request.genes:
            return self._refuse('predict', response, 'no candidates: genes is empty')
        if n == 0 or len(request.genes) % n:
            return self._refuse('predict', response, f'{len(request.genes)} genes do not split '
                                f'into candidates of gene_length {n}')
        limit = self.config['max_predict_candidates']
        if len(request.genes) // n > limit:
            return self._refuse('predict', response,
                                f'{len(request.genes) // n} candidates are more than the limit '
                                f'of {limit} per request (parameter max_predict_candidates); '
                                f'split the batch')
        try:
            self._catch_up(request)
            fit = self.learner.fit_for(request.run_id, request.min_attempts,
                                       self.config['sync_timeout_s'])
            response.scores = predicted_scores(fit.model)(
                np.asarray(request.genes).reshape(-1, n)).tolist()
        except (NotTrained, ValueError) as error:
            return self._refuse('predict', response, str(error))
        response.success = response.trained = True
        response.n_sequences = fit.data.n_sequences
        response.message = f'{len(response.scores)} candidates predicted'
        return response

    def _quality(self, request, response):
        self._catch_up(request)
        try:
            quality = self.learner.quality(
                np.asarray(request.reference_genes),
                request.grid_step or self.config['grid_step'],
                request.filter_half_width or self.config['filter_half_width'],
                request.run_id, request.min_attempts, self.config['sync_timeout_s'],
                max_surface_points=self.config['max_quality_points'])
        except SurfaceTooLarge as error:
            return self._refuse('get_quality', response,
                                f'{error} (parameter max_quality_points)')
        except (NotTrained, ValueError) as error:
            return self._refuse('get_quality', response, str(error))
        response.success = response.trained = True
        response.message = quality.sampling
        return quality_response(quality, response)

    def _refuse(self, service: str, response, reason: str):
        self.get_logger().warning(f'refused {service}: {reason}',
                                  throttle_duration_sec=REPEAT_LOG_PERIOD_S)
        response.message = reason
        return response

    def _publish_diagnostics(self) -> None:
        fit = self.learner.fit
        status = DiagnosticStatus(name=f'{self.get_name()}: assistive model',
                                  hardware_id=self.get_fully_qualified_name())
        if self._last_error:
            status.level, status.message = DiagnosticStatus.ERROR, self._last_error
        elif fit is None:
            status.level, status.message = DiagnosticStatus.WARN, 'not trained'
        else:
            status.level, status.message = DiagnosticStatus.OK, 'trained'
        values = {'attempts': self.learner.n_attempts, 'sequences': self.learner.n_sequences,
                  'fitted_sequences': fit.data.n_sequences if fit else 0,
                  'last_fit_s': round(fit.fit_time_s, 3) if fit else 0.0,
                  'fits_not_converged': self.learner.n_unconverged_fits}
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self._diagnostics.publish(array)

    def destroy_node(self):
        """
        Stop the trainer, then leave the graph.

        A fit under way cannot be interrupted and may take seconds: the trainer is a daemon
        thread holding nothing but memory, so the node waits a moment only and exit ends it.
        """
        self._stopping.set()
        self._trainer.join(timeout=0.5)
        self._side.close()
        return super().destroy_node()


def main(args=None):
    return run(Model, args)


if __name__ == '__main__':
    raise SystemExit(main())
