"""
The answers study's studies, arms and runs: each run in process, resumable, held out after.

Each run is the in-process core (``masl_ros.runs.runner.run`` on one ``Cell``; assisted arms fit
the paper's MLP in process on the run's committed attempts, as the model node does for a
run-pinned request), resumable from its own trial store. The answers it delivers are measured
on the held-out bank (``masl_ros.studies.held_out``), cached by genes.
"""

import dataclasses
import json
import multiprocessing
import os
import time

import numpy as np

from masl_ros.learning.dataset import group_repeats
from masl_ros.learning.learner import predicted_scores
from masl_ros.learning.network import PerformanceModel
from masl_ros.learning.quality import assess_quality, EQUATION_FIELDS
from masl_ros.runs.runner import run
from masl_ros.search.assist import ModelRanked, QualityGated, Unassisted
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.verification import VerifySettings
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore
from masl_ros.studies.direct import ga_config, study_parameters
from masl_ros.studies.files import dump_json, load_json, params_path
from masl_ros.studies.held_out import held_out_seeds

# The studies: a parameter file, the verification schedule and the model's hidden layer.
STUDIES = {
    # 4 clans x 11 x 5 repeats x 18 generations = 3960 GA attempts; verification after
    # generations 5, 11, 17 (<= 6 candidates x 20) keeps every run <= 4400 attempts.
    'valve_body': {'params': 'valve_body.yaml', 'n_generations': 18,
                   'verify': VerifySettings(repeats=20, every=6), 'hidden': (20,)},
    # 1 clan x 11 x 3 repeats x 12 generations = 396 (the paper's Table II protocol); then
    # verification after generations 3, 7, 11 (<= 3 candidates x 20).
    'puzzle_2param': {'params': 'pentagon_puzzle_2param.yaml', 'n_generations': 12,
                      'verify': VerifySettings(repeats=20, every=4), 'hidden': (10,)},
    # The budgets compared, short: 2 clans x 6 x 3 repeats x 10 generations = 360 GA
    # attempts, verification at the end (<= 4 candidates x 20): <= 440 attempts in all.
    'valve_body_440': {'params': 'valve_body.yaml', 'n_generations': 10,
                       'ga': {'n_clans': 2, 'n_children': 5, 'n_repeats': 3},
                       'verify': VerifySettings(repeats=20), 'hidden': (20,)},
    # 4 clans x 6 x 3 repeats x 13 generations = 936, verification at the end (<= 6 x 20).
    'valve_body_1100': {'params': 'valve_body.yaml', 'n_generations': 13,
                        'ga': {'n_clans': 4, 'n_children': 5, 'n_repeats': 3},
                        'verify': VerifySettings(repeats=20), 'hidden': (20,)},
    # The puzzle's Table II genes at the compared budgets: 1 clan x 11 x 3 x 11 = 363 and
    # 2 clans x 11 x 3 x 15 = 990 GA attempts, verification at the end (<= 3 or 4 x 20).
    'puzzle_2param_440': {'params': 'pentagon_puzzle_2param.yaml', 'n_generations': 11,
                          'verify': VerifySettings(repeats=20), 'hidden': (10,)},
    'puzzle_2param_1100': {'params': 'pentagon_puzzle_2param.yaml',
                           'n_generations': 15, 'ga': {'n_clans': 2},
                           'verify': VerifySettings(repeats=20), 'hidden': (10,)},
    # And at the valve body's budget: 4 clans x 11 x 5 repeats x 18 generations = 3960 GA
    # attempts, verification after generations 5, 11, 17 (<= 6 x 20 each): <= 4400 in all.
    'puzzle_2param_4400': {'params': 'pentagon_puzzle_2param.yaml', 'n_generations': 18,
                           'ga': {'n_clans': 4, 'n_repeats': 5},
                           'verify': VerifySettings(repeats=20, every=6), 'hidden': (10,)},
    # The rest of the paper: the full puzzle (Fig. 5-6, Table I) and sun gear (Fig. 11-12, Table
    # III), 1 clan x 11 x 3 repeats x 12 generations = 396 GA attempts, verification after
    # generations 3, 7, 11 (<= 3 candidates x 20); the model's quality after every generation.
    'puzzle_full': {'params': 'pentagon_puzzle_full.yaml', 'n_generations': 12,
                    'verify': VerifySettings(repeats=20, every=4), 'hidden': (10,),
                    'quality_per_generation': True},
    'sun_gear': {'params': 'sun_gear.yaml', 'n_generations': 12,
                 'verify': VerifySettings(repeats=20, every=4), 'hidden': (10,),
                 'quality_per_generation': True},
}
QUALITY_FIELDS = EQUATION_FIELDS + ('n_sequences',)
# The arms: GA options on top of the study file; assistance; the score's weights; and
# ``verify``, options on top of the study's verification settings.
ARMS = {
    'paper': {},
    # The paper's selection, each point also verifying the answer the last one recommended.
    'paper_keep_answer': {'verify': {'keep_answer': True}},
    'robust': {'selection': 'lcb', 'lcb_z': 2.0, 'common_offsets': True},
    'robust_model_ranked': {'selection': 'lcb', 'lcb_z': 2.0, 'common_offsets': True,
                            'assist': 'model_ranked'},
    'robust_quality_gated': {'selection': 'lcb', 'lcb_z': 2.0, 'common_offsets': True,
                             'assist': 'quality_gated'},
    'paper_model_ranked': {'assist': 'model_ranked'},
    'paper_quality_gated': {'assist': 'quality_gated'},
    'racing': {'selection': 'racing', 'lcb_z': 2.0},
    # "quickly and gently": 1 N of mean force is worth 0.125 s (beta 0.8, f_max 20 N).
    'robust_gentle': {'selection': 'lcb', 'lcb_z': 2.0, 'common_offsets': True,
                      'beta': 0.8, 'f_max_n': 20.0},
    'paper_gentle': {'beta': 0.8, 'f_max_n': 20.0},
    # The other optimizers over the same genes, repeats, budget and verification.
    'random': {'optimizer': 'random'},
    'tpe': {'optimizer': 'tpe'},
    'cmaes': {'optimizer': 'cmaes'},
    'cmaes_model_ranked': {'optimizer': 'cmaes', 'assist': 'model_ranked'},
}
HELD_OUT_ROOT = 0


