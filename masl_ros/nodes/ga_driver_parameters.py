"""The ga_driver's parameters: each declared once, with its description and range."""

from masl_ros.nodes.parameters import ParamSpec
from masl_ros.nodes.shared_parameters import DEFAULT_STUDY, GENE_SPACE, SCORING
from masl_ros.search.gene_space import CLAN_GA, OPTIMIZERS, SELECTIONS
from masl_ros.tasks import task_names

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
