"""Serial-chain kinematics of the arm read from its URDF: forward kinematics and Newton IK."""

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


def orientation_error(target, current):
    """Return the rotation vector (rad) taking ``current`` to ``target`` (3x3 matrices)."""
    delta = target @ current.T
    angle = np.arccos(np.clip((np.trace(delta) - 1.0) / 2.0, -1.0, 1.0))
    axis = np.array([delta[2, 1] - delta[1, 2], delta[0, 2] - delta[2, 0],
                     delta[1, 0] - delta[0, 1]])
    if angle < 1e-9:
        return axis / 2.0
    if angle > np.pi - 1e-6:
        # Half-turn: the axis is the dominant column of (delta + I) / 2.
        column = (delta + np.eye(3))[:, np.argmax(np.diag(delta))]
        return np.pi * column / np.linalg.norm(column)
    return axis * angle / (2.0 * np.sin(angle))


def _jacobian(tip, joint_frames):
    origins, axes = (np.array(column).T for column in zip(*joint_frames))
    lever = tip[:3, 3, None] - origins
    linear = axes[[1, 2, 0]] * lever[[2, 0, 1]] - axes[[2, 0, 1]] * lever[[1, 2, 0]]
    return np.vstack([linear, axes])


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

    def frames(self, q):
        """Return the tip transform (4x4) and each joint's world (origin, axis)."""
        rotation = np.eye(3)
        position = np.zeros(3)
        joint_frames = []
        for origin, axis, (skew, skew_2), angle in zip(self._origins, self._axes,
                                                       self._skews, q):
            position = position + rotation @ origin[:3, 3]
            rotation = rotation @ origin[:3, :3]
            joint_frames.append((position, rotation @ axis))
            # Rodrigues: R = I + sin(q) K + (1 - cos(q)) K^2.
            rotation = rotation @ (_EYE + np.sin(angle) * skew + (1.0 - np.cos(angle)) * skew_2)
        tip = _transform(rotation @ self._tip_offset[:3, :3],
                         position + rotation @ self._tip_offset[:3, 3])
        return tip, joint_frames

    def forward(self, q):
        """Return the 4x4 pose of the tip in the base frame at joint positions ``q``."""
        return self.frames(q)[0]

    def jacobian(self, q):
        """Return the 6xN geometric Jacobian (linear; angular) of the tip at ``q``."""
        return _jacobian(*self.frames(q))

    def inverse(self, target, q_seed, iterations=1, damping=1e-6):
        """
        Return joint positions near ``q_seed`` whose tip pose is ``target`` (4x4).

        Damped least-squares Newton steps; from the previous tick's solution one step
        reaches micrometres, since the target moves little per tick.
        """
        q = np.array(q_seed, dtype=float)
        for _ in range(iterations):
            tip, joint_frames = self.frames(q)
            error = np.concatenate([target[:3, 3] - tip[:3, 3],
                                    orientation_error(target[:3, :3], tip[:3, :3])])
            jac = _jacobian(tip, joint_frames)
            q = q + jac.T @ np.linalg.solve(jac @ jac.T + damping * np.eye(6), error)
        return q
