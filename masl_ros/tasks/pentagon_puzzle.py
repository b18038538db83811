"""The pentagonal puzzle: a pentagonal piece into a round lip, then rotated into its pocket."""

from dataclasses import dataclass
import math

import numpy as np
import pybullet

from masl_ros.tasks.base import (check_signs, OffsetRotatedOptions, OffsetRotatedTask,
                                 soft_contacts, tool_down_pose, tool_x_angle_rad)
from masl_ros.tasks.box_walls import polygon_hole_boxes, static_boxes
from masl_ros.tasks.fixtures import static_body
from masl_ros.tasks.registry import register_task

SIDES = 5
SECTOR_RAD = 2.0 * math.pi / SIDES      # the pentagon's rotational symmetry
HALF_SECTOR_RAD = SECTOR_RAD / 2.0


@dataclass(frozen=True, kw_only=True)
class PentagonPuzzleOptions(OffsetRotatedOptions):
    """The puzzle's geometry, start uncertainty and contact (m, rad, N/m); checked when built."""

    rotation_range_rad: float = 0.35
    piece_inradius_m: float = 0.008
    piece_length_m: float = 0.02
    lip_clearance_m: float = 0.0005
    lip_depth_m: float = 0.003
    lip_chamfer_m: float = 0.001
    pocket_clearance_m: float = 0.0016
    pocket_depth_m: float = 0.006
    insertion_depth_m: float = 0.0005
    contact_stiffness_n_m: float = 1e4
    friction: float = 0.3

    def __post_init__(self):
        check_signs({'piece_inradius_m': self.piece_inradius_m,
                     'piece_length_m': self.piece_length_m,
                     'lip_clearance_m': self.lip_clearance_m,
                     'pocket_clearance_m': self.pocket_clearance_m,
                     'lip_depth_m': self.lip_depth_m, 'pocket_depth_m': self.pocket_depth_m},
                    {'lip_chamfer_m': self.lip_chamfer_m})
        super().__post_init__()
        if self.pocket_inradius_m >= self.lip_radius_m:
            raise ValueError(f'pocket_clearance_m={self.pocket_clearance_m} leaves no ledge: '
                             f'the pocket inradius {self.pocket_inradius_m:.5f} m must be '
                             f'below the lip radius {self.lip_radius_m:.5f} m')
        if self.insertion_depth_m <= 0 or self.insertion_depth_m >= self.pocket_depth_m:
            raise ValueError(f'insertion_depth_m={self.insertion_depth_m}; allowed (0, '
                             f'pocket_depth_m={self.pocket_depth_m})')

    @property
    def piece_circumradius_m(self):
        """Return the pentagon's circumradius, m."""
        return self.piece_inradius_m / math.cos(HALF_SECTOR_RAD)

    @property
    def lip_radius_m(self):
        """Return the lip radius: the piece's circumradius plus half the lip clearance, m."""
        return self.piece_circumradius_m + self.lip_clearance_m / 2.0

    @property
    def pocket_inradius_m(self):
        """Return the pocket inradius: the piece's plus half the pocket clearance, m."""
        return self.piece_inradius_m + self.pocket_clearance_m / 2.0


