"""The sun gear: a 31-tooth sun gear through a round hub, turned to mesh three free planets."""

from dataclasses import dataclass
import math

import numpy as np
import pybullet

from masl_ros.tasks.base import (check_signs, OffsetRotatedOptions, OffsetRotatedTask,
                                 soft_contacts, tool_down_pose, tool_x_angle_rad)
from masl_ros.tasks.box_walls import Box, polygon_hole_boxes, static_boxes
from masl_ros.tasks.registry import register_task

SUN_TEETH = 31                 # the paper's sun gear
PLANET_TEETH = 15              # a hub and 15 teeth: pybullet's 16 shapes of one compound
PLANETS = 3
SUN_PITCH_RAD = 2.0 * math.pi / SUN_TEETH
PLANET_PITCH_RAD = 2.0 * math.pi / PLANET_TEETH
ADDENDUM = 1.0                 # tip radius = pitch radius + ADDENDUM module
DEDENDUM = 1.4                 # root radius = pitch radius - DEDENDUM module (standard 1.25)
HUB_SIDES = 32                 # the hub's round opening, a 32-gon of boxes
PLANET_MASS_KG = 0.02
PLANET_FLOAT_M = 0.0005        # planets' gap above the carrier floor
PLATE_GAP_M = 0.0003           # planets' gap below the hub plate


def _gear_tooth_boxes(teeth, module_m, tooth_width_m, length_m, phase_rad):
    """Return the boxes of a straight-toothed gear's teeth (local frame, z 0..length)."""
    pitch_radius_m = module_m * teeth / 2.0
    root_m = pitch_radius_m - DEDENDUM * module_m
    tip_m = pitch_radius_m + ADDENDUM * module_m
    boxes = []
    for k in range(teeth):
        angle = phase_rad + 2.0 * math.pi * k / teeth
        middle_m = (root_m + tip_m) / 2.0
        boxes.append(Box(((tip_m - root_m) / 2.0, tooth_width_m / 2.0, length_m / 2.0),
                         (middle_m * math.cos(angle), middle_m * math.sin(angle), 0.0),
                         tuple(pybullet.getQuaternionFromEuler([0.0, 0.0, angle]))))
    return boxes


@dataclass(frozen=True, kw_only=True)
class SunGearOptions(OffsetRotatedOptions):
    """The sun gear's geometry, start uncertainty and contact (m, rad, N m, N/m); checked."""

    offset_range_m: float = 0.001
    module_m: float = 0.001
    backlash_m: float = 0.001
    sun_length_m: float = 0.01
    planet_face_width_m: float = 0.006
    planet_friction_nm: float = 0.01
    hub_depth_m: float = 0.002
    hub_clearance_m: float = 0.0006
    insertion_depth_m: float = 0.0015
    contact_stiffness_n_m: float = 3e3
    friction: float = 0.3

    def __post_init__(self):
        check_signs({'module_m': self.module_m, 'backlash_m': self.backlash_m,
                     'sun_length_m': self.sun_length_m,
                     'planet_face_width_m': self.planet_face_width_m,
                     'hub_depth_m': self.hub_depth_m, 'hub_clearance_m': self.hub_clearance_m,
                     'insertion_depth_m': self.insertion_depth_m},
                    {'planet_friction_nm': self.planet_friction_nm})
        super().__post_init__()
        circular_pitch_m = math.pi * self.module_m
        if self.backlash_m >= circular_pitch_m:
            raise ValueError(f'backlash_m={self.backlash_m} leaves no teeth; allowed (0, the '
                             f'circular pitch {circular_pitch_m:.5f} m)')
        if self.insertion_depth_m >= self.planet_face_width_m:
            raise ValueError(f'insertion_depth_m={self.insertion_depth_m}; allowed (0, '
                             f'planet_face_width_m={self.planet_face_width_m})')
        reach_m = self.hub_depth_m + PLATE_GAP_M + self.insertion_depth_m
        if self.sun_length_m <= reach_m:
            raise ValueError(f'sun_length_m={self.sun_length_m} is too short to reach '
                             f'insertion_depth_m below the planets; allowed > {reach_m:.4f}')


