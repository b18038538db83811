"""Gene bounds, mutable mask, Eq. (1) mutation and the validated GA configuration."""

from dataclasses import dataclass, fields
import math

import numpy as np

from masl_ros.checks import count_problem
from masl_ros.search.scoring import score_problems, Scoring


PAPER = 'paper'     # this generation's R-attempt means (the paper's protocol)
POOLED = 'pooled'   # a surviving parent is judged on all its attempts
LCB = 'lcb'         # pooled, ranked by mean - z * SE
RACING = 'racing'   # pooled, adaptive repeats: members clearly behind stop early
SELECTIONS = (PAPER, POOLED, LCB, RACING)

CLAN_GA = 'clan_ga'       # the paper's clan GA (search.optimizers.clan_ga, .racing)
RANDOM_SEARCH = 'random'  # uniform random search (masl_ros.search.optimizers.random_search)
TPE = 'tpe'               # Optuna's TPESampler (masl_ros.search.optimizers.tpe)
CMAES = 'cmaes'           # the cmaes library's CMA, one per clan (search.optimizers.cma_es)
OPTIMIZERS = (CLAN_GA, RANDOM_SEARCH, TPE, CMAES)
# The ga_driver's names of the bounds; every other GAConfig field is a parameter of its name.
PARAMETER_NAMES = {'gene_lo': 'lo', 'gene_hi': 'hi'}


class ConfigError(ValueError):
    """Inconsistent GA parameters; ``problems`` lists every one found, not only the first."""

    def __init__(self, problems):
        self.problems = list(problems)
        super().__init__(
            f'{len(self.problems)} problem(s) in the GA parameters:\n  - '
            + '\n  - '.join(self.problems))


def _vector(name, value, dtype, problems):
    """Return ``value`` as a 1-D array, or None after noting why it is not one."""
    try:
        array = np.array(value, dtype=dtype)
    except (TypeError, ValueError):
        problems.append(f'{name} must be a sequence of numbers, got {value!r}')
        return None
    if array.ndim != 1 or array.size == 0:
        problems.append(f'{name} must be a non-empty 1-D sequence, got shape {array.shape}')
        return None
    if dtype is float and not np.all(np.isfinite(array)):
        bad = np.flatnonzero(~np.isfinite(array)).tolist()
        problems.append(f'{name} must be finite, non-finite at element(s) {bad}')
        return None
    array.setflags(write=False)
    return array


def _length_problems(n_genes, named_vectors):
    return [f'{name} has {len(v)} elements, expected {n_genes} (one per gene, as lo)'
            for name, v in named_vectors if v is not None and len(v) != n_genes]


def _bound_problems(lo, hi):
    return [f'bound of element {i}: lo {lo[i]} > hi {hi[i]}' for i in np.flatnonzero(lo > hi)]


@dataclass(frozen=True, eq=False)
class GeneSpace:
    """Per-element finite range ``[lo, hi]`` and mutable flag of a gene vector."""

    lo: np.ndarray
    hi: np.ndarray
    mutable: np.ndarray

    def __post_init__(self):
        problems = []
        lo = _vector('lo', self.lo, float, problems)
        hi = _vector('hi', self.hi, float, problems)
        mutable = _vector('mutable', self.mutable, bool, problems)
        if lo is not None:
            problems += _length_problems(len(lo), [('hi', hi), ('mutable', mutable)])
            if hi is not None and len(hi) == len(lo):
                problems += _bound_problems(lo, hi)
        if problems:
            raise ConfigError(problems)
        object.__setattr__(self, 'lo', lo)
        object.__setattr__(self, 'hi', hi)
        object.__setattr__(self, 'mutable', mutable)

    @property
    def n_genes(self) -> int:
        """Return the length of a gene vector."""
        return len(self.lo)

    def contains(self, genes) -> bool:
        """Tell whether every element of ``genes`` lies in its range."""
        genes = np.asarray(genes, dtype=float)
        return bool(np.all((genes >= self.lo) & (genes <= self.hi)))

    def mutate(self, parent, sigma, n_children: int, rng: np.random.Generator) -> np.ndarray:
        """
        Make ``n_children`` children of ``parent`` by Eq. (1); returns shape (n, n_genes).

        ``c = p + N(0, diag(sigma^2))`` on mutable elements only; immutable elements are
        copied from the parent. Each element is then held inside its range by clipping to
        ``[lo, hi]`` (a draw past a bound lands on the bound).
        """
        parent = np.asarray(parent, dtype=float)
        noise = rng.normal(0.0, 1.0, size=(n_children, self.n_genes)) * np.asarray(sigma)
        children = parent + np.where(self.mutable, noise, 0.0)  # Eq. (1)
        return np.clip(children, self.lo, self.hi)


