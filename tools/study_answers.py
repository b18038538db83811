"""
Issue 8's study: the answer a run delivers, measured on held-out start offsets, per arm.

Each run is the in-process core (``masl_ros.search.runner.run`` on one ``Cell``; assisted arms fit
the paper's MLP in process on the run's committed attempts, as the model node does for a
run-pinned request), resumable from its own trial store. After the run, the answer at each
verification point and the GA's own best are measured on the held-out bank
(``masl_ros.studies.held_out``, failure = t_max) with the paired difference to the grandparent.

    .venv/bin/python tools/study_answers.py run --study valve_body --arms paper robust \
        --seeds 1 2 3 4 5 --work /tmp/answers --jobs 2
    .venv/bin/python tools/study_answers.py report --study valve_body --work /tmp/answers \
        --out docs/study_answers
"""

import argparse
import dataclasses
import json
import math
import multiprocessing
import os
import sys
import time

import numpy as np

from masl_ros.learning.dataset import group_repeats
from masl_ros.learning.learner import predicted_scores
from masl_ros.learning.network import PerformanceModel
from masl_ros.learning.quality import assess_quality
from masl_ros.search.assist import ModelRanked, QualityGated, Unassisted
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.runner import run
from masl_ros.search.store import TrialStore
from masl_ros.search.verification import VerifySettings
from masl_ros.sim.cell import Cell
from masl_ros.studies.held_out import held_out_seeds, paired_difference, summarize
from masl_ros.trial import CHILD
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_study_direct import ga_config, study_parameters  # noqa: E402,I100,I201,I202

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The studies: a parameter file, the verification schedule and the model's hidden layer.
STUDIES = {
    # 4 clans x 11 x 5 repeats x 18 generations = 3960 GA attempts; verification after
    # generations 5, 11, 17 (<= 6 candidates x 20) keeps every run <= 4400 attempts.
    'valve_body': {'params': 'params/valve_body.yaml', 'n_generations': 18,
                   'verify': VerifySettings(repeats=20, every=6), 'hidden': (20,)},
    # 1 clan x 11 x 3 repeats x 12 generations = 396 (the paper's Table II protocol); then
    # verification after generations 3, 7, 11 (<= 3 candidates x 20).
    'puzzle_2param': {'params': 'params/pentagon_puzzle_2param.yaml', 'n_generations': 12,
                      'verify': VerifySettings(repeats=20, every=4), 'hidden': (10,)},
    # Issue 11's short comparison: 2 clans x 6 x 3 repeats x 10 generations = 360 GA
    # attempts, verification at the end (<= 4 candidates x 20): <= 440 attempts in all.
    'valve_body_440': {'params': 'params/valve_body.yaml', 'n_generations': 10,
                       'ga': {'n_clans': 2, 'n_children': 5, 'n_repeats': 3},
                       'verify': VerifySettings(repeats=20), 'hidden': (20,)},
    # 4 clans x 6 x 3 repeats x 13 generations = 936, verification at the end (<= 6 x 20).
    'valve_body_1100': {'params': 'params/valve_body.yaml', 'n_generations': 13,
                        'ga': {'n_clans': 4, 'n_children': 5, 'n_repeats': 3},
                        'verify': VerifySettings(repeats=20), 'hidden': (20,)},
    # The puzzle's Table II genes at issue 11's budgets: 1 clan x 11 x 3 x 11 = 363 and
    # 2 clans x 11 x 3 x 15 = 990 GA attempts, verification at the end (<= 3 or 4 x 20).
    'puzzle_2param_440': {'params': 'params/pentagon_puzzle_2param.yaml', 'n_generations': 11,
                          'verify': VerifySettings(repeats=20), 'hidden': (10,)},
    'puzzle_2param_1100': {'params': 'params/pentagon_puzzle_2param.yaml',
                           'n_generations': 15, 'ga': {'n_clans': 2},
                           'verify': VerifySettings(repeats=20), 'hidden': (10,)},
    # Issue 12: the paper's full puzzle (Fig. 5-6, Table I) and sun gear (Fig. 11-12, Table
    # III), 1 clan x 11 x 3 repeats x 12 generations = 396 GA attempts, verification after
    # generations 3, 7, 11 (<= 3 candidates x 20); the model's quality after every generation.
    'puzzle_full': {'params': 'params/pentagon_puzzle_full.yaml', 'n_generations': 12,
                    'verify': VerifySettings(repeats=20, every=4), 'hidden': (10,),
                    'quality_per_generation': True},
    'sun_gear': {'params': 'params/sun_gear.yaml', 'n_generations': 12,
                 'verify': VerifySettings(repeats=20, every=4), 'hidden': (10,),
                 'quality_per_generation': True},
}
QUALITY_FIELDS = ('fitness', 'horizontal_score', 'frequency_score', 'quality', 'fit_error',
                  'natural_variance', 'potential_improvement', 'smoothness_error',
                  'n_sequences')
