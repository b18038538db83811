"""Serial-chain kinematics of the arm read from its URDF: forward kinematics and its geometry."""

import xml.etree.ElementTree as ElementTree

import numpy as np


_EYE = np.eye(3)


def _rotation(axis, angle):
    x, y, z = axis
    c, s, v = np.cos(angle), np.sin(angle), 1.0 - np.cos(angle)
    return np.array([[c + x * x * v, x * y * v - z * s, x * z * v + y * s],
                     [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
                     [z * x * v - y * s, z * y * v + x * s, c + z * z * v]])


def _rpy_matrix(roll, pitch, yaw):
    return (_rotation((0, 0, 1), yaw) @ _rotation((0, 1, 0), pitch)
            @ _rotation((1, 0, 0), roll))


def _transform(rotation, translation):
    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    matrix[:3, 3] = translation
    return matrix


class SerialChain:
    """The joints from ``base`` to ``tip`` of a URDF; revolute joints are the variables."""

    def __init__(self, urdf_text, base, tip):
        joints = {}
        for joint in ElementTree.fromstring(urdf_text).iter('joint'):
            joints[joint.find('child').get('link')] = joint
        chain = []
        link = tip
        while link != base:
            joint = joints[link]
            chain.append(joint)
            link = joint.find('parent').get('link')
        # Fixed joints are folded into the next origin: one (origin, axis) per variable.
        self._origins = []
        self._axes = []
        self._skews = []
        pending = np.eye(4)
        for joint in reversed(chain):
            origin = joint.find('origin')
            xyz = [float(v) for v in origin.get('xyz', '0 0 0').split()]
            rpy = [float(v) for v in origin.get('rpy', '0 0 0').split()]
            pending = pending @ _transform(_rpy_matrix(*rpy), xyz)
            if joint.get('type') == 'revolute':
                axis = np.array([float(v) for v in joint.find('axis').get('xyz').split()])
                self._origins.append(pending)
                axis = axis / np.linalg.norm(axis)
                self._axes.append(axis)
                skew = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                                 [-axis[1], axis[0], 0.0]])
                self._skews.append((skew, skew @ skew))
                pending = np.eye(4)
        self._tip_offset = pending
        self.dof = len(self._axes)

    @property
    def origins(self):
        """Return each revolute joint's origin (4x4) in the frame of the joint before it."""
        return list(self._origins)

    @property
    def axes(self):
        """Return each revolute joint's unit axis in its own frame."""
        return list(self._axes)

    @property
    def tip_offset(self):
        """Return the tip's pose (4x4) in the last revolute joint's frame."""
        return self._tip_offset.copy()

    def forward(self, q):
        """Return the 4x4 pose of the tip in the base frame at joint positions ``q``."""
        rotation = np.eye(3)
        position = np.zeros(3)
        for origin, (skew, skew_2), angle in zip(self._origins, self._skews, q):
            position = position + rotation @ origin[:3, 3]
            rotation = rotation @ origin[:3, :3]
            # Rodrigues: R = I + sin(q) K + (1 - cos(q)) K^2.
            rotation = rotation @ (_EYE + np.sin(angle) * skew + (1.0 - np.cos(angle)) * skew_2)
        return _transform(rotation @ self._tip_offset[:3, :3],
                          position + rotation @ self._tip_offset[:3, 3])