@dataclass(frozen=True, eq=False)
class GAConfig:
    """
    Every number of a clan-GA run, checked at construction.

    Construction raises one ``ConfigError`` naming every problem (bounds with lo > hi,
    sigma larger than its range, grandparent outside its bounds, zero clans, vectors of
    the wrong length, non-finite values, ...). Defaults are the paper's valve-body run.

    ``common_offsets`` False is the paper's protocol (each member of a clan draws its own
    start offsets); True gives every member of a clan in a generation the same R offsets
    (common random numbers), so members are compared on equal draws.

    ``selection`` is how a clan's winner is chosen from {parent, children} (``ga.SELECTIONS``):
    ``'paper'`` compares this generation's R-attempt means; ``'pooled'`` lets a surviving
    parent keep every attempt it had as parent (and as the child that took over) and
    compares their mean; ``'lcb'`` pools too and compares lower confidence bounds, mean
    score minus ``lcb_z`` standard errors; ``'racing'`` pools and spends the clan's
    ``(K + 1) R`` attempts adaptively (``masl_ros.search.optimizers.racing``; docs/genes.md).

    ``optimizer`` is what proposes the candidates (``OPTIMIZERS``; docs/search.md): the clan
    GA, or random search, Optuna's TPE or CMA-ES over the same gene space, repeats and
    budget (``masl_ros.search.optimizers``). ``selection`` other than the paper's, ``lcb_z``,
    ``lambda_s`` and ``lambda_f`` are the clan GA's; CMA-ES needs ``n_children >= 2``.
    """

    lo: np.ndarray
    hi: np.ndarray
    mutable: np.ndarray
    sigma0: np.ndarray
    grandparent: np.ndarray
    n_clans: int = 4
    n_children: int = 10
    n_repeats: int = 5
    n_generations: int = 20
    lambda_s: float = 1.0
    lambda_f: float = 0.85
    beta: float = 1.0
    t_max_s: float = 10.0
    f_max_n: float = 50.0
    seed: int = 0
    common_offsets: bool = False
    selection: str = 'paper'
    lcb_z: float = 1.0
    optimizer: str = CLAN_GA

    def __post_init__(self):
        problems = []
        lo = _vector('lo', self.lo, float, problems)
        hi = _vector('hi', self.hi, float, problems)
        mutable = _vector('mutable', self.mutable, bool, problems)
        sigma0 = _vector('sigma0', self.sigma0, float, problems)
        grandparent = _vector('grandparent', self.grandparent, float, problems)
        vectors = [('hi', hi), ('mutable', mutable), ('sigma0', sigma0),
                   ('grandparent', grandparent)]
        if lo is not None:
            problems += _length_problems(len(lo), vectors)
            if all(v is not None and len(v) == len(lo) for _, v in vectors):
                problems += _element_problems(lo, hi, mutable, sigma0, grandparent)
        problems += _count_problems(self)
        if not isinstance(self.common_offsets, bool):
            problems.append(f'common_offsets must be true or false, got {self.common_offsets!r}')
        problems += _selection_problems(self.selection, self.lcb_z)
        problems += _optimizer_problems(self, mutable, sigma0)
        problems += _rate_problems(self.lambda_s, self.lambda_f)
        problems += score_problems(self.beta, self.t_max_s, self.f_max_n)
        if problems:
            raise ConfigError(problems)
        for name, value in [('lo', lo), ('hi', hi), ('mutable', mutable), ('sigma0', sigma0),
                            ('grandparent', grandparent)]:
            object.__setattr__(self, name, value)

    @property
    def space(self) -> GeneSpace:
        """Return bounds and mutable mask as a GeneSpace."""
        return GeneSpace(self.lo, self.hi, self.mutable)

    @property
    def scoring(self) -> Scoring:
        """Return the Eq. (3) score of this run."""
        return Scoring(self.beta, self.t_max_s, self.f_max_n)

    @property
    def n_attempts(self) -> int:
        """Count the attempts of the whole run: ``n_clans x (K + 1) x R x generations``."""
        return self.n_clans * (self.n_children + 1) * self.n_repeats * self.n_generations

    def to_dict(self) -> dict:
        """
        Return plain JSON-able values (lists for vectors), e.g. for the trial store.

        ``common_offsets`` appears only when True, ``selection`` only when not the paper's,
        ``lcb_z`` only with ``'lcb'`` and ``optimizer`` only when not the clan GA: a
        paper-protocol run draws exactly what it drew before the options existed, so its
        stored config (and resume) is unchanged.
        """
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            out[f.name] = value.tolist() if isinstance(value, np.ndarray) else value
        if not self.common_offsets:
            del out['common_offsets']
        if self.selection == PAPER:
            del out['selection']
        if self.selection not in (LCB, RACING):
            del out['lcb_z']
        if self.optimizer == CLAN_GA:
            del out['optimizer']
        return out

    @classmethod
    def from_dict(cls, values: dict) -> 'GAConfig':
        """Build from ``to_dict`` output (or a parameter file); unknown keys are refused."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ConfigError([f'unknown GA parameter(s) {unknown}; allowed: {sorted(known)}'])
        return cls(**values)

    @classmethod
    def from_parameters(cls, params: dict) -> 'GAConfig':
        """Build from ga_driver parameters (a node's or a study file's); other keys are ignored."""
        known = {f.name for f in fields(cls)}
        values = {PARAMETER_NAMES.get(name, name): value for name, value in params.items()}
        return cls(**{name: value for name, value in values.items() if name in known})


def _element_problems(lo, hi, mutable, sigma0, grandparent):
    problems = _bound_problems(lo, hi)
    span = hi - lo
    for i in np.flatnonzero(sigma0 < 0.0):
        problems.append(f'sigma0 of element {i} is {sigma0[i]}, must be >= 0')
    for i in np.flatnonzero(mutable & (sigma0 > span) & (lo <= hi)):
        problems.append(f'sigma0 of mutable element {i} is {sigma0[i]}, larger than its '
                        f'range {span[i]} ([{lo[i]}, {hi[i]}])')
    for i in np.flatnonzero(((grandparent < lo) | (grandparent > hi)) & (lo <= hi)):
        problems.append(f'grandparent element {i} is {grandparent[i]}, outside its bounds '
                        f'[{lo[i]}, {hi[i]}]')
    return problems


def _count_problems(config):
    problems = []
    for name, minimum in [('n_clans', 1), ('n_children', 1), ('n_repeats', 1),
                          ('n_generations', 1), ('seed', 0)]:
        problems.append(count_problem(name, getattr(config, name), minimum))
    return [problem for problem in problems if problem]


def _selection_problems(selection, lcb_z):
    problems = []
    if selection not in SELECTIONS:
        problems.append(f'selection must be one of {", ".join(SELECTIONS)}, got {selection!r}')
    if not (isinstance(lcb_z, (int, float)) and not isinstance(lcb_z, bool)
            and math.isfinite(lcb_z) and lcb_z >= 0):
        problems.append(f'lcb_z must be a finite number >= 0, got {lcb_z!r}')
    return problems


def _optimizer_problems(config, mutable, sigma0):
    if config.optimizer not in OPTIMIZERS:
        return [f'optimizer must be one of {", ".join(OPTIMIZERS)}, got {config.optimizer!r}']
    problems = []
    if config.optimizer != CLAN_GA and mutable is not None and sigma0 is not None \
            and len(mutable) == len(sigma0) and not np.any(mutable & (sigma0 > 0.0)):
        problems.append(f'optimizer {config.optimizer!r} searches the mutable genes with '
                        f'sigma0 > 0, and there are none')
    if config.optimizer != CLAN_GA and config.selection != PAPER:
        problems.append(f'selection {config.selection!r} is a clan-GA option; optimizer '
                        f'{config.optimizer!r} judges each candidate on its R-attempt mean '
                        f'(leave selection at {PAPER!r})')
    if config.optimizer == CMAES and isinstance(config.n_children, int) \
            and config.n_children < 2:
        problems.append(f'optimizer cmaes needs n_children >= 2 (its population), got '
                        f'{config.n_children}')
    return problems


def _rate_problems(lambda_s, lambda_f):
    problems = []
    if not (isinstance(lambda_s, (int, float)) and math.isfinite(lambda_s) and lambda_s > 0):
        problems.append(f'lambda_s must be a finite number > 0, got {lambda_s!r}')
    if not (isinstance(lambda_f, (int, float)) and math.isfinite(lambda_f)
            and 0 < lambda_f <= 1):
        problems.append(f'lambda_f must be in (0, 1], got {lambda_f!r}')
    return problems
