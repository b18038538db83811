"""
The simulated IRC5 cell: the IRB-140 in PyBullet with F/T sensing and force control.

``cell`` runs gene sequences (``Cell.run_attempt``); ``robot``, ``kinematics`` and
``wrist_ik`` are the arm; ``ft_sensor`` the wrist sensor; ``force_control`` the IRC5-like
press and admittance loop; ``primitives`` the search patterns; ``render`` pictures.
"""

from masl_ros._exports import lazy_exports

__all__, __getattr__ = lazy_exports(__name__, {'masl_ros.sim.cell': ('Cell',)})