@register_task
class PentagonPuzzle(OffsetRotatedTask):
    """
    A pentagonal prism into a housing: a round, chamfered lip over a pentagonal pocket.

    The piece (inradius ``piece_inradius_m``) first drops into the lip, a counterbore
    ``lip_depth_m`` deep whose diameter is the piece's circumdiameter plus
    ``lip_clearance_m``; on the lip's floor (the ledge) it only goes further when its
    rotation about z matches the pocket below, whose width across flats is the piece's
    plus ``pocket_clearance_m``, within :attr:`rotation_tolerance_rad` (centred piece).
    Start uncertainty: lateral offsets uniform in [-offset_range_m, offset_range_m] on
    world x and y and a rotation uniform in [-rotation_range_rad, rotation_range_rad]
    about world z, added to ``nominal_offset_xy_m`` and ``nominal_rotation_rad``.
    Assembled when the piece's end face is at least ``insertion_depth_m`` below the ledge
    (only the matching rotation gets it there).
    """

    name = 'pentagon_puzzle'
    tool_file = 'tool_pentagon.urdf.xml'

    options_type = PentagonPuzzleOptions

    def __init__(self, options: PentagonPuzzleOptions = PentagonPuzzleOptions()):
        self.options = options
        self._set_start(options)

    @property
    def rotation_tolerance_rad(self):
        """Largest rotation error (rad) at which the centred piece still enters the pocket."""
        o = self.options
        # A vertex at angle e from the pocket's vertex is n = R cos(36 deg - e) from the
        # nearest pocket side; it fits while n <= pocket inradius.
        return HALF_SECTOR_RAD - math.acos(o.pocket_inradius_m / o.piece_circumradius_m)

    @property
    def ledge_z(self):
        """World height of the lip's floor, the pocket's mouth."""
        return self.fixture_position[2] + self.options.pocket_depth_m

    @property
    def top_z(self):
        """World height of the housing's top face."""
        return self.ledge_z + self.options.lip_depth_m

    def tool_substitutions(self):
        """Return the piece's box sizes and sector centres for the tool fragment."""
        o = self.options
        values = {'PIECE_INRADIUS': o.piece_inradius_m,
                  'PIECE_EDGE': 2.0 * o.piece_inradius_m * math.tan(HALF_SECTOR_RAD),
                  'PIECE_LENGTH': o.piece_length_m, 'PIECE_MID': o.piece_length_m / 2}
        for k in range(SIDES):
            normal_rad = HALF_SECTOR_RAD + k * SECTOR_RAD
            values[f'PIECE_SECTOR_{k}_X'] = o.piece_inradius_m / 2 * math.cos(normal_rad)
            values[f'PIECE_SECTOR_{k}_Y'] = o.piece_inradius_m / 2 * math.sin(normal_rad)
        return values

    def contact_links(self):
        """Only the piece touches the housing."""
        return ['piece']

    def build(self, client, robot):
        """Create the housing (pocket, ledge, chamfered lip, floor) and soft piece contact."""
        o = self.options
        pocket_vertex_rad = tool_x_angle_rad(self.home_pose()[:3, :3])
        wall_m = 0.008
        lip_sides = 16
        boxes = polygon_hole_boxes(SIDES, o.pocket_inradius_m,
                                   pocket_vertex_rad + HALF_SECTOR_RAD, 0.0,
                                   o.pocket_depth_m, wall_m + o.lip_radius_m
                                   - o.pocket_inradius_m)
        boxes += polygon_hole_boxes(lip_sides, o.lip_radius_m, 0.0, o.pocket_depth_m,
                                    self.top_z - self.fixture_position[2], wall_m,
                                    o.lip_chamfer_m)
        housing = static_boxes(client, self.fixture_position, boxes, (0.55, 0.6, 0.65, 1.0))
        floor_half_m = o.lip_radius_m + wall_m
        floor = pybullet.createCollisionShape(pybullet.GEOM_BOX,
                                              halfExtents=[floor_half_m, floor_half_m, 0.005],
                                              physicsClientId=client)
        floor_visual = pybullet.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=[floor_half_m, floor_half_m, 0.005],
            rgbaColor=(0.12, 0.12, 0.14, 1.0), physicsClientId=client)
        self.bodies = housing + [static_body(client, self.fixture_position - [0, 0, 0.005],
                                             floor, floor_visual)]
        soft_contacts(client, robot, 'piece', self.bodies, o.contact_stiffness_n_m,
                      o.friction)

    def home_pose(self):
        """Piece end face ``approach_gap_m`` above the lip's centre, rotation matching."""
        return tool_down_pose([*self.fixture_position[:2],
                               self.top_z + self.options.approach_gap_m])

    def rotation_error_rad(self, robot):
        """Return the piece's rotation from the pocket's, wrapped to +-36 degrees."""
        _, quaternion = robot.tcp_pose()
        rotation = np.array(pybullet.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
        error = (tool_x_angle_rad(rotation)
                 - tool_x_angle_rad(self.home_pose()[:3, :3]))
        return (error + HALF_SECTOR_RAD) % SECTOR_RAD - HALF_SECTOR_RAD

    def is_assembled(self, client, robot):
        """Piece end face at least the insertion depth below the ledge, i.e. in the pocket."""
        tip, _ = robot.tcp_pose()
        depth_m = self.ledge_z - tip[2]
        lateral_m = np.linalg.norm(tip[:2] - self.fixture_position[:2])
        error_deg = math.degrees(self.rotation_error_rad(robot))
        return depth_m >= self.options.insertion_depth_m, (
            f'piece {depth_m * 1e3:.2f} mm into the pocket, {lateral_m * 1e3:.2f} mm off its '
            f'axis, rotation {error_deg:+.1f} deg off the pocket')
