"""The simulated IRB-140 arm: loads the URDF with a task's tool, reads poses, drives the joints."""

import os
import tempfile
import xml.etree.ElementTree as ElementTree

import numpy as np
import pybullet

from masl_ros.sim.kinematics import SerialChain
from masl_ros.sim.wrist_ik import SphericalWristIK


def _urdf_dir():
    """Return the robot description folder: the source tree's, else the installed share."""
    package_parent = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    source = os.path.join(package_parent, 'urdf')
    # Installed: <prefix>/lib/pythonX.Y/site-packages/masl_ros -> <prefix>/share/masl_ros/urdf.
    prefix = os.path.dirname(os.path.dirname(os.path.dirname(package_parent)))
    installed = os.path.join(prefix, 'share', 'masl_ros', 'urdf')
    return source if os.path.isdir(source) else installed


URDF_DIR = _urdf_dir()
ARM_URDF = os.path.join(URDF_DIR, 'irb140.urdf')
ARM_JOINTS = tuple(f'joint_{i}' for i in range(1, 7))
SENSOR_JOINT = 'ft_sensor_joint'
TOOL_ATTACH_LINK = 'tool_adapter'


def merged_urdf(tool_file, substitutions):
    """
    Return URDF text of the arm with the tool fragment hung on ``tool_adapter``.

    ``substitutions`` maps placeholder names in the tool file to numbers (m).
    """
    tool_text = open(os.path.join(URDF_DIR, tool_file)).read()
    for name, value in substitutions.items():
        tool_text = tool_text.replace(name, f'{value:.6g}')
    arm = ElementTree.parse(ARM_URDF).getroot()
    for element in ElementTree.fromstring(tool_text):
        if element.tag in ('link', 'joint'):
            arm.append(element)
    return ElementTree.tostring(arm, encoding='unicode')


def _link_indices(body, client):
    names = {pybullet.getBodyInfo(body, physicsClientId=client)[0].decode(): -1}
    joints = {}
    for index in range(pybullet.getNumJoints(body, physicsClientId=client)):
        info = pybullet.getJointInfo(body, index, physicsClientId=client)
        joints[info[1].decode()] = info
        names[info[12].decode()] = index
    return names, joints


class Robot:
    """The IRB-140 multibody in one pybullet client, with the joint data-sheet limits."""

    def __init__(self, client, tool_file, substitutions):
        self.client = client
        urdf_text = merged_urdf(tool_file, substitutions)
        self.chain = SerialChain(urdf_text, 'base_link', 'tcp')
        self._ik = SphericalWristIK(self.chain)
        with tempfile.NamedTemporaryFile('w', suffix='.urdf', delete=False) as handle:
            handle.write(urdf_text)
        try:
            self.body = pybullet.loadURDF(
                handle.name, useFixedBase=True,
                flags=pybullet.URDF_USE_IMPLICIT_CYLINDER, physicsClientId=client)
        finally:
            os.unlink(handle.name)
        self.link_index, joints = _link_indices(self.body, client)
        self.joint_indices = [joints[name][0] for name in ARM_JOINTS]
        self.joint_names = ARM_JOINTS
        self.lower_rad = np.array([joints[name][8] for name in ARM_JOINTS])
        self.upper_rad = np.array([joints[name][9] for name in ARM_JOINTS])
        self.max_speed_rad_s = np.array([joints[name][11] for name in ARM_JOINTS])
        self.max_effort_nm = np.array([joints[name][10] for name in ARM_JOINTS])
        self._efforts_nm = [float(effort) for effort in self.max_effort_nm]
        self._limits_rad = list(zip(self.lower_rad.tolist(), self.upper_rad.tolist()))
        self._limit_speeds()
        self.sensor_joint = joints[SENSOR_JOINT][0]
        self.tcp_link = self.link_index['tcp']
        for link in range(-1, pybullet.getNumJoints(self.body, physicsClientId=client)):
            pybullet.changeDynamics(self.body, link, linearDamping=0.0, angularDamping=0.0,
                                    physicsClientId=client)

    def link(self, name):
        """Return the link index of ``name``."""
        return self.link_index[name]

    def contact_links(self, names):
        """Let only the links ``names`` collide (the part); all other arm links never do."""
        for link in self.link_index.values():
            collides = link in [self.link_index[name] for name in names]
            pybullet.setCollisionFilterGroupMask(self.body, link, int(collides), int(collides),
                                                 physicsClientId=self.client)

    def tcp_pose(self):
        """Return (position, quaternion xyzw) of the TCP frame in world coordinates."""
        state = pybullet.getLinkState(self.body, self.tcp_link, computeForwardKinematics=True,
                                      physicsClientId=self.client)
        return np.array(state[4]), np.array(state[5])

    def tcp_position(self):
        """Return the (x, y, z) of the TCP in world coordinates, m: the cheap half of tcp_pose."""
        return pybullet.getLinkState(self.body, self.tcp_link, computeForwardKinematics=True,
                                     physicsClientId=self.client)[4]

    def joint_state(self):
        """Return (positions rad, velocities rad/s) of the six arm joints."""
        states = pybullet.getJointStates(self.body, self.joint_indices,
                                         physicsClientId=self.client)
        return (np.array([s[0] for s in states]), np.array([s[1] for s in states]))

    def set_joints(self, positions_rad):
        """Put the arm at ``positions_rad`` at rest (scene setup only)."""
        for index, q in zip(self.joint_indices, positions_rad):
            pybullet.resetJointState(self.body, index, q, 0.0, physicsClientId=self.client)
        self.command(positions_rad)

    def inverse_kinematics(self, target, q_seed):
        """Return the joint positions (rad) nearest ``q_seed`` putting the TCP at ``target``."""
        return self._ik.inverse(target, q_seed)

    def outside_limits(self, positions_rad):
        """Return the indices of the joints whose ``positions_rad`` are beyond their limits."""
        return [k for k, (q, (lower, upper)) in enumerate(zip(positions_rad, self._limits_rad))
                if q < lower or q > upper]

    def command(self, positions_rad):
        """Send joint position targets to the servo, within torque and data-sheet speed."""
        pybullet.setJointMotorControlArray(
            self.body, self.joint_indices, pybullet.POSITION_CONTROL,
            targetPositions=list(positions_rad), forces=self._efforts_nm,
            physicsClientId=self.client)

    def _limit_speeds(self):
        """
        Set each servo's data-sheet speed limit once, holding the loaded (zero) pose.

        pybullet keeps a servo's speed limit until it is set again, and the per-tick
        ``setJointMotorControlArray`` cannot set it.
        """
        for index, speed, effort in zip(self.joint_indices, self.max_speed_rad_s,
                                        self.max_effort_nm):
            pybullet.setJointMotorControl2(
                self.body, index, pybullet.POSITION_CONTROL, targetPosition=0.0,
                force=float(effort), maxVelocity=float(speed), physicsClientId=self.client)
