"""The ATI Gamma F/T sensor: the reaction of the sensor joint, tared and averaged per tick."""

import numpy as np
import pybullet


class FtSensor:
    """
    Wrist wrench in the tool frame, N and N·m, as the tool applies it to the world.

    The sensor joint's frame is aligned with the tool frame, so the joint reaction
    (pybullet reports the force the sensor exerts on the tool subtree) is already in
    tool axes: pressing the part down along tool z reads positive ``Fz``.
    """

    def __init__(self, client, body, joint):
        self.client = client
        self.body = body
        self.joint = joint
        pybullet.enableJointForceTorqueSensor(body, joint, True, physicsClientId=client)
        self.bias = np.zeros(6)
        self._sum = [0.0] * 6
        self._count = 0

    def raw(self):
        """Return the unbiased joint reaction of the last physics step."""
        return np.array(pybullet.getJointState(self.body, self.joint,
                                               physicsClientId=self.client)[2])

    def sample(self):
        """Accumulate the reading of the physics step just taken."""
        reading = pybullet.getJointState(self.body, self.joint, physicsClientId=self.client)[2]
        self._sum = [total + value for total, value in zip(self._sum, reading)]
        self._count += 1

    def tare(self):
        """Zero the sensor on the current reading (free space: the tool weight only)."""
        self.bias = self.raw()
        self._sum = [0.0] * 6
        self._count = 0

    def wrench(self):
        """Return the tared wrench averaged over the samples since the last call."""
        if self._count == 0:
            return self.raw() - self.bias
        mean = np.array(self._sum) / self._count
        self._sum = [0.0] * 6
        self._count = 0
        return mean - self.bias