# The arms: GA options on top of the study file; assistance; the score's weights.
ARMS = {
    'paper': {},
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
    # Issue 11: the other optimizers over the same genes, repeats, budget and verification.
    'random': {'optimizer': 'random'},
    'tpe': {'optimizer': 'tpe'},
    'cmaes': {'optimizer': 'cmaes'},
    'cmaes_model_ranked': {'optimizer': 'cmaes', 'assist': 'model_ranked'},
}
HELD_OUT_ROOT = 0
# Issue 11's comparison: the study of each budget (attempts, verification included), per task.
COMPARISONS = {
    'valve_body': {440: 'valve_body_440', 1100: 'valve_body_1100', 4400: 'valve_body'},
    'puzzle_2param': {440: 'puzzle_2param_440', 1100: 'puzzle_2param_1100'},
}
COMPARE_ARMS = ('paper', 'paper_model_ranked', 'random', 'tpe', 'cmaes', 'cmaes_model_ranked')
REFERENCE_ARM = 'paper_model_ranked'   # the project's best configuration (issue 8)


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
    params = study_parameters(os.path.join(TOP, spec['params']))
    params = {**params, 'assist': 'none', 'n_generations': spec['n_generations'],
              **spec.get('ga', {})}
    config = GAConfig.from_dict({**ga_config(params, seed).to_dict(), **options})
    return config, assist, params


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
                      verify=spec['verify'], predict_scores=predict,
                      on_generation=on_generation if spec.get('quality_per_generation')
                      else None)
        record = run_record(store, run_id, outcome, config, assist, study, arm, seed)
        record['final_quality'] = _quality_of(model)   # fitted on the whole run (all arms)
        if quality_curve:
            record['quality_curve'] = quality_curve
    cell.close()
    record['wall_s'] = time.monotonic() - started
    with open(path, 'w') as f:
        json.dump(record, f, indent=1)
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
    cache = json.load(open(cache_path)) if os.path.exists(cache_path) else {}
    params = study_parameters(os.path.join(TOP, STUDIES[study]['params']))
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


def _validation(cache, genes, scoring):
    from masl_ros.trial import AttemptResult, Outcome
    results = [AttemptResult(**{**r, 'outcome': Outcome(r['outcome'])})
               for r in cache[json.dumps(list(genes))]]
    v = summarize(genes, results, scoring)
    return v, float(np.mean([r.peak_force_n for r in results]))


