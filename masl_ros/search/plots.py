"""Learning-curve PNGs (expected time of the best clan per generation), drawn headless with Agg."""

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
import numpy as np


def best_clan_time_s(history) -> np.ndarray:
    """Return the expected time (s) of the best clan's winner for each GenerationSummary."""
    return np.array([summary.best_clan.best_mean_time_s for summary in history])


def save_learning_curve(history, path, title: str = '', verdicts=()) -> str:
    """
    Write the learning curve of one run (a ``ClanGA.history``) to ``path``.

    The reference line is the grandparent's expected time: the mean over clans of the
    parents' time in generation 0 (every clan's parent is then the grandparent).
    ``verdicts`` (``verification.Verdict``s) add the verified answer at each point: the
    run's answer, on fresh offsets, beside the GA's own estimate.
    """
    grandparent_time_s = float(np.mean([c.parent_mean_time_s for c in history[0].clans]))
    answers = [(v.generation, v.candidates[v.answer].expected_time_s) for v in verdicts]
    return plot_learning_curves({'best clan': best_clan_time_s(history)}, path,
                                grandparent_time_s, title, reference_label='grandparent',
                                points={'verified answer': answers} if answers else None)


def plot_learning_curves(curves: dict, path, reference_time_s: float = None,
                         title: str = '', reference_label: str = 'reference',
                         points: dict = None) -> str:
    """
    Write a learning-curve PNG to ``path`` and return the path.

    ``curves`` maps a label to the expected time per generation, shape (n_generations,)
    for one run or (n_seeds, n_generations) for several: then the line is the mean and
    the band the spread (min to max) across seeds. ``reference_time_s`` (e.g. the
    grandparent's time) is drawn as a dashed line; ``points`` maps a label to
    ``(generation, time_s)`` pairs drawn as markers.
    """
    figure = Figure(figsize=(6.4, 4.0), dpi=100)
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    for label, times_s in curves.items():
        runs = np.atleast_2d(np.asarray(times_s, dtype=float))
        generations = np.arange(runs.shape[1])
        mean = runs.mean(axis=0)
        (line,) = axes.plot(generations, mean, marker='o', markersize=3,
                            label=f'{label} (n={len(runs)})' if len(runs) > 1 else label)
        if len(runs) > 1:
            axes.fill_between(generations, runs.min(axis=0), runs.max(axis=0),
                              color=line.get_color(), alpha=0.2)
    for label, pairs in (points or {}).items():
        generations, times_s = zip(*pairs)
        axes.plot(generations, times_s, linestyle='none', marker='D', color='black',
                  label=label)
    if reference_time_s is not None:
        axes.axhline(reference_time_s, color='gray', linestyle='--', label=reference_label)
    axes.set_xlabel('generation')
    axes.xaxis.set_major_locator(MaxNLocator(integer=True))
    axes.set_ylabel('expected time of the best clan (s)')
    axes.set_title(title)
    axes.grid(True, alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(path)
    return str(path)
