"""The answers study's figures: held-out answers against attempts, generations and budgets."""

import numpy as np


def _pyplot():
    """Return ``matplotlib.pyplot`` drawing headless (Agg), imported only when a figure is due."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def plot(summary, arms, path):
    """Held-out time of the current answer against attempts, GA self-estimate beside it."""
    plt = _pyplot()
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


def plot_generations(study, table, arms, path):
    """Plot times per generation per arm (left) and the model's quality (right)."""
    plt = _pyplot()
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


def plot_comparison(task, rows, arms, path):
    """Held-out time of the answer against the budget, per arm; the grandparent as a line."""
    plt = _pyplot()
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