def report(work, study, out, n_seeds, arms, n_jobs=2):
    """
    Tabulate held-out numbers per arm and seed; write summary.json and a figure.

    Return ``(summary, held-out cache)``.
    """
    records = []
    for arm in arms:
        for name in sorted(os.listdir(work)):
            if name.startswith(f'{study}_{arm}_s') and name.endswith('.json'):
                records.append(json.load(open(os.path.join(work, name))))
    cache = held_out(work, study, records, n_seeds, n_jobs)
    os.makedirs(out, exist_ok=True)
    summary = {'study': study, 'held_out_seeds': n_seeds, 'held_out_root': HELD_OUT_ROOT,
               'runs': []}
    for r in records:
        config = GAConfig.from_dict(r['config'])
        scoring = config.scoring
        grandparent, _ = _validation(cache, r['config']['grandparent'], scoring)

        def measure(genes):
            v, peak = _validation(cache, genes, scoring)
            diff, se = paired_difference(v, grandparent)
            return {'expected_time_s': v.expected_time_s, 'time_se_s': v.time_se_s,
                    'success_rate': v.success_rate, 'mean_force_n': v.mean_force_n,
                    'peak_force_n': peak, 'mean_score': v.mean_score,
                    'minus_grandparent_s': diff, 'minus_grandparent_se_s': se,
                    'outcomes': v.outcome_counts}

        kept = ('arm', 'seed', 'run_id', 'n_attempts', 'outcomes', 'final_quality', 'wall_s',
                'model_notes')
        entry = {k: r.get(k) for k in kept}
        entry['grandparent'] = measure(r['config']['grandparent'])
        entry['answer'] = measure(r['answer_genes'])
        entry['answer_genes'] = r['answer_genes']
        entry['ga_best'] = measure(r['ga_best_genes'])
        entry['ga_best_genes'] = r['ga_best_genes']
        entry['ga_self_estimate_s'] = r['ga_curve'][-1]['best_clan_time_s']
        entry['curve'] = [{'attempts': p['attempts'], 'generation': p['generation'],
                           'answer': p['verdict']['candidates'][p['verdict']['answer']]['label'],
                           'reason': p['verdict']['reason'],
                           'held_out': measure(p['verdict']['candidates']
                                               [p['verdict']['answer']]['genes'])}
                          for p in r['verification_points']]
        entry['ga_curve'] = r['ga_curve']
        summary['runs'].append(entry)
    with open(os.path.join(out, f'{study}_summary.json'), 'w') as f:
        json.dump(summary, f, indent=1)
    print_tables(summary, arms)
    print_progress(summary, arms)
    plot(summary, arms, os.path.join(out, f'{study}.png'))
    return summary, cache


