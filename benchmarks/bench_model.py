"""
Time the assistive model: predict 1000 x 60, fit on 5000 samples, quality on 2 and 4 axes.

Run: ``.venv/bin/python benchmarks/bench_model.py [--threads N] [--solver S]``. Each timing is
the median of a few repeats; numbers on a shared machine are noisy.
"""

import argparse
import os
import time


def median_time_s(call, repeats):
    """Median wall time of ``call()`` over ``repeats`` runs, and the last result."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = call()
        times.append(time.perf_counter() - start)
    return sorted(times)[len(times) // 2], result


def main():
    """Print the timings."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--threads', type=int, default=1,
                        help='BLAS threads (set before numpy loads); default 1')
    parser.add_argument('--solver', default='lbfgs', help='MLP solver; default lbfgs')
    args = parser.parse_args()
    for variable in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
        os.environ[variable] = str(args.threads)

    import numpy as np

    from masl_ros.learning.dataset import group_repeats
    from masl_ros.learning.network import from_unit, PerformanceModel
    from masl_ros.learning.quality import assess_quality

    n_genes, n_samples = 60, 5000
    rng = np.random.default_rng(0)
    lo, hi = np.zeros(n_genes), np.linspace(1.0, 60.0, n_genes)
    lo[15:20] = hi[15:20] = 0.0  # reserved elements of stage 0 are constant
    unit = rng.uniform(-1, 1, (n_samples, n_genes))
    genes = from_unit(unit, lo, hi)
    score = (0.5 + 0.2 * np.tanh(unit[:, 0]) - 0.1 * unit[:, 1] ** 2
             + 0.1 * np.sin(2 * unit[:, 2]) * unit[:, 3] + rng.normal(0, 0.03, n_samples))
    print(f'BLAS threads: {args.threads}; machine cores: {os.cpu_count()}')

    model = PerformanceModel(lo, hi, solver=args.solver, random_state=0)
    fit_s, model = median_time_s(lambda: model.fit(genes, score), repeats=3)
    print(f'fit {n_samples} x {n_genes}, hidden {model.hidden_layer_sizes}, solver '
          f'{model.solver}, tol {model.tol}, max_epochs {model.max_epochs}: {fit_s:.2f} s '
          f'({model.n_iter_} iterations, loss {model.loss_:.2e})')

    candidates = genes[:1000]
    predict_s, _ = median_time_s(lambda: model.predict(candidates), repeats=21)
    print(f'predict 1000 x {n_genes}: {predict_s * 1e3:.2f} ms')

    # per-sequence training set: 1000 sequences x 5 repeats
    repeated = np.repeat(genes[:1000], 5, axis=0)
    samples = group_repeats(repeated, np.repeat(score[:1000], 5) + rng.normal(0, 0.03, 5000))
    for mutable in ([0, 1], [0, 1, 2, 3]):
        quality_s, result = median_time_s(
            lambda: assess_quality(model.predict, samples, lo, hi, mutable, genes[0]), repeats=5)
        print(f'quality, {len(mutable)} axes ({result.sampling}): {quality_s * 1e3:.1f} ms; '
              f'Q = {result.quality:.3f}')


if __name__ == '__main__':
    main()