class InProcessModel:
    """The model node's run-pinned answers, in process: an MLP fitted on the run's attempts."""

    def __init__(self, store, run_id, config, hidden):
        self.store, self.run_id, self.config, self.hidden = store, run_id, config, hidden
        self._fit = None
        self._fitted_on = -1

    def _model(self):
        data = self.store.dataset(run_id=self.run_id)
        if len(data.score) != self._fitted_on:
            order = np.lexsort((data.repeat, data.trial_id))   # key order, as the node
            training = group_repeats(data.genes[order], data.score[order])
            model = PerformanceModel(self.config.lo, self.config.hi, self.hidden, 5000,
                                     random_state=0).fit(training.genes, training.mean)
            self._fit, self._fitted_on = (model, training), len(data.score)
        return self._fit

    def predict_scores(self, candidates):
        """Predict Eq. (3) scores (clipped to [0, 1]) for the candidates."""
        return predicted_scores(self._model()[0])(candidates)

    def quality(self):
        """Return Q (Eqs. 4-11) of the current fit through the best mean logged sequence."""
        model, training = self._model()
        c = self.config
        reference = training.genes[int(np.argmax(training.mean))]   # GetQuality's default
        return assess_quality(predicted_scores(model), training, c.lo, c.hi, c.mutable,
                              reference)


def arm_setup(study, arm, seed):
    """Return (config, assist name, params) of one run."""
    spec = STUDIES[study]
    options = dict(ARMS[arm])
    assist = options.pop('assist', 'none')
    options.pop('verify', None)
    params = study_parameters(params_path(spec['params']))
    params = {**params, 'assist': 'none', 'n_generations': spec['n_generations'],
              **spec.get('ga', {})}
    config = GAConfig.from_dict({**ga_config(params, seed).to_dict(), **options})
    return config, assist, params


def arm_verify(study, arm) -> VerifySettings:
    """Return the verification settings of one arm of ``study``."""
    return dataclasses.replace(STUDIES[study]['verify'], **ARMS[arm].get('verify', {}))


