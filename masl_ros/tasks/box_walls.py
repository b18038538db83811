"""
Static fixture geometry from boxes: regular polygonal holes, optionally chamfered at the mouth.

A regular polygonal hole is convex, the intersection of one half-space per side, so the
solid around it is the union of the complements: one box per side behind the side's plane
(and, for a chamfer, one box tilted 45 degrees behind the bevel's plane) never reaches into
the hole, however far it extends along the side. Boxes keep their exact size in Bullet (the
collision margin lies inside them), which gives the steadiest contacts.
"""

from dataclasses import dataclass
import math

import numpy as np
import pybullet

from masl_ros.tasks.fixtures import static_body


@dataclass(frozen=True)
class Box:
    """One box of a fixture: half extents (m), centre (m) and orientation (xyzw), world."""

    half_extents_m: tuple
    position_m: tuple
    orientation: tuple


def _side_box(normal_rad, inner_m, depth_m, half_length_m, bottom_m, top_m, pitch_rad=0.0):
    """Return the box behind one side: ``inner_m`` .. ``inner_m + depth_m`` along its normal."""
    direction = np.array([math.cos(normal_rad), math.sin(normal_rad)])
    centre = direction * (inner_m + depth_m / 2.0)
    return Box((depth_m / 2.0, half_length_m, (top_m - bottom_m) / 2.0),
               (float(centre[0]), float(centre[1]), (top_m + bottom_m) / 2.0),
               tuple(pybullet.getQuaternionFromEuler([0.0, pitch_rad, normal_rad])))


def polygon_hole_boxes(sides, inradius_m, phase_rad, bottom_m, top_m, wall_m, chamfer_m=0.0):
    """
    Return the boxes walling a regular ``sides``-gon hole around the z axis (local frame).

    The flat faces lie at ``inradius_m``, side k's normal points at ``phase_rad + k 2 pi /
    sides``; the walls are ``wall_m`` thick and span ``bottom_m`` .. ``top_m`` in z. A
    ``chamfer_m`` > 0 bevels the top inner edge at 45 degrees (the mouth widens to
    ``inradius_m + chamfer_m``): each side then has a wall below the bevel, a band beside
    it and a tilted box whose face is the bevel.
    """
    bevel_reach_m = chamfer_m * (1.0 + math.sqrt(0.5))   # how far down the bevel box goes
    if sides < 3 or inradius_m <= 0 or wall_m <= chamfer_m or top_m - bottom_m <= bevel_reach_m:
        raise ValueError(f'polygon hole: sides={sides} (allowed >= 3), inradius_m='
                         f'{inradius_m} (allowed > 0), wall_m={wall_m} (allowed > chamfer_m='
                         f'{chamfer_m}), height {top_m - bottom_m} (allowed > 1.71 chamfer_m)')
    outer_half_length_m = (inradius_m + wall_m) * math.tan(math.pi / sides)
    boxes = []
    for k in range(sides):
        normal_rad = phase_rad + 2.0 * math.pi * k / sides
        if chamfer_m <= 0.0:
            boxes.append(_side_box(normal_rad, inradius_m, wall_m, outer_half_length_m,
                                   bottom_m, top_m))
            continue
        bevel_bottom_m = top_m - chamfer_m
        boxes.append(_side_box(normal_rad, inradius_m, wall_m, outer_half_length_m,
                               bottom_m, bevel_bottom_m))
        boxes.append(_side_box(normal_rad, inradius_m + chamfer_m, wall_m - chamfer_m,
                               outer_half_length_m, bevel_bottom_m, top_m))
        boxes.append(_bevel_box(normal_rad, inradius_m, chamfer_m, outer_half_length_m,
                                top_m))
    return boxes


def _bevel_box(normal_rad, inradius_m, chamfer_m, half_length_m, top_m):
    """
    Return the 45-degree box whose face runs from (inradius, top - chamfer) to (+chamfer, top).

    Its thickness (``chamfer_m``, behind the face) keeps it below ``top_m``, outside
    ``inradius_m`` and above ``top_m - 1.71 chamfer_m``: inside the wall and band of its side.
    """
    thickness_m = chamfer_m
    behind = np.array([1.0, -1.0]) / math.sqrt(2.0)    # into the solid, in (normal, z)
    middle = np.array([inradius_m + chamfer_m / 2.0, top_m - chamfer_m / 2.0])
    centre_nz = middle + behind * thickness_m / 2.0
    direction = np.array([math.cos(normal_rad), math.sin(normal_rad)])
    centre = direction * centre_nz[0]
    face_half_m = chamfer_m * math.sqrt(2.0) / 2.0
    return Box((thickness_m / 2.0, half_length_m, face_half_m),
               (float(centre[0]), float(centre[1]), float(centre_nz[1])),
               # pitch 45 degrees: box x goes behind the bevel, box z up along it
               tuple(pybullet.getQuaternionFromEuler([0.0, math.pi / 4.0, normal_rad])))


MAX_COMPOUND_SHAPES = 16   # pybullet's limit of shapes per createCollisionShapeArray


def static_boxes(client, position, boxes, rgba):
    """
    Create static bodies at ``position`` from ``boxes``; return their ids.

    Boxes are grouped into compounds of at most :data:`MAX_COMPOUND_SHAPES` (pybullet drops
    the shapes beyond that without a word).
    """
    return [_static_compound(client, position, boxes[start:start + MAX_COMPOUND_SHAPES], rgba)
            for start in range(0, len(boxes), MAX_COMPOUND_SHAPES)]


def _static_compound(client, position, boxes, rgba):
    half_extents = [box.half_extents_m for box in boxes]
    positions = [box.position_m for box in boxes]
    orientations = [box.orientation for box in boxes]
    shape = pybullet.createCollisionShapeArray(
        [pybullet.GEOM_BOX] * len(boxes), halfExtents=half_extents,
        collisionFramePositions=positions, collisionFrameOrientations=orientations,
        physicsClientId=client)
    visual = pybullet.createVisualShapeArray(
        [pybullet.GEOM_BOX] * len(boxes), halfExtents=half_extents,
        visualFramePositions=positions, visualFrameOrientations=orientations,
        physicsClientId=client)   # its rgbaColors argument crashes pybullet 3.2.7
    body = static_body(client, position, shape, visual)
    pybullet.changeVisualShape(body, -1, rgbaColor=rgba, physicsClientId=client)
    return body