def generation_table(work, study, out, arms):
    """
    Tabulate the studies' generations: per arm, means over seeds.

    Per generation: the GA's best clan time, the children's mean time and success (from the
    stores; failure = t_max), and the model's F, H, Phi, Q.

    Also the paper's Table I claim, per assisted generation: the share of assisted children
    whose mean time is at or below the unassisted children's mean of that generation.
    """
    rows = {}
    records = [json.load(open(os.path.join(work, n))) for n in sorted(os.listdir(work))
               if n.startswith(f'{study}_') and n.endswith('.json') and 'held_out' not in n]
    for arm, rs in _runs_by_arm([r for r in records if r.get('study') == study], arms):
        for r in rs:
            t_max = GAConfig.from_dict(r['config']).scoring.t_max_s
            with TrialStore(os.path.join(work, f"{r['run_id']}.db")) as store:
                children = {}
                for a in store.attempts(r['run_id']):
                    if a.attempt.trial.role == CHILD:
                        time_s = a.result.time_s if a.result.succeeded else t_max
                        children.setdefault(a.attempt.trial.generation, {}).setdefault(
                            a.attempt.trial_id, []).append((time_s, a.result.succeeded))
            quality = {q['generation']: q for q in r.get('quality_curve', [])}
            for g in r['ga_curve']:
                gen = g['generation']
                sequences = [np.mean([t for t, _ in v]) for v in children[gen].values()]
                ok = [s for v in children[gen].values() for _, s in v]
                rows.setdefault((gen, arm), []).append({
                    'best_time_s': g['best_clan_time_s'], 'children_sequences_s': sequences,
                    'children_success': float(np.mean(ok)),
                    **{k: quality.get(gen, {}).get(k, math.nan) for k in QUALITY_FIELDS}})
    table = []
    generations = sorted({gen for gen, _ in rows})
    for gen in generations:
        for arm in arms:
            rs = rows.get((gen, arm))
            if not rs:
                continue
            sequences = [x for r in rs for x in r['children_sequences_s']]
            table.append({'generation': gen, 'arm': arm, 'seeds': len(rs),
                          'best_time_s': float(np.mean([r['best_time_s'] for r in rs])),
                          'children_time_s': float(np.mean(sequences)),
                          'children_sequences_s': sequences,
                          'children_success': float(np.mean([r['children_success'] for r in rs])),
                          **{k: float(np.nanmean([r[k] for r in rs])) for k in QUALITY_FIELDS}})
    base = {t['generation']: t['children_time_s'] for t in table if t['arm'] == arms[0]}
    print(f'| generation | arm | GA best clan time (s) | children mean time (s) | children '
          f'success | F | H | Phi | Q | children at or below {arms[0]} children mean |')
    print('|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|')
    for t in table:
        share = '-' if t['arm'] == arms[0] or t['generation'] not in base else \
            f"{np.mean(np.array(t['children_sequences_s']) <= base[t['generation']]):.0%}"
        print(f"| {t['generation']} | {t['arm']} | {t['best_time_s']:.2f} | "
              f"{t['children_time_s']:.2f} | {t['children_success']:.0%} | "
              f"{t['fitness']:.2f} | {t['horizontal_score']:.2f} | {t['frequency_score']:.2f} | "
              f"{t['quality']:.2f} | {share} |")
    with open(os.path.join(out, f'{study}_generations.json'), 'w') as f:
        json.dump(table, f, indent=1)
    plot_generations(study, table, arms, os.path.join(out, f'{study}_generations.png'))
    return table


