"""Specification of the IRB-140 model: kinematics, limits and speeds from the data sheet."""

import math
import xml.etree.ElementTree as ElementTree

import numpy as np
import pybullet
import pytest

from masl_ros.sim.kinematics import SerialChain
from masl_ros.sim.robot import ARM_URDF, merged_urdf, Robot
from masl_ros.sim.wrist_ik import SphericalWristIK
from masl_ros.tasks import get_task


@pytest.fixture(scope='module')
def robot():
    client = pybullet.connect(pybullet.DIRECT)
    task = get_task('valve_body')
    yield Robot(client, task.tool_file, task.tool_substitutions())
    pybullet.disconnect(physicsClientId=client)


def _link_position(robot, name):
    state = pybullet.getLinkState(robot.body, robot.link(name), computeForwardKinematics=True,
                                  physicsClientId=robot.client)
    return np.array(state[4]), np.array(pybullet.getMatrixFromQuaternion(state[5]))


def test_zero_pose_matches_the_published_wrist_centre_and_flange(robot):
    robot.set_joints(np.zeros(6))
    wrist, _ = _link_position(robot, 'link_5')
    flange, _ = _link_position(robot, 'link_6')
    np.testing.assert_allclose(wrist, [0.450, 0.0, 0.712], atol=1e-6)
    np.testing.assert_allclose(flange, [0.515, 0.0, 0.712], atol=1e-6)


def test_tool0_z_points_along_link6_x(robot):
    robot.set_joints(np.zeros(6))
    _, rotation = _link_position(robot, 'tool0')
    np.testing.assert_allclose(rotation.reshape(3, 3)[:, 2], [1.0, 0.0, 0.0], atol=1e-6)


def test_joint_limits_and_speeds_are_the_data_sheet(robot):
    limits_deg = [(-180, 180), (-90, 110), (-230, 50), (-200, 200), (-115, 115), (-400, 400)]
    speeds_deg_s = [200, 200, 260, 360, 360, 450]
    np.testing.assert_allclose(robot.lower_rad, np.radians([lo for lo, _ in limits_deg]),
                               atol=1e-5)
    np.testing.assert_allclose(robot.upper_rad, np.radians([hi for _, hi in limits_deg]),
                               atol=1e-5)
    np.testing.assert_allclose(robot.max_speed_rad_s, np.radians(speeds_deg_s), atol=1e-5)


def test_every_link_has_an_explicit_inertial_and_the_arm_weighs_98_kg():
    task = get_task('valve_body')
    urdf = ElementTree.fromstring(merged_urdf(task.tool_file, task.tool_substitutions()))
    masses = {}
    for link in urdf.iter('link'):
        inertial = link.find('inertial')
        assert inertial is not None, link.get('name')
        assert inertial.find('inertia') is not None, link.get('name')
        masses[link.get('name')] = float(inertial.find('mass').get('value'))
    assert all(mass > 0 for mass in masses.values())
    arm = ['base_link'] + [f'link_{i}' for i in range(1, 7)]
    assert math.isclose(sum(masses[name] for name in arm), 98.0)
    assert math.isclose(masses['ft_sensor'], 0.26)


def test_numpy_chain_agrees_with_pybullet(robot):
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, 6)
        robot.set_joints(q)
        position, quaternion = robot.tcp_pose()
        pose = robot.chain.forward(q)
        np.testing.assert_allclose(pose[:3, 3], position, atol=1e-6)
        np.testing.assert_allclose(pose[:3, :3].ravel(),
                                   pybullet.getMatrixFromQuaternion(quaternion), atol=1e-6)


def test_inverse_kinematics_is_exact_and_returns_the_solution_nearest_the_seed(robot):
    rng = np.random.default_rng(4)
    for _ in range(200):
        q = rng.uniform(0.9 * robot.lower_rad, 0.9 * robot.upper_rad)
        pose = robot.chain.forward(q)
        solved = robot.inverse_kinematics(pose, q + rng.uniform(-1e-3, 1e-3, 6))
        np.testing.assert_allclose(robot.chain.forward(solved), pose, atol=1e-12)
        if abs(q[4]) > 0.05 and abs(q[2] + math.pi / 2) > 0.05:   # away from singularities
            np.testing.assert_allclose(solved, q, atol=1e-9)


def test_inverse_kinematics_keeps_the_seeds_elbow_wrist_and_whole_turns(robot):
    q = np.array([0.3, 0.4, -0.2, 0.5, 0.9, -0.4])
    pose = robot.chain.forward(q)
    turned = q + [0.0, 0.0, 0.0, 2 * math.pi, 0.0, -2 * math.pi]
    np.testing.assert_allclose(robot.inverse_kinematics(pose, turned), turned, atol=1e-9)
    flipped_wrist = np.array([q[0], q[1], q[2], q[3] + math.pi, -q[4], q[5] + math.pi])
    np.testing.assert_allclose(robot.chain.forward(flipped_wrist), pose, atol=1e-12)
    np.testing.assert_allclose(robot.inverse_kinematics(pose, flipped_wrist), flipped_wrist,
                               atol=1e-9)
    other_elbow = robot.inverse_kinematics(pose, q + [0, -0.6, -2.0, 0, 0, 0])
    np.testing.assert_allclose(robot.chain.forward(other_elbow), pose, atol=1e-12)
    assert other_elbow[2] < -math.pi / 2 < q[2]   # the stretched arm separates the elbows


def test_closed_form_ik_refuses_an_arm_without_a_spherical_wrist():
    arm = ElementTree.parse(ARM_URDF).getroot()
    next(joint for joint in arm.iter('joint') if joint.get('name') == 'joint_5').find(
        'origin').set('xyz', '0.01 0 0')
    chain = SerialChain(ElementTree.tostring(arm, encoding='unicode'), 'base_link', 'link_6')
    with pytest.raises(ValueError, match='spherical wrist'):
        SphericalWristIK(chain)


def test_the_servo_holds_every_joint_to_its_data_sheet_speed(robot):
    robot.set_joints(np.zeros(6))
    robot.command(np.full(6, 0.8))   # far targets: the servo would go faster unlimited
    fastest_rad_s = np.zeros(6)
    for _ in range(60):
        pybullet.stepSimulation(physicsClientId=robot.client)
        fastest_rad_s = np.maximum(fastest_rad_s, np.abs(robot.joint_state()[1]))
    assert np.all(fastest_rad_s <= robot.max_speed_rad_s * 1.001)
    assert np.all(fastest_rad_s >= robot.max_speed_rad_s * 0.5)   # and the limit was reached
