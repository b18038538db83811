"""The transmission valve body: a plug into one of three receptor holes by spiral search."""

from dataclasses import dataclass

import numpy as np

from masl_ros.tasks.base import soft_contacts, Task, TaskOptions, tool_down_pose
from masl_ros.tasks.fixtures import holed_plate
from masl_ros.tasks.registry import register_task


@dataclass(frozen=True, kw_only=True)
class ValveBodyOptions(TaskOptions):
    """The valve body's geometry, start uncertainty and contact (m, N/m); checked when built."""

    plug_diameter_m: float = 0.012
    clearance_m: float = 0.001
    chamfer_m: float = 0.001
    hole_depth_m: float = 0.02
    hole_pitch_m: float = 0.05
    target_hole: int = 1
    body_position: tuple = (0.5, 0.0, 0.2)
    approach_gap_m: float = 0.001
    offset_range_m: float = 0.003
    nominal_offset_xy_m: tuple = (0.0, 0.0)
    insertion_depth_m: float = 0.0019
    contact_stiffness_n_m: float = 3e4
    friction: float = 0.3
    collision_margin_m: float = 1e-4

    def __post_init__(self):
        super().__post_init__()
        if self.clearance_m <= 0 or self.plug_diameter_m <= 0:
            raise ValueError(f'plug_diameter_m={self.plug_diameter_m} and clearance_m='
                             f'{self.clearance_m} must be > 0')
        if self.target_hole not in (0, 1, 2):
            raise ValueError(f'target_hole={self.target_hole!r}; allowed 0, 1, 2')
        if self.offset_range_m < 0:
            raise ValueError(f'offset_range_m={self.offset_range_m} must be >= 0')


@register_task
class ValveBody(Task):
    """
    Three chamfered receptor holes in a row; the plug starts above one of them.

    Start uncertainty: a lateral offset uniform in [-offset_range_m, offset_range_m]
    on world x and y, added to ``nominal_offset_xy_m``. Assembled when the plug tip
    is at least ``insertion_depth_m`` below the top and inside the target hole.
    """

    name = 'valve_body'
    tool_file = 'tool_valve_plug.urdf.xml'
    options_type = ValveBodyOptions

    def __init__(self, options: ValveBodyOptions = ValveBodyOptions()):
        o = self.options = options
        self.plug_radius_m = o.plug_diameter_m / 2.0
        self.hole_radius_m = self.plug_radius_m + o.clearance_m / 2.0
        self.body_position = np.asarray(o.body_position, dtype=float)
        self.nominal_offset_xy_m = np.asarray(o.nominal_offset_xy_m, dtype=float)
        self.plug_length_m = 0.04

    def tool_substitutions(self):
        """Return the plug dimensions for the tool fragment."""
        return {'PLUG_RADIUS': self.plug_radius_m, 'PLUG_LENGTH': self.plug_length_m,
                'PLUG_CENTRE': self.plug_length_m / 2.0}

    def contact_links(self):
        """Only the plug touches the body."""
        return ['plug']

    def hole_centre(self, hole):
        """Return the world (x, y) of receptor hole ``hole`` (0, 1, 2)."""
        return self.body_position[:2] + np.array([(hole - 1) * self.options.hole_pitch_m, 0.0])

    @property
    def top_z(self):
        """World height of the valve body's top face."""
        return self.body_position[2] + self.options.hole_depth_m

    def build(self, client, robot):
        """Create the body (16-sector holes, 45 degree chamfers) and soft plug contact."""
        o = self.options
        centres = [(k - 1) * o.hole_pitch_m for k in range(3)]
        self.bodies = holed_plate(client, self.body_position, [(x, 0.0) for x in centres],
                                  self.hole_radius_m, o.hole_pitch_m / 2.0,
                                  o.hole_depth_m, o.chamfer_m, o.collision_margin_m)
        soft_contacts(client, robot, 'plug', self.bodies, o.contact_stiffness_n_m,
                      o.friction)

    def home_pose(self):
        """Plug tip ``approach_gap_m`` above the centre of the target hole."""
        o = self.options
        return tool_down_pose([*self.hole_centre(o.target_hole),
                               self.top_z + o.approach_gap_m])

    def start_pose(self, rng):
        """Home pose shifted by the nominal offset plus the random lateral offset."""
        o = self.options
        pose = self.home_pose()
        offset = self.nominal_offset_xy_m + rng.uniform(-o.offset_range_m,
                                                        o.offset_range_m, size=2)
        pose[:2, 3] += offset
        return pose

    def is_assembled(self, client, robot):
        """Plug tip inside the target hole and at least the insertion depth down."""
        o = self.options
        tip, _ = robot.tcp_pose()
        depth_m = self.top_z - tip[2]
        lateral_m = np.linalg.norm(tip[:2] - self.hole_centre(o.target_hole))
        assembled = depth_m >= o.insertion_depth_m and lateral_m < self.hole_radius_m
        return assembled, f'plug tip {depth_m * 1e3:.2f} mm deep, {lateral_m * 1e3:.2f} mm ' \
                          f'off the hole axis'
