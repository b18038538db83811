"""The parameters the GA driver and the model declare alike: the gene space and Eq. (3)."""

from masl_ros.nodes.parameters import ParamSpec
from masl_ros.tasks.presets import valve_body_ga_parameters

DEFAULT_STUDY = valve_body_ga_parameters()   # every node starts on the valve body's study

GENE_SPACE = (
    ParamSpec('gene_lo', DEFAULT_STUDY['lo'].tolist(), 'Lower bound of every gene element (the '
              'model maps it to -1).'),
    ParamSpec('gene_hi', DEFAULT_STUDY['hi'].tolist(), 'Upper bound of every gene element (the '
              'model maps it to 1).'),
    ParamSpec('mutable', DEFAULT_STUDY['mutable'].tolist(), 'Which gene elements evolve (and the '
              "model's quality surface spans)."),
)
SCORING = (
    ParamSpec('beta', 1.0, 'Weight of time against force in the score, Eq. (3).', 0.0, 1.0),
    ParamSpec('t_max_s', 10.0, 'Time that scores 0, Eq. (3), s.', 1e-3, 1e4),
    ParamSpec('f_max_n', 50.0, 'Mean force that scores 0, Eq. (3), N.', 1e-3, 1e4),
)