def plot_generations(study, table, arms, path):
    """Plot times per generation per arm (left) and the model's quality (right)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    for i, arm in enumerate(arms):
        mine = [t for t in table if t['arm'] == arm]
        if not mine:
            continue
        gens = [t['generation'] for t in mine]
        left.plot(gens, [t['best_time_s'] for t in mine], color=f'C{i}', marker='o',
                  label=f'{arm}: GA best clan (self-estimate)')
        left.plot(gens, [t['children_time_s'] for t in mine], color=f'C{i}', linestyle=':',
                  label=f'{arm}: children mean')
        for name, style in (('quality', '-'), ('fitness', '--'), ('frequency_score', ':')):
            right.plot(gens, [t[name] for t in mine], color=f'C{i}', linestyle=style,
                       label=f'{arm}: {name}')
    left.set_xlabel('generation')
    left.set_ylabel('expected time (s), failure = t_max')
    left.legend(fontsize=7)
    right.set_xlabel('generation')
    right.set_ylabel('model quality (Eqs. 6, 10, 11)')
    right.set_ylim(0, 1.05)
    right.legend(fontsize=7)
    fig.suptitle(f'{study}: per generation, mean over seeds')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def compare(work, task, out, n_seeds, arms, n_jobs=2):
    """Tabulate and plot the held-out answer of every arm at every budget of ``task``."""
    rows = []
    for budget, study in COMPARISONS[task].items():
        summary, cache = report(work, study, out, n_seeds, arms, n_jobs)
        if not summary['runs']:   # this budget not run yet
            continue
        by_arm = dict(_runs_by_arm(summary['runs'], arms))
        reference = {r['seed']: r for r in by_arm.get(REFERENCE_ARM, [])}
        for arm, rs in by_arm.items():
            scoring = GAConfig.from_dict(
                json.load(open(os.path.join(work, f"{rs[0]['run_id']}.json")))['config']).scoring
            versus = [paired_difference(_validation(cache, r['answer_genes'], scoring)[0],
                                        _validation(cache, reference[r['seed']]['answer_genes'],
                                                    scoring)[0])
                      for r in rs if r['seed'] in reference]
            a = [r['answer'] for r in rs]
            times = [x['expected_time_s'] for x in a]
            gain = [x['minus_grandparent_s'] for x in a]
            rows.append({
                'budget': budget, 'study': study, 'arm': arm, 'seeds': [r['seed'] for r in rs],
                'attempts': float(np.mean([r['n_attempts'] for r in rs])),
                'time_s': float(np.mean(times)), 'time_se_s': _se(times),
                'success_rate': float(np.mean([x['success_rate'] for x in a])),
                'mean_force_n': float(np.mean([x['mean_force_n'] for x in a])),
                'minus_grandparent_s': float(np.mean(gain)), 'minus_grandparent_se_s': _se(gain),
                'worse_than_grandparent': sum(x['minus_grandparent_s']
                                              > 2 * x['minus_grandparent_se_s'] for x in a),
                'minus_reference_s': float(np.mean([d for d, _ in versus])) if versus
                else math.nan,
                'minus_reference_se_s': _se([d for d, _ in versus]),
                'better_than_reference': sum(d < -2 * se for d, se in versus),
                'worse_than_reference': sum(d > 2 * se for d, se in versus),
                'grandparent_time_s': rs[0]['grandparent']['expected_time_s'],
                'self_estimate_s': float(np.mean([r['ga_self_estimate_s'] for r in rs]))})
    with open(os.path.join(out, f'{task}_compare.json'), 'w') as f:
        json.dump(rows, f, indent=1)
    print_comparison(rows)
    plot_comparison(task, rows, arms, os.path.join(out, f'{task}_compare.png'))
    return rows


def print_comparison(rows):
    """Print the comparison table (markdown): one row per budget and arm."""
    print(f'| budget | arm | seeds | attempts | answer held out (s) | success | force (N) | '
          f'minus grandparent (s) | worse than gp by 2 SE | minus {REFERENCE_ARM} (s) | '
          f'better / worse than it by 2 SE | self-estimate (s) |')
    print('|---:|---|---:|---:|---:|---:|---:|---:|:---:|---:|:---:|---:|')
    for r in rows:
        versus = '-' if r['arm'] == REFERENCE_ARM else (
            f"{r['minus_reference_s']:+.2f} +- {r['minus_reference_se_s']:.2f}")
        counts = '-' if r['arm'] == REFERENCE_ARM else (
            f"{r['better_than_reference']} / {r['worse_than_reference']}")
        print(f"| {r['budget']} | {r['arm']} | {len(r['seeds'])} | {r['attempts']:.0f} | "
              f"{r['time_s']:.2f} +- {r['time_se_s']:.2f} | {r['success_rate']:.0%} | "
              f"{r['mean_force_n']:.2f} | {r['minus_grandparent_s']:+.2f} +- "
              f"{r['minus_grandparent_se_s']:.2f} | {r['worse_than_grandparent']} | {versus} | "
              f"{counts} | {r['self_estimate_s']:.2f} |")


def plot_comparison(task, rows, arms, path):
    """Held-out time of the answer against the budget, per arm; the grandparent as a line."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, arm in enumerate(arms):
        mine = sorted((r for r in rows if r['arm'] == arm), key=lambda r: r['budget'])
        if mine:
            ax.errorbar([r['attempts'] for r in mine], [r['time_s'] for r in mine],
                        yerr=[r['time_se_s'] for r in mine], color=f'C{i}', marker='o',
                        capsize=3, label=arm)
    ax.axhline(rows[0]['grandparent_time_s'], color='k', linestyle='--',
               label='grandparent')
    ax.set_xscale('log')
    ax.set_xlabel('attempts per run (search + verification)')
    ax.set_ylabel('answer: expected time held out (s), failure = t_max')
    ax.set_title(f'{task}: answer on held-out offsets vs budget (mean +- SE over seeds)')
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _se(values):
    values = np.asarray(values, dtype=float)
    return float(values.std(ddof=1) / math.sqrt(len(values))) if len(values) > 1 else math.nan


