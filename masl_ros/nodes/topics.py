"""The graph's topic and service names and their QoS, shared by every node (no pybullet here)."""

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

RESULTS_TOPIC = '/trial_results'          # every cell's TrialResult, heard by driver and model
TRIAL_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
# How the driver and the model listen to results: a deep reader queue holds what DDS
# delivers until the executor takes it, so results from many cells at once are not
# overwritten (depth 100 kept 60 of 3000 in graph/test_model_services.py), and a flood is bounded
# (about 10 MB) whatever the middleware's own limits.
RESULTS_QOS = QoSProfile(depth=10_000, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)

# A cell's names, relative to its namespace.
GENE_SEQUENCE = 'gene_sequence'
RUN_ATTEMPT = 'run_attempt'
WRENCH = 'wrench'
JOINT_STATES = 'joint_states'

# The driver's names, relative to its namespace.
GENERATION_SUMMARY = 'generation_summary'
BEST_GENES = 'best_genes'

# The model's services, under the model node's fully qualified name.
PREDICT = 'predict'
GET_QUALITY = 'get_quality'
DIAGNOSTICS = '/diagnostics'


def in_namespace(namespace: str, name: str) -> str:
    """Return the absolute name of ``name`` under a node's namespace or name ('' = root)."""
    namespace = namespace.strip('/')
    return f'/{namespace}/{name}' if namespace else f'/{name}'