def run_one(job):
    """Run (or resume) one arm and seed; write its JSON; return the path."""
    study, arm, seed, work = job
    spec = STUDIES[study]
    config, assist, params = arm_setup(study, arm, seed)
    run_id = f'{study}_{arm}_s{seed}'
    path = os.path.join(work, f'{run_id}.json')
    if os.path.exists(path):
        return path
    cell = Cell(params.get('task', 'valve_body'))
    started = time.monotonic()
    with TrialStore(os.path.join(work, f'{run_id}.db'), synchronous='NORMAL') as store:
        model = InProcessModel(store, run_id, config, spec['hidden'])
        strategy, predict = Unassisted(), None
        if assist == 'model_ranked':
            strategy, predict = ModelRanked(model.predict_scores), model.predict_scores
        elif assist == 'quality_gated':
            strategy = QualityGated(model.predict_scores, lambda: model.quality().quality)
            predict = model.predict_scores
        quality_curve = []

        def on_generation(summary):   # the model's Q after each generation (a resume: new ones)
            quality_curve.append({'generation': summary.generation, **_quality_of(model)})

        outcome = run(store, run_id, config,
                      lambda attempt: cell.run_attempt(attempt.genes, attempt.seed),
                      strategy=strategy, task=params.get('task', 'valve_body'),
                      verify=arm_verify(study, arm), predict_scores=predict,
                      on_generation=on_generation if spec.get('quality_per_generation')
                      else None)
        record = run_record(store, run_id, outcome, config, assist, study, arm, seed)
        record['final_quality'] = _quality_of(model)   # fitted on the whole run (all arms)
        if quality_curve:
            record['quality_curve'] = quality_curve
    cell.close()
    record['wall_s'] = time.monotonic() - started
    dump_json(path, record)
    return path


def _quality_of(model):
    quality = model.quality()
    return {name: getattr(quality, name) for name in QUALITY_FIELDS}


def run_record(store, run_id, outcome, config, assist, study, arm, seed):
    """Return the run's learning curve, verdicts and attempt counts as plain values."""
    driver = outcome.driver
    attempts = store.attempts(run_id)
    generation_of_verdict = dict(driver.verifications)
    # Attempts committed by the end of each generation and verification point, in order.
    ga_per_generation = config.n_clans * (config.n_children + 1) * config.n_repeats
    verify_counts = {g: len(v.trials) * v.settings.repeats
                     for g, v in generation_of_verdict.items()}
    used = 0
    points = []
    for generation in range(config.n_generations):
        used += ga_per_generation
        if generation in verify_counts:
            used += verify_counts[generation]
            points.append({'generation': generation, 'attempts': used,
                           'verdict': generation_of_verdict[generation].verdict.to_dict()})
    return {
        'study': study, 'arm': arm, 'seed': seed, 'run_id': run_id, 'assist': assist,
        'config': config.to_dict(), 'n_attempts': len(attempts),
        'outcomes': {name: sum(a.result.outcome.name == name for a in attempts)
                     for name in ('SUCCESS', 'TIMEOUT', 'FORCE_LIMIT', 'SEARCH_EXHAUSTED',
                                  'INVALID_PARAMETERS', 'ERROR')},
        'ga_curve': [{'generation': s.generation,
                      'attempts': (s.generation + 1) * ga_per_generation,
                      'best_clan_time_s': s.best_clan.best_mean_time_s,
                      'best_clan_score': s.best_clan.best_mean_score,
                      'best_clan_attempts': s.best_clan.best_attempts}
                     for s in outcome.ga.history],
        'ga_best_genes': outcome.ga.best_genes.tolist(),
        'answer_genes': driver.answer.tolist(),
        'verification_points': points,
        'model_notes': sorted({t.note for t in store.load_plan(run_id).values() if t.note}),
    }


def held_out(work, study, records, n_seeds, n_jobs=2):
    """Validate every distinct answer of the records on the held-out bank; cache by genes."""
    cache_path = _held_out_path(work, study, n_seeds)
    cache = load_json(cache_path) if os.path.exists(cache_path) else {}
    params = study_parameters(params_path(STUDIES[study]['params']))
    seeds = held_out_seeds(n_seeds, root=HELD_OUT_ROOT)
    wanted = {json.dumps(r['config']['grandparent']) for r in records}
    for r in records:
        wanted.add(json.dumps(r['ga_best_genes']))
        for point in r['verification_points']:
            wanted.add(json.dumps(point['verdict']['candidates'][point['verdict']['answer']]
                                  ['genes']))
    todo = sorted(wanted - set(cache))
    jobs = [(params.get('task', 'valve_body'), key, seeds.tolist()) for key in todo]
    with multiprocessing.get_context('spawn').Pool(n_jobs) as pool:
        for key, results in pool.imap_unordered(_held_out_one, jobs):
            cache[key] = results
            with open(cache_path, 'w') as f:
                json.dump(cache, f)
    return cache


def _held_out_path(work, study, n_seeds):
    return os.path.join(work, f'{study}_held_out_{n_seeds}.json')


def _held_out_one(job):
    """Run one gene sequence (a JSON key) on every held-out seed; return plain results."""
    task, key, seeds = job
    cell = Cell(task)
    try:
        results = [cell.run_attempt(json.loads(key), int(s)) for s in seeds]
    finally:
        cell.close()
    return key, [dataclasses.asdict(r) | {'outcome': int(r.outcome)} for r in results]