def _runs_by_arm(runs, arms):
    """Yield ``(arm, its runs by seed)`` for each arm that has runs, in the order given."""
    for arm in arms:
        rs = sorted([r for r in runs if r['arm'] == arm], key=lambda r: r['seed'])
        if rs:
            yield arm, rs


def print_tables(summary, arms):
    """Print the per-arm table (markdown) of the held-out answer and the GA's own best."""
    runs = summary['runs']
    if not runs:
        return
    gp = runs[0]['grandparent']
    print(f"grandparent held out ({summary['held_out_seeds']} offsets): "
          f"{gp['expected_time_s']:.3f} +- {gp['time_se_s']:.3f} s, success "
          f"{gp['success_rate']:.0%}, mean force {gp['mean_force_n']:.2f} N, peak "
          f"{gp['peak_force_n']:.1f} N")
    print('| arm | answer held-out time, per seed (s) | mean | success | mean / peak force (N) '
          '| minus grandparent per seed (s) | worse / better by 2 SE | <= half grandparent '
          '| GA best held out, mean | GA self-estimate, mean |')
    print('|---|---|---:|---:|---:|---|:---:|:---:|---:|---:|')
    for arm, rs in _runs_by_arm(runs, arms):
        a = [r['answer'] for r in rs]
        times = [x['expected_time_s'] for x in a]
        diffs = [(x['minus_grandparent_s'], x['minus_grandparent_se_s']) for x in a]
        worse = sum(d > 2 * se for d, se in diffs)
        better = sum(d < -2 * se for d, se in diffs)
        half = sum(x['expected_time_s'] <= 0.5 * r['grandparent']['expected_time_s']
                   and x['success_rate'] >= r['grandparent']['success_rate']
                   for x, r in zip(a, rs))
        print(f"| {arm} | {', '.join(f'{t:.2f}' for t in times)} | {np.mean(times):.2f} "
              f"+- {_se(times):.2f} | {np.mean([x['success_rate'] for x in a]):.0%} | "
              f"{np.mean([x['mean_force_n'] for x in a]):.2f} / "
              f"{np.mean([x['peak_force_n'] for x in a]):.1f} | "
              f"{', '.join(f'{d:+.2f} ({se:.2f})' for d, se in diffs)} | {worse} / {better} | "
              f'{half}/{len(rs)} | '
              f"{np.mean([r['ga_best']['expected_time_s'] for r in rs]):.2f} | "
              f"{np.mean([r['ga_self_estimate_s'] for r in rs]):.3f} |")


def print_progress(summary, arms):
    """Print attempts to the grandparent's level and, for assisted arms, to the base's final."""
    runs = summary['runs']
    final = {arm: np.mean([r['answer']['expected_time_s'] for r in rs])
             for arm, rs in _runs_by_arm(runs, arms)}
    print('| arm | attempts until the answer beats the grandparent by 2 SE, per seed | '
          'attempts until the answer reaches the unassisted final level, per seed | '
          'final F / H / Phi / Q (mean) |')
    print('|---|---|---|---|')
    for arm, rs in _runs_by_arm(runs, arms):
        beat = [next((p['attempts'] for p in r['curve']
                      if p['held_out']['minus_grandparent_s']
                      < -2 * p['held_out']['minus_grandparent_se_s']), None) for r in rs]
        base = arm.rsplit('_', 2)[0] if arm.endswith(('model_ranked', 'quality_gated')) \
            else None
        reach = ['-'] * len(rs)
        if base in final:
            reach = [next((p['attempts'] for p in r['curve']
                           if p['held_out']['expected_time_s'] <= final[base]), None)
                     for r in rs]
        q = [r.get('final_quality') or {} for r in rs]
        names = ('fitness', 'horizontal_score', 'frequency_score', 'quality')
        quality = ' / '.join(f'{np.mean([x.get(k, np.nan) for x in q]):.2f}' for k in names)
        print(f"| {arm} | {', '.join(str(b) for b in beat)} | "
              f"{', '.join(str(x) for x in reach)}"
              f"{f' (base {base}: {final[base]:.2f} s)' if base in final else ''} | "
              f'{quality} |')


