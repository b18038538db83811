"""
Closed-form inverse kinematics of a 6R arm with a spherical wrist, such as the IRB-140.

The geometry is read from a :class:`masl_ros.sim.kinematics.SerialChain`: axes z, y, y
(base, shoulder, elbow) and x, y, x (the wrist), every joint frame aligned with the base
at zero, joints 5 and 6 on the wrist centre's x axis. Such an arm decouples (Pieper's
condition): the wrist centre fixes joints 1-3 (a turn about z and a planar two-link
problem), then the wrist's x-y-x Euler angles are joints 4-6. Of the eight solutions, the
one nearest the seed is returned, each angle shifted by whole turns towards the seed.
"""

import math

import numpy as np

_AXES = ((0, 0, 1), (0, 1, 0), (0, 1, 0), (1, 0, 0), (0, 1, 0), (1, 0, 0))
_TURN = 2.0 * math.pi


def _near(angle, seed):
    """Return ``angle`` plus the whole turns that bring it nearest ``seed``."""
    if -math.pi <= seed - angle <= math.pi:   # the common case: no turn to add
        return angle
    return angle + _TURN * round((seed - angle) / _TURN)


def _matmul(a, b):
    """Return the product of two 3x3 matrices given as nested lists (rows)."""
    (a0, a1, a2), (b0, b1, b2) = a[:3], b
    return [[row[0] * b0[j] + row[1] * b1[j] + row[2] * b2[j] for j in (0, 1, 2)]
            for row in (a0, a1, a2)]


