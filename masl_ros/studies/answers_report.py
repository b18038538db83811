"""The answers study's report: held-out numbers per arm and seed, per generation, per budget."""

import json
import math
import os

import numpy as np

from masl_ros.search.gene_space import GAConfig
from masl_ros.store import TrialStore
from masl_ros.studies.answers_plots import plot, plot_comparison, plot_generations
from masl_ros.studies.answers_runs import held_out, HELD_OUT_ROOT, QUALITY_FIELDS
from masl_ros.studies.files import dump_json, load_json
from masl_ros.studies.held_out import paired_difference, summarize
from masl_ros.trial import CHILD

# The budgets compared: the study of each budget (attempts, verification included), per task.
COMPARISONS = {
    'valve_body': {440: 'valve_body_440', 1100: 'valve_body_1100', 4400: 'valve_body'},
    'puzzle_2param': {440: 'puzzle_2param_440', 1100: 'puzzle_2param_1100',
                      4400: 'puzzle_2param_4400'},
}
COMPARE_ARMS = ('paper', 'paper_model_ranked', 'random', 'tpe', 'cmaes', 'cmaes_model_ranked')
REFERENCE_ARM = 'paper_model_ranked'   # the best configuration of the answers study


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
                records.append(load_json(os.path.join(work, name)))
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
    dump_json(os.path.join(out, f'{study}_summary.json'), summary)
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
    records = [load_json(os.path.join(work, n)) for n in sorted(os.listdir(work))
               if n.startswith(f'{study}_') and n.endswith('.json') and 'held_out' not in n]
    for arm, rs in _runs_by_arm([r for r in records if r.get('study') == study], arms):
        for r in rs:
            scoring = GAConfig.from_dict(r['config']).scoring
            with TrialStore(os.path.join(work, f"{r['run_id']}.db")) as store:
                children = {}
                for a in store.attempts(r['run_id']):
                    if a.attempt.trial.role == CHILD:
                        time_s = scoring.counted_time_s(a.result)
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
    dump_json(os.path.join(out, f'{study}_generations.json'), table)
    plot_generations(study, table, arms, os.path.join(out, f'{study}_generations.png'))
    return table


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
                load_json(os.path.join(work, f"{rs[0]['run_id']}.json"))['config']).scoring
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
    dump_json(os.path.join(out, f'{task}_compare.json'), rows)
    print_comparison(rows)
    plot_comparison(task, rows, arms, os.path.join(out, f'{task}_compare.png'))
    return rows


def drift(before, after, arms):
    """
    Set the same runs of two reports side by side (``*_summary.json``, e.g. two physics).

    Per arm (``arms``; None: every arm of ``after``) and over all runs found in both (by arm
    and seed): how many hand back the same answer genes, the held-out answer before and
    after (mean +- SE over seeds) and the change per run. Return the rows, the last one
    over all runs (arm ``'all'``); ValueError if no run is in both.
    """
    pairs = {}
    old = {(r['arm'], r['seed']): r for r in before['runs']}
    if arms is None:
        arms = list(dict.fromkeys(r['arm'] for r in after['runs']))
    for r in after['runs']:
        if (r['arm'], r['seed']) in old and r['arm'] in arms:
            pairs.setdefault(r['arm'], []).append((old[r['arm'], r['seed']], r))
    if not pairs:
        raise ValueError(f'no run of the arms {", ".join(arms)} is in both reports')
    rows = []
    for arm, runs in [(arm, pairs[arm]) for arm in arms if arm in pairs] + [
            ('all', [pair for arm in arms for pair in pairs.get(arm, [])])]:
        times = np.array([[b['answer']['expected_time_s'], a['answer']['expected_time_s']]
                          for b, a in runs])
        change = times[:, 1] - times[:, 0]
        rows.append({'arm': arm, 'runs': len(runs),
                     'same_answer_genes': sum(np.array_equal(b['answer_genes'],
                                                             a['answer_genes'])
                                              for b, a in runs),
                     'before_s': float(times[:, 0].mean()), 'before_se_s': _se(times[:, 0]),
                     'after_s': float(times[:, 1].mean()), 'after_se_s': _se(times[:, 1]),
                     'change_s': float(change.mean()), 'change_se_s': _se(change),
                     'mean_abs_change_s': float(np.abs(change).mean())})
    return rows


def print_drift(rows, before, after):
    """Print the drift table (markdown), grandparents first."""
    print(f"grandparent held out: before {before['runs'][0]['grandparent']['expected_time_s']:.3f}"
          f" s, after {after['runs'][0]['grandparent']['expected_time_s']:.3f} s")
    print('| arm | runs | same answer genes | after (s) | before (s) | after minus before (s) | '
          'mean abs change (s) |')
    print('|---|---:|---:|---:|---:|---:|---:|')
    for r in rows:
        print(f"| {r['arm']} | {r['runs']} | {r['same_answer_genes']} | {r['after_s']:.2f} +- "
              f"{r['after_se_s']:.2f} | {r['before_s']:.2f} +- {r['before_se_s']:.2f} | "
              f"{r['change_s']:+.2f} +- {r['change_se_s']:.2f} | {r['mean_abs_change_s']:.2f} |")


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