def plot(summary, arms, path):
    """Held-out time of the current answer against attempts, GA self-estimate beside it."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    runs = summary['runs']
    if not runs:
        return
    fig, ax = plt.subplots(figsize=(8, 5))
    for i, arm in enumerate(arms):
        rs = [r for r in runs if r['arm'] == arm]
        if not rs:
            continue
        colour = f'C{i}'
        xs = [p['attempts'] for p in rs[0]['curve']]
        ys = np.array([[p['held_out']['expected_time_s'] for p in r['curve']] for r in rs])
        ax.errorbar(xs, ys.mean(axis=0), yerr=ys.std(axis=0, ddof=1) / np.sqrt(len(rs))
                    if len(rs) > 1 else None, color=colour, marker='o', capsize=3,
                    label=f'{arm}: answer, held out')
        gx = [g['attempts'] for g in rs[0]['ga_curve']]
        gy = np.array([[g['best_clan_time_s'] for g in r['ga_curve']] for r in rs])
        ax.plot(gx, gy.mean(axis=0), color=colour, linestyle=':',
                label=f'{arm}: GA self-estimate (x: GA attempts)')
    ax.axhline(runs[0]['grandparent']['expected_time_s'], color='k', linestyle='--',
               label='grandparent, held out')
    ax.set_xlabel('attempts (search + verification)')
    ax.set_ylabel('expected time (s), failure = t_max')
    ax.set_title(f"{summary['study']}: the delivered answer on {summary['held_out_seeds']} "
                 'held-out offsets (mean +- SE over seeds)')
    ax.legend(fontsize=7, loc='lower left')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    """Run or report the study."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('command', choices=('run', 'report', 'compare'))
    parser.add_argument('--study', nargs='+', choices=sorted(STUDIES),
                        help='run: one or more, their jobs queued in this order; report: one')
    parser.add_argument('--task', choices=sorted(COMPARISONS),
                        help="compare: the task whose budgets' studies are compared")
    parser.add_argument('--arms', nargs='+', choices=sorted(ARMS),
                        help="default: paper robust (compare: issue 11's six arms)")
    parser.add_argument('--seeds', nargs='+', type=int, default=[1, 2, 3, 4, 5])
    parser.add_argument('--work', required=True, help="folder of the runs' stores and JSON")
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--held-out', type=int, default=100)
    parser.add_argument('--out', default='docs/study_answers')
    args = parser.parse_args(argv)
    os.makedirs(args.work, exist_ok=True)
    if args.arms is None:
        args.arms = list(COMPARE_ARMS) if args.command == 'compare' else ['paper', 'robust']
    if args.command == 'compare':
        if args.task is None:
            parser.error('compare needs --task')
        os.makedirs(args.out, exist_ok=True)
        compare(args.work, args.task, args.out, args.held_out, args.arms, args.jobs)
        return 0
    if not args.study:
        parser.error(f'{args.command} needs --study')
    if args.command == 'run':
        jobs = [(study, arm, seed, args.work) for study in args.study
                for seed in args.seeds for arm in args.arms]
        with multiprocessing.get_context('spawn').Pool(args.jobs, maxtasksperchild=1) as pool:
            for path in pool.imap_unordered(run_one, jobs):
                print(f'done {path}', flush=True)
    else:
        if len(args.study) != 1:
            parser.error('report takes one --study')
        report(args.work, args.study[0], args.out, args.held_out, args.arms, args.jobs)
        if STUDIES[args.study[0]].get('quality_per_generation'):
            generation_table(args.work, args.study[0], args.out, args.arms)
    return 0


if __name__ == '__main__':
    sys.exit(main())
