"""Admittance control emulating IRC5 Force Control, and the press that starts it."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ForceControlSettings:
    """
    Damping of the admittance, as the IRC5 states it (force per unit velocity), and the press.

    ``damping_axial_n_s_m`` sets the force loop's time constant on a contact of stiffness
    k (damping / k); ``max_speed_m_s`` caps the compliant motion. In the tool plane the
    compliance is an impedance: a spring ``stiffness_lateral_n_m`` pulls the tool back
    onto the search pattern, so friction only makes it lag (F / k), while a hole wall or
    chamfer can still push it aside.

    The press (IRC5 FCPress1LStart): a pressing stage that starts out of contact first
    feeds along the tool axis at ``approach_speed_m_s`` until the tool-z force reaches
    ``contact_force_n``; then the force reference ramps from the force at contact to the
    commanded force over ``ramp_time_s``, and only then does it hold the command. A
    stage that starts in contact skips the feed. ``approach_speed_m_s`` 0 is the bare
    admittance of earlier versions: the part is driven at commanded force / damping into
    the surface and the touch-down overshoots several times the command.
    """

    damping_axial_n_s_m: float = 600.0
    damping_lateral_n_s_m: float = 200.0
    stiffness_lateral_n_m: float = 2000.0
    damping_rotational_nm_s_rad: float = 2.0
    max_speed_m_s: float = 0.05
    approach_speed_m_s: float = 0.004
    contact_force_n: float = 1.0
    ramp_time_s: float = 0.2

    def __post_init__(self):
        positive = ('damping_axial_n_s_m', 'damping_lateral_n_s_m',
                    'damping_rotational_nm_s_rad', 'max_speed_m_s', 'contact_force_n')
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)!r}')
        for name in ('stiffness_lateral_n_m', 'approach_speed_m_s', 'ramp_time_s'):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)!r}')


class Admittance:
    """Integrates the tool-frame compliance offset (x, y, z m; rz rad) from the wrench error."""

    def __init__(self, settings):
        self.settings = settings
        self.offset = np.zeros(4)

    def reset(self):
        """Forget the compliance offset (a new primitive starts from the current pose)."""
        self.offset = np.zeros(4)

    def update(self, wrench_tool, force_ref_n, dt_s, axial_speed_m_s=None):
        """
        Advance one control tick: velocity = (reference - measured) / damping, per axis.

        In the tool plane the reference includes the spring pull toward the pattern.

        ``wrench_tool`` is what the tool applies to the world (Fx, Fy, Fz, Mx, My, Mz);
        the reference is ``force_ref_n`` along tool z and zero force and torque in the
        tool plane and about the tool axis. ``axial_speed_m_s``, when given, replaces the
        axial force loop by a feed at that speed (the press's approach). Returns the offset.
        """
        settings = self.settings
        fx, fy, fz, _, _, mz = wrench_tool
        x_m, y_m, z_m, rz_rad = self.offset.tolist()
        axial = ((force_ref_n - fz) / settings.damping_axial_n_s_m
                 if axial_speed_m_s is None else axial_speed_m_s)
        velocity = (-(fx + settings.stiffness_lateral_n_m * x_m) / settings.damping_lateral_n_s_m,
                    -(fy + settings.stiffness_lateral_n_m * y_m) / settings.damping_lateral_n_s_m,
                    axial)
        limit = settings.max_speed_m_s
        vx, vy, vz = (min(max(v, -limit), limit) for v in velocity)
        spin = -mz / settings.damping_rotational_nm_s_rad
        self.offset = np.array([x_m + vx * dt_s, y_m + vy * dt_s, z_m + vz * dt_s,
                                rz_rad + spin * dt_s])
        return self.offset


class Press:
    """
    The IRC5-like press of one pressing stage: feed to contact, ramp the force, hold it.

    ``update`` is called once per control tick with the measured wrench and returns the
    compliance offset. Out of contact (tool-z force below half ``contact_force_n``, once
    contact was made) the press feeds again at the approach speed and ramps again from
    the next contact, so a part that drops off an edge does not hit the next surface at
    commanded force / damping. ``in_contact`` tells whether the press holds a contact:
    the search pattern runs only then and holds while the press feeds.
    """

    def __init__(self, settings, force_n):
        self.settings = settings
        self.force_n = force_n
        self.admittance = Admittance(settings)
        self.in_contact = settings.approach_speed_m_s == 0.0
        self._ramp_from_n = force_n
        self._ramp_time_s = 0.0

    def update(self, wrench_tool, dt_s):
        """Advance one control tick from the measured wrench; return the offset."""
        settings = self.settings
        force_n = float(wrench_tool[2])
        if settings.approach_speed_m_s > 0.0:
            if not self.in_contact and force_n >= settings.contact_force_n:
                self.in_contact = True
                self._ramp_from_n = min(force_n, self.force_n)
                self._ramp_time_s = 0.0
            elif self.in_contact and force_n < settings.contact_force_n / 2.0:
                self.in_contact = False
        if not self.in_contact:
            return self.admittance.update(wrench_tool, 0.0, dt_s, settings.approach_speed_m_s)
        self._ramp_time_s += dt_s
        return self.admittance.update(wrench_tool, self.force_ref_n, dt_s)

    @property
    def force_ref_n(self):
        """Return the current axial force reference: the ramp, then the command."""
        if self.settings.ramp_time_s == 0.0:
            return self.force_n
        fraction = min(self._ramp_time_s / self.settings.ramp_time_s, 1.0)
        return self._ramp_from_n + fraction * (self.force_n - self._ramp_from_n)
