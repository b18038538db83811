"""Admittance control emulating IRC5 Force Control: force error -> compliant pose offset."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ForceControlSettings:
    """
    Damping of the admittance, as the IRC5 states it (force per unit velocity).

    ``damping_axial_n_s_m`` sets both how fast a part approaches (velocity =
    commanded force / damping) and the force loop's time constant on a contact of
    stiffness k (damping / k); ``max_speed_m_s`` caps the compliant motion. In the tool
    plane the compliance is an impedance: a spring ``stiffness_lateral_n_m`` pulls the
    tool back onto the search pattern, so friction only makes it lag (F / k), while a
    hole wall or chamfer can still push it aside.
    """

    damping_axial_n_s_m: float = 600.0
    damping_lateral_n_s_m: float = 200.0
    stiffness_lateral_n_m: float = 2000.0
    damping_rotational_nm_s_rad: float = 2.0
    max_speed_m_s: float = 0.05


class Admittance:
    """Integrates the tool-frame compliance offset (x, y, z m; rz rad) from the wrench error."""

    def __init__(self, settings):
        self.settings = settings
        self.offset = np.zeros(4)

    def reset(self):
        """Forget the compliance offset (a new primitive starts from the current pose)."""
        self.offset = np.zeros(4)

    def update(self, wrench_tool, force_ref_n, dt_s):
        """
        Advance one control tick: velocity = (reference - measured) / damping, per axis.

        In the tool plane the reference includes the spring pull toward the pattern.

        ``wrench_tool`` is what the tool applies to the world (Fx, Fy, Fz, Mx, My, Mz);
        the reference is ``force_ref_n`` along tool z and zero force and torque in the
        tool plane and about the tool axis. Returns the offset.
        """
        settings = self.settings
        velocity = np.array([
            -(wrench_tool[0] + settings.stiffness_lateral_n_m * self.offset[0])
            / settings.damping_lateral_n_s_m,
            -(wrench_tool[1] + settings.stiffness_lateral_n_m * self.offset[1])
            / settings.damping_lateral_n_s_m,
            (force_ref_n - wrench_tool[2]) / settings.damping_axial_n_s_m])
        velocity = np.clip(velocity, -settings.max_speed_m_s, settings.max_speed_m_s)
        spin = -wrench_tool[5] / settings.damping_rotational_nm_s_rad
        self.offset += np.append(velocity, spin) * dt_s
        return self.offset