@register_task
class SunGear(OffsetRotatedTask):
    """
    A 31-tooth sun gear into the middle of three free planet gears (paper Fig. 11).

    Straight-sided teeth of module ``module_m`` (boxes, no chamfer) on a hub cylinder at
    the root radius; each tooth is half the circular pitch less half of ``backlash_m``
    wide, so a meshing pair has ``backlash_m`` of play at the pitch circle. Three
    planets (:data:`PLANET_TEETH` teeth, ``planet_face_width_m`` thick) turn freely on
    pins in the carrier, at the pitch-circle centre distance, 120 degrees apart, against
    a joint friction of ``planet_friction_nm``; they start phased so that the sun at its
    home rotation meshes all three. Above the planets a hub plate ``hub_depth_m`` thick
    has a round opening (no chamfer) whose diameter is the sun's tip diameter plus
    ``hub_clearance_m``: the sun goes through it onto the planets' top faces and can
    only go deeper turned to mesh all three (every 360/31 degrees).
    Start uncertainty: lateral offsets uniform in [-offset_range_m, offset_range_m] on
    world x and y and a rotation uniform in [-rotation_range_rad, rotation_range_rad]
    about world z, added to ``nominal_offset_xy_m`` and ``nominal_rotation_rad``.
    Assembled when the sun's bottom face is at least ``insertion_depth_m`` below the
    planets' top faces (only a sun meshing all three gets there).
    """

    name = 'sun_gear'
    tool_file = 'tool_sun_gear.urdf.xml'

    options_type = SunGearOptions

    def __init__(self, options: SunGearOptions = SunGearOptions()):
        o = self.options = options
        self._set_start(o)
        module_m = o.module_m
        self.tooth_width_m = (math.pi * module_m - o.backlash_m) / 2.0
        self.sun_pitch_radius_m = module_m * SUN_TEETH / 2.0
        self.sun_tip_radius_m = self.sun_pitch_radius_m + ADDENDUM * module_m
        self.planet_pitch_radius_m = module_m * PLANET_TEETH / 2.0
        self.centre_distance_m = self.sun_pitch_radius_m + self.planet_pitch_radius_m
        self.hub_radius_m = self.sun_tip_radius_m + o.hub_clearance_m / 2.0

    @property
    def planet_top_z(self):
        """World height of the planets' top faces, where the sun meets them."""
        return self.fixture_position[2] + PLANET_FLOAT_M + self.options.planet_face_width_m

    @property
    def top_z(self):
        """World height of the hub plate's top face."""
        return self.planet_top_z + PLATE_GAP_M + self.options.hub_depth_m

    def planet_centre(self, k):
        """Return the world (x, y) of planet ``k``'s axis (planet 0 on world +x)."""
        angle = 2.0 * math.pi * k / PLANETS
        return self.fixture_position[:2] + self.centre_distance_m * np.array(
            [math.cos(angle), math.sin(angle)])

    def planet_phase_rad(self, k):
        """
        Return planet ``k``'s start rotation (world angle of its tooth 0) meshing the home sun.

        Along the line of centres the sun's tooth phase s (in pitches, 0 = a tooth pointing
        at the planet) and the planet's q (0 = a tooth pointing at the sun) add up to 1/2 in
        mesh, and rolling keeps s + q: so q = 1/2 - s.
        """
        towards_rad = 2.0 * math.pi * k / PLANETS
        sun_rad = tool_x_angle_rad(self.home_pose()[:3, :3])
        s = ((towards_rad - sun_rad) / SUN_PITCH_RAD) % 1.0
        return towards_rad + math.pi - (0.5 - s) * PLANET_PITCH_RAD

    def tool_substitutions(self):
        """Return the sun's hub and tooth sizes and tooth centres for the tool fragment."""
        o = self.options
        root_m = self.sun_pitch_radius_m - DEDENDUM * o.module_m
        values = {'SUN_ROOT_RADIUS': root_m, 'SUN_LENGTH': o.sun_length_m,
                  'SUN_MID': o.sun_length_m / 2.0,
                  'SUN_TOOTH_RADIAL': self.sun_tip_radius_m - root_m,
                  'SUN_TOOTH_WIDTH': self.tooth_width_m}
        middle_m = (root_m + self.sun_tip_radius_m) / 2.0
        for k in range(SUN_TEETH):
            values[f'SUN_TOOTH_{k}_X'] = middle_m * math.cos(k * SUN_PITCH_RAD)
            values[f'SUN_TOOTH_{k}_Y'] = middle_m * math.sin(k * SUN_PITCH_RAD)
        return values

    def contact_links(self):
        """Only the sun touches the carrier."""
        return ['sun']

    def build(self, client, robot):
        """Create the carrier floor, the hub plate and the three free planets."""
        o = self.options
        plate_bottom_m = self.planet_top_z + PLATE_GAP_M - self.fixture_position[2]
        wall_m = self.centre_distance_m + self.planet_pitch_radius_m + 0.01 - self.hub_radius_m
        self.hub_plate = static_boxes(client, self.fixture_position, polygon_hole_boxes(
            HUB_SIDES, self.hub_radius_m, 0.0, plate_bottom_m,
            self.top_z - self.fixture_position[2], wall_m), (0.55, 0.6, 0.65, 1.0))
        floor_half_m = self.hub_radius_m + wall_m
        floor = static_boxes(client, self.fixture_position, [Box(
            (floor_half_m, floor_half_m, 0.005), (0.0, 0.0, -0.005), (0.0, 0.0, 0.0, 1.0))],
            (0.12, 0.12, 0.14, 1.0))
        self.planets = [self._planet(client, k) for k in range(PLANETS)]
        self.bodies = self.hub_plate + floor + self.planets
        soft_contacts(client, robot, 'sun', self.bodies, o.contact_stiffness_n_m,
                      o.friction)

    def _planet(self, client, k):
        """Return a planet: a static pin (visual only) and the gear on a revolute joint."""
        o = self.options
        length_m = o.planet_face_width_m
        root_m = self.planet_pitch_radius_m - DEDENDUM * o.module_m
        boxes = _gear_tooth_boxes(PLANET_TEETH, o.module_m, self.tooth_width_m, length_m,
                                  0.0)
        types = [pybullet.GEOM_CYLINDER] + [pybullet.GEOM_BOX] * len(boxes)
        shapes = {'shapeTypes': types, 'radii': [root_m] + [0.0] * len(boxes),
                  'lengths': [length_m] + [0.0] * len(boxes),
                  'halfExtents': [[0.0] * 3] + [box.half_extents_m for box in boxes]}
        origins = [[0.0, 0.0, 0.0]] + [box.position_m for box in boxes]
        turns = [[0.0, 0.0, 0.0, 1.0]] + [box.orientation for box in boxes]
        gear = pybullet.createCollisionShapeArray(
            **shapes, collisionFramePositions=origins, collisionFrameOrientations=turns,
            physicsClientId=client)
        visual = pybullet.createVisualShapeArray(
            **shapes, visualFramePositions=origins, visualFrameOrientations=turns,
            physicsClientId=client)
        pin = pybullet.createVisualShape(pybullet.GEOM_CYLINDER, radius=0.002,
                                         length=length_m + 0.004,
                                         rgbaColor=(0.3, 0.3, 0.32, 1.0),
                                         physicsClientId=client)
        centre_z = self.planet_top_z - length_m / 2.0
        body = pybullet.createMultiBody(
            0.0, -1, pin, basePosition=[*self.planet_centre(k), centre_z],
            linkMasses=[PLANET_MASS_KG], linkCollisionShapeIndices=[gear],
            linkVisualShapeIndices=[visual], linkPositions=[[0.0, 0.0, 0.0]],
            linkOrientations=[pybullet.getQuaternionFromEuler(
                [0.0, 0.0, self.planet_phase_rad(k)])],
            linkInertialFramePositions=[[0.0, 0.0, 0.0]],
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]], linkParentIndices=[0],
            linkJointTypes=[pybullet.JOINT_REVOLUTE], linkJointAxis=[[0.0, 0.0, 1.0]],
            physicsClientId=client)
        pybullet.changeVisualShape(body, 0, rgbaColor=(0.7, 0.72, 0.78, 1.0),
                                   physicsClientId=client)
        # Joint friction: a velocity motor holding zero speed with at most this torque.
        pybullet.setJointMotorControl2(body, 0, pybullet.VELOCITY_CONTROL, targetVelocity=0.0,
                                       force=o.planet_friction_nm, physicsClientId=client)
        return body

    def home_pose(self):
        """Sun bottom face ``approach_gap_m`` above the hub's centre, rotation meshing."""
        return tool_down_pose([*self.fixture_position[:2],
                               self.top_z + self.options.approach_gap_m])

    def planet_rotations_rad(self, client):
        """Return how far each planet has turned from its start (rad)."""
        return [pybullet.getJointState(body, 0, physicsClientId=client)[0]
                for body in self.planets]

    def is_assembled(self, client, robot):
        """Sun bottom face at least the insertion depth below the planets' top faces."""
        tip, _ = robot.tcp_pose()
        depth_m = self.planet_top_z - tip[2]
        lateral_m = np.linalg.norm(tip[:2] - self.fixture_position[:2])
        turned = ', '.join(f'{math.degrees(a):+.1f}' for a in self.planet_rotations_rad(client))
        return depth_m >= self.options.insertion_depth_m, (
            f'sun {depth_m * 1e3:.2f} mm into the planets, {lateral_m * 1e3:.2f} mm off the '
            f'axis; planets turned {turned} deg')