class SphericalWristIK:
    """Exact inverse kinematics of ``chain``; a chain of another shape -> ValueError."""

    def __init__(self, chain):
        origins = chain.origins
        axes = [tuple(float(v) for v in axis) for axis in chain.axes]
        flat = all(np.allclose(origin[:3, :3], np.eye(3)) for origin in origins)
        wrist = np.allclose(origins[4][:3, 3], 0.0) and np.allclose(origins[5][1:3, 3], 0.0)
        in_plane = all(abs(origin[1, 3]) < 1e-12 for origin in origins[1:4])
        if chain.dof != 6 or axes != list(_AXES) or not flat or not wrist or not in_plane:
            raise ValueError(f'closed-form IK needs joint axes {_AXES} with aligned frames, '
                             f'no lateral offsets and a spherical wrist; got axes {axes}')
        self._base = origins[0][:3, 3]
        self._shoulder = origins[1][:3, 3]              # from joint 1, in its frame
        self._upper = origins[2][[0, 2], 3]             # (x, z) of the upper arm
        self._fore = origins[3][[0, 2], 3]              # (x, z) to the wrist centre
        self._flange_m = float(origins[5][0, 3])        # wrist centre to joint 6, along x
        tip = chain.tip_offset
        self._tip_rotation_t = tip[:3, :3].T.tolist()
        self._tip_position = tip[:3, 3].tolist()
        upper, fore = self._upper, self._fore
        self._elbow_cos = float(upper @ fore)
        self._elbow_sin = float(upper[0] * fore[1] - upper[1] * fore[0])
        self._elbow_norm = math.hypot(self._elbow_cos, self._elbow_sin)
        self._lengths_sq = float(upper @ upper + fore @ fore)
        self._base, self._shoulder = self._base.tolist(), self._shoulder.tolist()
        self._upper, self._fore = upper.tolist(), fore.tolist()

    def inverse(self, target, q_seed):
        """Return the joint positions (rad, a list) nearest ``q_seed`` whose tip is ``target``."""
        pose = target.tolist() if isinstance(target, np.ndarray) else target   # 4x4
        seed = [float(q) for q in q_seed]
        rotation_6 = _matmul(pose, self._tip_rotation_t)
        (tx, ty, tz), base, flange_m = self._tip_position, self._base, self._flange_m
        wrist = [row[3] - (r0 * tx + r1 * ty + r2 * tz) - flange_m * r0 - offset
                 for row, (r0, r1, r2), offset in zip(pose, rotation_6, base)]
        q1, q2, q3 = self._arm(wrist, seed)
        # R3 = Rz(q1) Ry(q2 + q3); the wrist turns R3^T R6.
        cz, sz = math.cos(q1), math.sin(q1)
        cy, sy = math.cos(q2 + q3), math.sin(q2 + q3)
        arm_rotation_t = [[cz * cy, sz * cy, -sy], [-sz, cz, 0.0], [cz * sy, sz * sy, cy]]
        q4, q5, q6 = self._wrist(_matmul(arm_rotation_t, rotation_6), seed)
        return [q1, q2, q3, q4, q5, q6]

    def _arm(self, wrist, q_seed):
        """Return joints 1-3 that put the wrist centre at ``wrist`` (from joint 1's origin)."""
        q1 = _near(math.atan2(wrist[1], wrist[0]), q_seed[0])
        if abs(_near(q1 + math.pi, q_seed[0]) - q_seed[0]) < abs(q1 - q_seed[0]):
            q1 = _near(q1 + math.pi, q_seed[0])   # the seed reaches over backwards
        radial = wrist[0] * math.cos(q1) + wrist[1] * math.sin(q1) - self._shoulder[0]
        height = wrist[2] - self._shoulder[2]
        # |w|^2 = |upper|^2 + |fore|^2 + 2 upper . Ry(q3) fore = ... + 2 (C cos q3 + S sin q3)
        reach = (radial * radial + height * height - self._lengths_sq) / 2.0
        spread = math.acos(max(-1.0, min(1.0, reach / self._elbow_norm)))
        centre = math.atan2(self._elbow_sin, self._elbow_cos)
        q3 = _near(centre + spread, q_seed[2])
        other_elbow = _near(centre - spread, q_seed[2])
        if abs(other_elbow - q_seed[2]) < abs(q3 - q_seed[2]):
            q3 = other_elbow
        c3, s3 = math.cos(q3), math.sin(q3)
        upper, fore = self._upper, self._fore
        # Ry(q) turns a vector's angle from z towards x by q: q2 = angle(w) - angle(v).
        reached_x = upper[0] + fore[0] * c3 + fore[1] * s3
        reached_z = upper[1] - fore[0] * s3 + fore[1] * c3
        q2 = _near(math.atan2(radial, height) - math.atan2(reached_x, reached_z), q_seed[1])
        return q1, q2, q3

    @staticmethod
    def _wrist(rotation, q_seed):
        """Return joints 4-6 with Rx(q4) Ry(q5) Rx(q6) = ``rotation``, nearest the seed."""
        # Rx(a) Ry(b) Rx(c): m00 = cos b, (m10, m20) = sin b (sin a, -cos a),
        # (m01, m02) = sin b (sin c, cos c).
        m = rotation
        sin_b = math.hypot(m[1][0], m[2][0])
        if sin_b < 1e-9:   # wrist singularity: Rx(q4 + q6) alone is fixed; keep q4
            q6 = _near(math.atan2(m[2][1], m[1][1]) - q_seed[3], q_seed[5])
            return q_seed[3], _near(math.atan2(0.0, m[0][0]), q_seed[4]), q6
        seed_4, seed_5, seed_6 = q_seed[3:]
        q4 = _near(math.atan2(m[1][0], -m[2][0]), seed_4)
        q5 = _near(math.atan2(sin_b, m[0][0]), seed_5)
        q6 = _near(math.atan2(m[0][1], m[0][2]), seed_6)
        # the flipped wrist: (q4 + pi, -q5, q6 + pi)
        flipped = (_near(q4 + math.pi, seed_4), _near(-q5, seed_5), _near(q6 + math.pi, seed_6))
        if (abs(flipped[0] - seed_4) + abs(flipped[1] - seed_5) + abs(flipped[2] - seed_6)
                < abs(q4 - seed_4) + abs(q5 - seed_5) + abs(q6 - seed_6)):
            return flipped
        return q4, q5, q6
